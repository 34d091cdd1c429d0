#pragma once
/// \file errors.h
/// \brief Exception types of meshseg. Every public function validates its input and throws one
/// of these instead of aborting; the Python bindings turn InvalidInput into ValueError and
/// ComputationError into RuntimeError, with the message intact.

#include <stdexcept>
#include <string>

namespace meshseg {

/// The caller handed in something the function cannot work on (bad shape, bad index, NaN,
/// non-manifold face, mismatched model ...). The message names what is wrong.
struct InvalidInput : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// A computation failed although its input was valid (a library call failed, a file could
/// not be written ...).
struct ComputationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace meshseg

#pragma once
// The message of the InvalidInput a call throws, for tests that check what it says.

#include "meshseg/errors.h"

#include <string>

namespace meshseg::test {

template <typename F>
std::string invalid_input_message(F&& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "<no InvalidInput thrown>";
}

}  // namespace meshseg::test

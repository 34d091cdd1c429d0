#pragma once
/// \file stopwatch.h
/// \brief Wall-clock timing of the stages (the `seconds` each result reports). Internal.

#include <chrono>

namespace meshseg::detail {

using Clock = std::chrono::steady_clock;

/// Seconds from `start` to now.
inline double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace meshseg::detail

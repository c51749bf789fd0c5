// The one monotonic clock of the library, for time limits and reported wall times.
#pragma once

#include <chrono>

namespace cellsched {

using Clock = std::chrono::steady_clock;

/// Seconds from t0 to now.
inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace cellsched

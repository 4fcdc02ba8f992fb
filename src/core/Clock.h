// The one clock of the stage timers and measurements: monotonic, read as seconds in a double.
#pragma once
#include <chrono>

namespace br {

using Clock = std::chrono::steady_clock;

// Seconds from `start` to now.
inline double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace br

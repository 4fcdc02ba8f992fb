// The one clock of the stage timers and measurements: monotonic, read as seconds in a double.
#pragma once
#include <time.h>

#include <chrono>

namespace br {

using Clock = std::chrono::steady_clock;

// Seconds from `start` to now.
inline double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// CPU seconds this process has run (all its threads), for the compositing work that excludes
// waiting: a rank that waits sleeps (MpiCommunicator), so its waits add little here.
inline double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// CPU seconds the calling thread has run: an operation's own work, without the time the thread
// sat descheduled (which wall time holds where ranks outnumber cores).
inline double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

}  // namespace br

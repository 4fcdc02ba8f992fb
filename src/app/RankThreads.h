// The threads one rank renders with, and how many that really is. oneTBB's implicit arena has
// as many slots as cores whatever global_control allows (--threads 8 on 2 cores ran 2 threads
// and the stats said 8), and oneTBB caps its workers silently (at max(256, 4 x cores)): so the
// frames run in an arena of the asked concurrency, and the threads that join it are counted.
#pragma once
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <utility>

namespace br {

// The distinct threads of the current arena that hold one of `n` tasks at the same time: each
// task keeps its thread until all n have one or `wait` has passed, so every thread the arena can
// have joins. At most n.
int threadsAtOnce(int n, std::chrono::milliseconds wait);

class RankThreads {
 public:
  explicit RankThreads(int asked);
  int asked() const { return asked_; }
  // The threads the arena really has: threadsAtOnce(asked) in it, waiting up to 2 s.
  int running() const { return running_; }
  // Runs f (on the calling thread) with every oneTBB loop inside it in this rank's arena.
  template <typename F>
  auto run(F&& f) {
    return arena_.execute(std::forward<F>(f));
  }

 private:
  int asked_;
  tbb::global_control control_;
  tbb::task_arena arena_;
  int running_ = 1;
};

}  // namespace br

#include "app/RankThreads.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>

#include "core/Clock.h"

namespace br {

int threadsAtOnce(int n, std::chrono::milliseconds wait) {
  const auto deadline = Clock::now() + wait;
  std::atomic<int> arrived{0};
  std::mutex m;
  std::set<std::thread::id> ids;
  tbb::parallel_for(
      tbb::blocked_range<int>(0, n, 1),
      [&](const tbb::blocked_range<int>&) {
        {
          std::lock_guard<std::mutex> lock(m);
          ids.insert(std::this_thread::get_id());
        }
        // A thread holding a task cannot take another, so n tasks in flight at once need n
        // threads.
        ++arrived;
        while (arrived.load() < n && Clock::now() < deadline) std::this_thread::yield();
      },
      tbb::simple_partitioner());
  return int(ids.size());
}

RankThreads::RankThreads(int asked)
    : asked_(asked),
      control_(tbb::global_control::max_allowed_parallelism, size_t(asked)),
      arena_(asked) {
  if (asked > 1)
    running_ = arena_.execute([&] { return threadsAtOnce(asked, std::chrono::seconds(2)); });
}

}  // namespace br

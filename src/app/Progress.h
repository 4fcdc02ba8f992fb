// Progress lines on stderr, drawn on a terminal only. A long read's line: on rank 0 only, and
// only once the read has taken a second, so quick reads and logs stay clean.
#pragma once
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

namespace br {

// True when this process writes to a terminal on stderr (progress lines are drawn only there).
bool stderrIsTerminal();

class ReadProgress {
 public:
  // Watches `done` (bytes delivered so far, updated by the reader) against `total` bytes while
  // it lives. `show` false (another rank, or stderr not a terminal) makes it do nothing.
  ReadProgress(std::string label, int64_t total, bool show);
  ~ReadProgress();  // stops the watcher and ends the line it drew, if any
  ReadProgress(const ReadProgress&) = delete;
  ReadProgress& operator=(const ReadProgress&) = delete;
  std::atomic<int64_t>* counter() { return &done_; }

 private:
  void watch();
  std::string label_;
  int64_t total_;
  std::atomic<int64_t> done_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;  // the watcher: it only reads done_ and writes stderr
};

}  // namespace br

#include "app/Progress.h"

#include <unistd.h>

#include <cstdio>

#include "core/Clock.h"

namespace br {

ReadProgress::ReadProgress(std::string label, int64_t total, bool show)
    : label_(std::move(label)), total_(total) {
  if (show && total > 0) thread_ = std::thread([this] { watch(); });
}

ReadProgress::~ReadProgress() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

bool stderrIsTerminal() {
  return ::isatty(STDERR_FILENO) == 1;
}

void ReadProgress::watch() {
  using std::chrono::milliseconds, std::chrono::seconds;
  const auto start = Clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  // Nothing for the first second; then a redraw four times a second.
  if (wake_.wait_for(lock, seconds(1), [this] { return stop_; })) return;
  auto draw = [&] {
    const double elapsed = secondsSince(start);
    const double mib = double(done_.load(std::memory_order_relaxed)) / (1 << 20);
    const double total = double(total_) / (1 << 20);
    std::fprintf(stderr, "\rreading %s: %3.0f%% (%.0f of %.0f MiB, %.0f MiB/s)", label_.c_str(),
                 100.0 * mib / total, mib, total, mib / elapsed);
    std::fflush(stderr);
  };
  draw();
  while (!wake_.wait_for(lock, milliseconds(250), [this] { return stop_; })) draw();
  draw();  // the final state (100% when the read succeeded), then end the line
  std::fprintf(stderr, "\n");
}

}  // namespace br

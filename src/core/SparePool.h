// The message buffers a rank reuses frame after frame (MpiCommunicator's), kept apart from MPI
// so that what it hands out can be tested.
#pragma once
#include <algorithm>
#include <cstddef>
#include <vector>

#include "core/Communicator.h"

namespace br {

class SparePool {
 public:
  // At most `keep` buffers: a round's messages in and out, at the rank counts brickray runs.
  explicit SparePool(size_t keep = 8) : keep_(keep) {}

  // Keeps b (its contents are dropped), the largest `keep` of all kept.
  void recycle(Bytes b) {
    if (b.capacity() == 0) return;
    spares_.push_back(std::move(b));
    if (spares_.size() > keep_)
      spares_.erase(std::min_element(spares_.begin(), spares_.end(),
                                     [](auto& x, auto& y) { return x.capacity() < y.capacity(); }));
  }

  // The smallest kept buffer that holds atLeast bytes, else the largest (the caller grows it),
  // else an empty one.
  Bytes take(size_t atLeast) {
    if (spares_.empty()) return {};
    auto holds = [&](const Bytes& b) { return b.capacity() >= atLeast; };
    auto best = spares_.begin();
    for (auto it = spares_.begin(); it != spares_.end(); ++it) {
      const bool better = holds(*it) ? !holds(*best) || it->capacity() < best->capacity()
                                     : !holds(*best) && it->capacity() > best->capacity();
      if (better) best = it;
    }
    Bytes b = std::move(*best);
    spares_.erase(best);
    return b;
  }

  // A buffer of exactly n bytes for a message, sent or received (its contents unspecified). One
  // that must grow grows to twice the largest message so far, not twice this one: the messages
  // of a schedule vary in size
  // from frame to frame, and a buffer grown to fit each was a fresh allocation whose pages the
  // receive faulted in again (5-12 ms of a P = 2 direct-send frame). One that holds n stays as
  // it is: growing every small one to the largest size allocated and faulted in megabytes for a
  // 17 KB message, about once a frame (direct-send's compositing 12 -> 6 ms at P = 2).
  Bytes sized(size_t n) {
    largest_ = std::max(largest_, n);
    Bytes b = take(n);
    if (b.capacity() < n) growOnce(b, largest_);
    b.resize(n);  // within the capacity: no allocation, no page faults
    return b;
  }

  size_t size() const { return spares_.size(); }

 private:
  size_t keep_;
  std::vector<Bytes> spares_;
  size_t largest_ = 0;  // the largest message so far
};

}  // namespace br

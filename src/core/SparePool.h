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
  // Keeps at least `keep` buffers, and as many as were ever out at once (sized but not yet
  // recycled): the messages a rank has in flight in a frame, which with fragments are many
  // (direct-send with 16 at P = 4: 20-30 a rank). A fixed 8 dropped most of them every frame,
  // to be allocated and faulted in again in the next one.
  explicit SparePool(size_t keep = 8) : keep_(keep) {}

  // Keeps b (its contents are dropped), the largest of all kept beyond that number.
  void recycle(Bytes b) {
    if (out_ > 0) --out_;
    if (b.capacity() == 0) return;
    spares_.push_back(std::move(b));
    if (spares_.size() > std::max(keep_, peakOut_))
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

  // A buffer of exactly n bytes for a message, sent or received (its contents unspecified): the
  // smallest kept buffer that holds n as it is, else one grown to twice n (growOnce: the
  // slightly larger messages of the next frames fit in it). Twice the largest message so far,
  // as this grew to before, made every small message that found the spares taken (direct-send
  // with 16 fragments keeps more messages in flight than were kept) allocate and fault in 7.6 MB
  // for a few KB: 10-40 ms of a P = 4 frame, on some rank in most frames.
  Bytes sized(size_t n) {
    Bytes b = take(n);
    if (b.capacity() < n) growOnce(b, n);
    peakOut_ = std::max(peakOut_, ++out_);
    b.resize(n);  // within the capacity: no allocation, no page faults
    return b;
  }

  // A buffer of at least n bytes, counted out as sized() counts: sized()'s choice, not shrunk to
  // n (its size is what its last message's was, where that was larger). For a receive that learns
  // the message's length only once its first part is in: shrinking to that part and growing
  // again to the whole would zero-fill all but the part (std::vector value-initialises).
  Bytes atLeast(size_t n) {
    Bytes b = take(n);
    if (b.capacity() < n) growOnce(b, n);
    peakOut_ = std::max(peakOut_, ++out_);
    if (b.size() < n) b.resize(n);
    return b;
  }

  size_t size() const { return spares_.size(); }

 private:
  size_t keep_;
  size_t out_ = 0, peakOut_ = 0;  // buffers sized and not yet recycled: now, and at most
  std::vector<Bytes> spares_;
};

}  // namespace br

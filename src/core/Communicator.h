// The communicator the distributed frame runs over: a few collectives plus tagged point-to-point
// messages for compositing. Implementations: SingleProcess (here), ThreadRanks (ranks as
// threads in one process, for fast tests of the same code path) and MPI (composite/).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/HugePages.h"

namespace br {

using Bytes = std::vector<std::byte>;

// Makes b's capacity at least atLeast bytes. A buffer that must grow drops its contents and gets
// twice the room, so that the slightly larger messages of the next frames fit in it, where
// growing to fit would copy into a fresh allocation and fault in every page again. The whole
// room is written once here: a page is mapped when first written, and a reserve()d buffer whose
// second half was mapped only by a later, larger message faulted inside that message's encode
// (200-400 faults, 1 -> 4-6 ms for the same 6 encodes of a P = 2 direct-send frame).
inline void growOnce(Bytes& b, size_t atLeast) {
  if (b.capacity() >= atLeast) return;
  b.clear();
  b.reserve(2 * atLeast);
  adviseGrownBuffer(b.data(), b.capacity());
  b.resize(b.capacity());
  b.clear();
}

// What one rank concluded from a step that may fail on some ranks only: all well, or the kind of
// error (the exception it becomes on every rank, hence the exit status) and its one sentence.
struct Verdict {
  enum class Kind : uint8_t { Ok = 0, Usage = 1, Input = 2, Output = 3, Internal = 4 };
  Kind kind = Kind::Ok;
  std::string message;
  bool failed() const { return kind != Kind::Ok; }
};

// A verdict on the wire between ranks: a version byte, the kind byte, the message length (4 bytes,
// little-endian) and the message. The kind travels in its own byte, never folded into the text;
// decodeVerdict throws InternalError on another version, an unknown kind or a wrong length.
Bytes encodeVerdict(const Verdict& v);
Verdict decodeVerdict(const Bytes& frame);

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Element-wise reductions over all ranks, in place. Every rank must call every collective in
  // the same order.
  virtual void allreduceMax(double* v, int n) = 0;
  virtual void allreduceMin(double* v, int n) = 0;
  virtual void allreduceSum(double* v, int n) = 0;
  // Collective: the verdict of the lowest failing rank, on every rank (Kind::Ok when none
  // failed). This is how all ranks reach one verdict before the next collective, so one rank's
  // bad brick never hangs the job.
  virtual Verdict firstFailure(const Verdict& mine) = 0;
  // Point to point. send() never waits for the receiver: the message is owned by the
  // communicator until delivered. recv() blocks until the message from `from` with `tag`
  // arrives; messages between one pair with one tag arrive in the order sent.
  virtual void send(int to, int tag, Bytes message) = 0;
  virtual Bytes recv(int from, int tag) = 0;
  // Completes this rank's outstanding sends (their buffers may be released after it).
  virtual void flush() = 0;
  // Buffer reuse: recycle() hands back a message buffer the caller is done with, spare(n)
  // returns one of exactly n bytes (contents unspecified) to build a message in, from the kept
  // ones where one holds n. A fresh multi-MiB buffer costs a page fault per 4 KiB on first
  // touch, which made messages several times slower than MPI itself (docs/perf.md); reused
  // buffers stay mapped. Optional: the defaults keep nothing.
  virtual void recycle(Bytes) {}
  virtual Bytes spare(size_t bytes) { return Bytes(bytes); }
  // Bytes this rank has passed to send() since construction (compositing traffic in stats).
  uint64_t bytesSent() const { return bytesSent_; }
  // Takes n bytes back out of bytesSent(): measureCosts' probes are not compositing traffic.
  void discountBytesSent(uint64_t n) { bytesSent_ -= n; }
  // CPU seconds (the waiting thread's) this rank has spent spinning while it waited for a
  // message, a send or a collective since construction: the CPU time of waiting, which the
  // stats take out of the compositing CPU seconds. 0 where waits do not spin.
  double spunSeconds() const { return spunSeconds_; }
  // CPU seconds (the thread's) this rank has spent in recv() taking its arrived messages off
  // the wire (MPI's copy), since construction; the cost ledger times receives with it.
  double recvWorkSeconds() const { return recvWorkSeconds_; }
  // The MPI_Comm this communicator wraps (a pointer to it), or null when it is not MPI: the
  // read stage hands it to MPI-IO and parallel HDF5 without core depending on MPI.
  virtual const void* mpiComm() const { return nullptr; }

 protected:
  uint64_t bytesSent_ = 0;
  double spunSeconds_ = 0;
  double recvWorkSeconds_ = 0;
};

class SingleProcess final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void allreduceMax(double*, int) override {}
  void allreduceMin(double*, int) override {}
  void allreduceSum(double*, int) override {}
  Verdict firstFailure(const Verdict& mine) override { return mine; }
  void send(int to, int tag, Bytes message) override;
  Bytes recv(int from, int tag) override;
  void flush() override {}

 private:
  std::vector<std::pair<int, Bytes>> self_;  // messages to itself, by tag, in order
};

}  // namespace br

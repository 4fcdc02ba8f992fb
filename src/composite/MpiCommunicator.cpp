#include "composite/MpiCommunicator.h"

#ifdef BRICKRAY_HAVE_MPI
#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdint>
#include <thread>

#include "core/Clock.h"
#include "core/Error.h"

namespace br {

namespace {

// Waits until done() (one MPI_Test or MPI_Iprobe: each call also drives MPI's progress), spinning
// for the first kSpinSeconds, as a blocking MPI call would, and then sleeping between tries, 20 us
// doubling up to 500 us (so a wait overshoots by at most about half its length, and never by more
// than 0.5 ms). A blocking MPI call spins for the whole wait: a rank waiting for the slowest
// render (the `wait` stage) burnt 9-11% of the machine's CPU, and where ranks outnumber cores
// (P = 3, 4 on 2) the spinning rank took the core from the very partner it waited for. Waits
// within a compositing round are mostly shorter than the spin (a partner encoding its frame);
// sleeping from the first microseconds made every such wait a scheduler wake-up, which under
// load measured alpha at 0.5 ms. Adds the CPU seconds the thread spent waiting (spinning, and
// the tries between sleeps) to *spun: by the wall clock for the first kWallSeconds (a wait that
// short was not descheduled: a scheduling quantum is milliseconds), by the thread's CPU clock
// after that. Wall clock alone counted the time a rank sat descheduled while it spun as spun,
// and the compositing work (CPU less spun) came out as 0 where ranks outnumber cores under load
// (mpi_stages at load 7); the CPU clock alone is a system call here (~1.2 us), and two of them in
// every wait raised the communicator's alpha from 0.6 to 2.1 us.
constexpr double kSpinSeconds = 1e-3, kWallSeconds = 20e-6;
template <typename Done>
void waitUntil(Done&& done, double* spun) {
  if (done()) return;
  const auto t0 = Clock::now();
  double cpu0 = -1;  // the thread's CPU clock once the wait has passed kWallSeconds
  int sleepUs = 20;
  bool spinning = true;
  while (!done()) {
    const double waited = secondsSince(t0);
    if (cpu0 < 0 && waited >= kWallSeconds) cpu0 = threadCpuSeconds();
    if (spinning && waited < kSpinSeconds) continue;
    spinning = false;
    std::this_thread::sleep_for(std::chrono::microseconds(sleepUs));
    sleepUs = std::min(sleepUs * 2, 500);
  }
  *spun += cpu0 < 0 ? secondsSince(t0) : kWallSeconds + (threadCpuSeconds() - cpu0);
}

void wait(MPI_Request& req, double* spun) {
  waitUntil(
      [&] {
        int done = 0;
        MPI_Test(&req, &done, MPI_STATUS_IGNORE);
        return done != 0;
      },
      spun);
}

void allreduce(double* v, int n, MPI_Op op, MPI_Comm comm, double* spun) {
  MPI_Request req;
  MPI_Iallreduce(MPI_IN_PLACE, v, n, MPI_DOUBLE, op, comm, &req);
  wait(req, spun);
}

}  // namespace

MpiCommunicator::MpiCommunicator(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

MpiCommunicator::~MpiCommunicator() {
  flush();
}

void MpiCommunicator::allreduceMax(double* v, int n) {
  allreduce(v, n, MPI_MAX, comm_, &spunSeconds_);
}
void MpiCommunicator::allreduceMin(double* v, int n) {
  allreduce(v, n, MPI_MIN, comm_, &spunSeconds_);
}
void MpiCommunicator::allreduceSum(double* v, int n) {
  allreduce(v, n, MPI_SUM, comm_, &spunSeconds_);
}

Verdict MpiCommunicator::firstFailure(const Verdict& mine) {
  // The lowest failing rank speaks for all: MIN over (failed ? rank : size), then it broadcasts
  // its verdict as encodeVerdict's frame (version, kind, length, message), size first.
  int me = mine.failed() ? rank_ : size_, first = size_;
  MPI_Request req;
  MPI_Iallreduce(&me, &first, 1, MPI_INT, MPI_MIN, comm_, &req);
  wait(req, &spunSeconds_);
  if (first == size_) return {};
  Bytes frame;
  if (rank_ == first) frame = encodeVerdict(mine);
  int len = int(std::min<size_t>(frame.size(), INT_MAX));
  MPI_Bcast(&len, 1, MPI_INT, first, comm_);
  frame.resize(size_t(len));
  MPI_Bcast(frame.data(), len, MPI_BYTE, first, comm_);
  return decodeVerdict(frame);
}

void MpiCommunicator::send(int to, int tag, Bytes message) {
  if (message.size() > size_t(INT_MAX))
    throw Error("a compositing message of " + std::to_string(message.size()) +
                " bytes exceeds MPI's 2 GiB limit; use more ranks or a smaller image");
  bytesSent_ += message.size();
  pending_.emplace_back(MPI_REQUEST_NULL, std::move(message));
  auto& p = pending_.back();
  MPI_Isend(p.second.data(), int(p.second.size()), MPI_BYTE, to, tag, comm_, &p.first);
  // Retire finished sends so long schedules do not pile up buffers; their memory is reused.
  for (auto it = pending_.begin(); it != pending_.end();) {
    int done = 0;
    MPI_Test(&it->first, &done, MPI_STATUS_IGNORE);
    if (done) recycle(std::move(it->second));
    it = done ? pending_.erase(it) : std::next(it);
  }
}

Bytes MpiCommunicator::recv(int from, int tag) {
  MPI_Status st;
  waitUntil(
      [&] {
        int arrived = 0;
        MPI_Iprobe(from, tag, comm_, &arrived, &st);
        return arrived != 0;
      },
      &spunSeconds_);
  const auto w0 = Clock::now();
  int count = 0;
  MPI_Get_count(&st, MPI_BYTE, &count);
  // The receive's work: a large one in the thread's CPU time, since wall time also held the
  // seconds a rank sat descheduled where ranks outnumber cores; a small one by the monotonic
  // clock, since a reading of the thread's clock is a system call (~1.2 us here) and two of
  // them made a small message 6x slower than plain MPI's.
  constexpr int kCpuTimedBytes = 64 << 10;
  const double c0 = count >= kCpuTimedBytes ? threadCpuSeconds() : 0;
  Bytes b = spares_.sized(size_t(count));
  MPI_Recv(b.data(), count, MPI_BYTE, from, tag, comm_, MPI_STATUS_IGNORE);
  recvWorkSeconds_ += count >= kCpuTimedBytes ? threadCpuSeconds() - c0 : secondsSince(w0);
  return b;
}

void MpiCommunicator::flush() {
  for (auto& p : pending_) {
    wait(p.first, &spunSeconds_);
    recycle(std::move(p.second));
  }
  pending_.clear();
}

void MpiCommunicator::recycle(Bytes b) {
  spares_.recycle(std::move(b));
}

Bytes MpiCommunicator::spare(size_t bytes) {
  return spares_.sized(bytes);
}

MpiSession::MpiSession(int* argc, char*** argv) {
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided_);
}
MpiSession::~MpiSession() {
  MPI_Finalize();
}

}  // namespace br
#endif

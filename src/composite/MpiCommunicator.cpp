#include "composite/MpiCommunicator.h"

#ifdef BRICKRAY_HAVE_MPI
#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdint>
#include <thread>
#include <vector>

#include "core/Clock.h"
#include "core/Error.h"

namespace br {

namespace {

// Waits until done() (one MPI_Test or MPI_Iprobe: each call also drives MPI's progress). The
// first kQuietPolls tries read no clock: most waits within a compositing round end there (a
// message under way, a send MPI completes at once), and the clock reads of a timed wait (the
// start, every try, the end; 25 ns each on this VM) were 0.07 us of the communicator's 0.2 us a
// message over plain MPI (docs/perf.md, issue 11); those tries count as spun at pollSeconds
// each. After them it spins until kSpinSeconds, as a blocking MPI call would, and then sleeps
// between tries, 20 us doubling up to 500 us (so a wait overshoots by at most about half its
// length, and never by more than 0.5 ms). A blocking MPI call spins for the whole wait: a rank
// waiting for the slowest render (the `wait` stage) burnt 9-11% of the machine's CPU, and where
// ranks outnumber cores (P = 3, 4 on 2) the spinning rank took the core from the very partner it
// waited for. Waits within a compositing round are mostly shorter than the spin (a partner
// encoding its frame); sleeping from the first microseconds made every such wait a scheduler
// wake-up, which under load measured alpha at 0.5 ms. Adds the CPU seconds the thread spent
// waiting (spinning, and the tries between sleeps) to *spun: by the wall clock for the first
// kWallSeconds (a wait that short was not descheduled: a scheduling quantum is milliseconds),
// by the thread's CPU clock after that. Wall clock alone counted the time a rank sat descheduled
// while it spun as spun, and the compositing work (CPU less spun) came out as 0 where ranks
// outnumber cores under load (mpi_stages at load 7); the CPU clock alone is a system call here
// (~1.2 us), and two of them in every wait raised the communicator's alpha from 0.6 to 2.1 us.
constexpr int kQuietPolls = 64;
constexpr double kSpinSeconds = 1e-3, kWallSeconds = 20e-6;
template <typename Done>
void waitUntil(Done&& done, double pollSeconds, double* spun) {
  for (int i = 0; i < kQuietPolls; ++i)
    if (done()) {
      *spun += i * pollSeconds;
      return;
    }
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
  *spun += kQuietPolls * pollSeconds +
           (cpu0 < 0 ? secondsSince(t0) : kWallSeconds + (threadCpuSeconds() - cpu0));
}

// Waits for every request of reqs (MPI_REQUEST_NULL counts as done); status of the first.
void waitFor(MPI_Request* reqs, int n, double pollSeconds, double* spun,
             MPI_Status* first = nullptr) {
  waitUntil(
      [&] {
        int done = 0;
        if (n == 1)
          MPI_Test(reqs, &done, first ? first : MPI_STATUS_IGNORE);
        else
          MPI_Testall(n, reqs, &done, MPI_STATUSES_IGNORE);
        return done != 0;
      },
      pollSeconds, spun);
}

// A tag no message carries (the others: composite/ScheduleRunner.h, app/OpacityExchange.h,
// app/ServeBroadcast.cpp), below MPI_TAG_UB's guaranteed minimum 32767.
constexpr int kUnusedTag = 0x7FFE;

// CPU seconds one try of a wait takes when nothing has arrived: the median of 9 rounds of 64
// probes for a tag no message carries, by the thread's CPU clock and by the wall clock, the
// lesser of the two (one thread's CPU time cannot exceed its wall time; where a core is a rank's
// the wall clock is the finer, as the CPU clock's two reads a round are system calls here). By
// the wall clock alone it was the CPU's time only with a core a rank: where ranks outnumber
// cores Open MPI yields the core in a probe that found nothing (mpi_yield_when_idle), and a try
// took 25-35 us of wall time at P = 8 on 2 cores against 7-8 us of CPU (10 against 5 at P = 4),
// so the tries a wait counts as spun subtracted from the compositing work more than it spent.
double measurePollSeconds(MPI_Comm comm) {
  std::vector<double> cpu, wall;
  for (int round = 0; round < 9; ++round) {
    const double c0 = threadCpuSeconds();
    const auto t0 = Clock::now();
    for (int i = 0; i < 64; ++i) {
      int arrived = 0;
      MPI_Iprobe(MPI_ANY_SOURCE, kUnusedTag, comm, &arrived, MPI_STATUS_IGNORE);
    }
    wall.push_back(secondsSince(t0) / 64);
    cpu.push_back((threadCpuSeconds() - c0) / 64);
  }
  std::nth_element(cpu.begin(), cpu.begin() + 4, cpu.end());
  std::nth_element(wall.begin(), wall.begin() + 4, wall.end());
  return std::min(cpu[4], wall[4]);
}

}  // namespace

MpiCommunicator::MpiCommunicator(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  pollSeconds_ = measurePollSeconds(comm_);
}

MpiCommunicator::~MpiCommunicator() {
  flush();
}

void MpiCommunicator::wait(MPI_Request& req) {
  waitFor(&req, 1, pollSeconds_, &spunSeconds_);
}

void MpiCommunicator::allreduce(double* v, int n, MPI_Op op) {
  MPI_Request req;
  MPI_Iallreduce(MPI_IN_PLACE, v, n, MPI_DOUBLE, op, comm_, &req);
  wait(req);
}

void MpiCommunicator::allreduceMax(double* v, int n) {
  allreduce(v, n, MPI_MAX);
}
void MpiCommunicator::allreduceMin(double* v, int n) {
  allreduce(v, n, MPI_MIN);
}
void MpiCommunicator::allreduceSum(double* v, int n) {
  allreduce(v, n, MPI_SUM);
}

Verdict MpiCommunicator::firstFailure(const Verdict& mine) {
  // The lowest failing rank speaks for all: MIN over (failed ? rank : size), then it broadcasts
  // its verdict as encodeVerdict's frame (version, kind, length, message), size first.
  int me = mine.failed() ? rank_ : size_, first = size_;
  MPI_Request req;
  MPI_Iallreduce(&me, &first, 1, MPI_INT, MPI_MIN, comm_, &req);
  wait(req);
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
  const size_t n = message.size(), head = std::min(n, kHeadBytes);
  bytesSent_ += n;
  // Retire finished sends first, so long schedules do not pile up buffers; their memory is reused.
  retireSends();
  pending_.push_back({{MPI_REQUEST_NULL, MPI_REQUEST_NULL}, std::move(message)});
  Pending& p = pending_.back();  // the vector may move p, never the bytes its Bytes holds
  std::byte* data = p.bytes.data();
  MPI_Isend(data, int(head), MPI_BYTE, to, tag, comm_, &p.req[0]);
  if (n >= kHeadBytes) MPI_Isend(data + head, int(n - head), MPI_BYTE, to, tag, comm_, &p.req[1]);
}

void MpiCommunicator::retireSends() {
  for (size_t i = 0; i < pending_.size();) {
    int done = 0;
    MPI_Testall(2, pending_[i].req, &done, MPI_STATUSES_IGNORE);
    if (!done) {
      ++i;
      continue;
    }
    recycle(std::move(pending_[i].bytes));
    if (i + 1 < pending_.size()) pending_[i] = std::move(pending_.back());
    pending_.pop_back();
  }
}

Bytes MpiCommunicator::recv(int from, int tag) {
  // The head: a receive posted for kHeadBytes, matched as the message arrives (no probe).
  Bytes b = spares_.atLeast(kHeadBytes);
  MPI_Request req;
  MPI_Irecv(b.data(), int(kHeadBytes), MPI_BYTE, from, tag, comm_, &req);
  MPI_Status st;
  waitFor(&req, 1, pollSeconds_, &spunSeconds_, &st);
  int head = 0;
  MPI_Get_count(&st, MPI_BYTE, &head);
  if (size_t(head) < kHeadBytes) {
    b.resize(size_t(head));  // shrinks: no writes
    return b;
  }
  // The tail: the next message from `from` with `tag` (MPI keeps a pair's order within a tag).
  waitUntil(
      [&] {
        int arrived = 0;
        MPI_Iprobe(from, tag, comm_, &arrived, &st);
        return arrived != 0;
      },
      pollSeconds_, &spunSeconds_);
  const auto w0 = Clock::now();
  int tail = 0;
  MPI_Get_count(&st, MPI_BYTE, &tail);
  const size_t n = kHeadBytes + size_t(tail);
  // The receive's work: a large one in the thread's CPU time, since wall time also held the
  // seconds a rank sat descheduled where ranks outnumber cores; a small one by the monotonic
  // clock, since a reading of the thread's clock is a system call (~1.2 us here) and two of
  // them made a small message 6x slower than plain MPI's.
  constexpr size_t kCpuTimedBytes = 64 << 10;
  const double c0 = n >= kCpuTimedBytes ? threadCpuSeconds() : 0;
  if (b.capacity() < n) {
    // The head's buffer cannot hold the whole: the spare that does (or one grown to), the head
    // copied over (kHeadBytes).
    Bytes whole = spares_.atLeast(n);
    std::copy_n(b.begin(), kHeadBytes, whole.begin());
    recycle(std::move(b));
    b = std::move(whole);
  }
  b.resize(n);
  MPI_Recv(b.data() + kHeadBytes, tail, MPI_BYTE, from, tag, comm_, MPI_STATUS_IGNORE);
  recvWorkSeconds_ += n >= kCpuTimedBytes ? threadCpuSeconds() - c0 : secondsSince(w0);
  return b;
}

void MpiCommunicator::flush() {
  for (Pending& p : pending_) {
    waitFor(p.req, 2, pollSeconds_, &spunSeconds_);
    recycle(std::move(p.bytes));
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

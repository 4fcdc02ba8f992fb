// MPI_Ibcast polled with sleeps of up to 2 ms; other communicators (ranks as threads in tests)
// send point to point from rank 0.
#include "app/ServeBroadcast.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <cstdlib>
#include <iostream>
#include <thread>

#include "core/Clock.h"
#ifdef BRICKRAY_HAVE_MPI
#include <mpi.h>
#endif

namespace br {
namespace {

constexpr int kCommandTag = 0x5e7e;

#ifdef BRICKRAY_HAVE_MPI
void waitPolitely(MPI_Request& req, int rank, const std::atomic<bool>& stop, double patience) {
  auto since = Clock::now();
  bool stopping = false;
  int sleepUs = 50;
  for (;;) {
    int done = 0;
    MPI_Test(&req, &done, MPI_STATUS_IGNORE);
    if (done) return;
    if (rank != 0 && stop.load()) {
      if (!stopping) stopping = true, since = Clock::now();
      if (secondsSince(since) > patience) {
        std::cerr << "brickray: rank " << rank << " was told to stop and rank 0 did not end the "
                  << "job; ending this rank.\n";
        std::_Exit(1);
      }
    }
    std::this_thread::sleep_for(std::chrono::microseconds(sleepUs));
    sleepUs = std::min(sleepUs * 2, 2000);
  }
}
#endif

}  // namespace

void broadcastCommand(Communicator& comm, std::string& bytes, const std::atomic<bool>& stop,
                      double patience) {
  if (comm.size() == 1) return;
#ifdef BRICKRAY_HAVE_MPI
  if (const void* c = comm.mpiComm()) {
    MPI_Comm mc = *static_cast<const MPI_Comm*>(c);
    unsigned long long n = bytes.size();
    MPI_Request req;
    // Rank 0 has the command and only waits for its sends (a blocking wait, which polls: with
    // sleeps between tests it lost 1-6 ms a frame); the others wait politely, idle for as long
    // as nobody uses the viewer.
    auto wait = [&] {
      if (comm.rank() == 0)
        MPI_Wait(&req, MPI_STATUS_IGNORE);
      else
        waitPolitely(req, comm.rank(), stop, patience);
    };
    MPI_Ibcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, mc, &req);
    wait();
    bytes.resize(size_t(n));
    MPI_Ibcast(bytes.data(), int(n), MPI_CHAR, 0, mc, &req);
    wait();
    return;
  }
#endif
  (void)stop, (void)patience;
  if (comm.rank() == 0) {
    for (int r = 1; r < comm.size(); ++r) {
      Bytes b(bytes.size());
      std::memcpy(b.data(), bytes.data(), bytes.size());
      comm.send(r, kCommandTag, std::move(b));
    }
    comm.flush();
  } else {
    Bytes b = comm.recv(0, kCommandTag);
    bytes.assign(reinterpret_cast<const char*>(b.data()), b.size());
  }
}

}  // namespace br

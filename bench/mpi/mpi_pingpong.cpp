// Ping-pong between ranks 0 and 1: what plain MPI achieves (preallocated buffers, MPI_Send and
// MPI_Recv), what brickray's MpiCommunicator achieves for the same messages, and what the auto
// compositor's start-up measurement (measureCosts) concludes, in one run so they compare.
// Usage: mpirun -np P brickray_mpi_pingpong [REPS]   (docs/perf.md, issue 11). Ranks 0 and 1
// ping-pong; with P > 2 the others wait in MPI_Finalize, so that the link is timed as the
// compositors of a P-rank job see it (Open MPI yields the core in its waits when the ranks
// outnumber the cores, which costs a 2-rank job nothing and a 3-rank job on 2 cores ~5 us).
#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "composite/CostModel.h"
#include "composite/MpiCommunicator.h"
#include "core/Clock.h"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// One-way seconds per message (half a round trip), the median over reps; with `least`, the
// least of them there (what the link allows: a round trip descheduled is only slower).
template <typename RoundTrip>
double oneWay(int reps, RoundTrip&& trip, double* least = nullptr) {
  for (int i = 0; i < 3; ++i) trip();  // warm up the path and the buffers
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = br::Clock::now();
    trip();
    t.push_back(br::secondsSince(t0) / 2);
  }
  if (least) *least = *std::min_element(t.begin(), t.end());
  return median(t);
}

// brickray's communicator before issue 11, for the before/after comparison in one run: a copy
// of the message per send, and per receive a probe and a fresh zero-filled buffer.
void oldSend(const br::Bytes& msg, int to) {
  br::Bytes copy = msg;
  MPI_Request q;
  MPI_Isend(copy.data(), int(copy.size()), MPI_BYTE, to, 9, MPI_COMM_WORLD, &q);
  MPI_Wait(&q, MPI_STATUS_IGNORE);
}
br::Bytes oldRecv(int from) {
  MPI_Status st;
  MPI_Probe(from, 9, MPI_COMM_WORLD, &st);
  int count = 0;
  MPI_Get_count(&st, MPI_BYTE, &count);
  br::Bytes b(static_cast<size_t>(count));
  MPI_Recv(b.data(), count, MPI_BYTE, from, 9, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return b;
}
void oldTrip(br::Bytes& msg, int r) {
  if (r == 0) {
    oldSend(msg, 1);
    msg = oldRecv(1);
  } else {
    msg = oldRecv(0);
    oldSend(msg, 0);
  }
}

}  // namespace

int main(int argc, char** argv) {
  br::MpiSession session(&argc, &argv);
  br::MpiCommunicator comm;
  const int reps = argc > 1 ? std::atoi(argv[1]) : 50;
  const int r = comm.rank();
  if (comm.size() < 2) {
    std::fprintf(stderr, "brickray_mpi_pingpong: run it on 2 ranks (mpirun -np 2)\n");
    return 2;
  }
  const std::vector<size_t> sizes = {8, 256 << 10, 1 << 20, 4 << 20};
  if (r == 0)
    std::printf("%-10s %12s %12s %12s %12s %12s %12s %12s %12s\n", "bytes", "MPI s", "MPI B/s",
                "comm s", "comm B/s", "old comm s", "old B/s", "MPI least s", "least B/s");
  double alphaMpi = 0, alphaComm = 0, alphaOld = 0, alphaLeast = 0;
  for (size_t bytes : sizes) {
    double mpi = 0, viaComm = 0, old = 0, least = 0;
    if (r < 2) {
      std::vector<char> buf(bytes, 1);
      mpi = oneWay(
          reps,
          [&] {
            if (r == 0) {
              MPI_Send(buf.data(), int(bytes), MPI_BYTE, 1, 7, MPI_COMM_WORLD);
              MPI_Recv(buf.data(), int(bytes), MPI_BYTE, 1, 7, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            } else {
              MPI_Recv(buf.data(), int(bytes), MPI_BYTE, 0, 7, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
              MPI_Send(buf.data(), int(bytes), MPI_BYTE, 0, 7, MPI_COMM_WORLD);
            }
          },
          &least);
      br::Bytes msg(bytes);
      viaComm = oneWay(reps, [&] {
        if (r == 0) {
          comm.send(1, 8, std::move(msg));
          msg = comm.recv(1, 8);
        } else {
          msg = comm.recv(0, 8);
          comm.send(0, 8, std::move(msg));
        }
        comm.flush();
      });
      br::Bytes m(bytes);
      old = oneWay(reps, [&] { oldTrip(m, r); });
    }
    if (bytes == 8) alphaMpi = mpi, alphaComm = viaComm, alphaOld = old, alphaLeast = least;
    if (r == 0)
      std::printf("%-10zu %12.3g %12.3g %12.3g %12.3g %12.3g %12.3g %12.3g %12.3g\n", bytes, mpi,
                  bytes == 8 ? 0.0 : double(bytes) / (mpi - alphaMpi), viaComm,
                  bytes == 8 ? 0.0 : double(bytes) / (viaComm - alphaComm), old,
                  bytes == 8 ? 0.0 : double(bytes) / (old - alphaOld), least,
                  bytes == 8 ? 0.0 : double(bytes) / (least - alphaLeast));
  }
  // The old start-up measurement: the mean of 8 round trips of 8 bytes and of 4 of 256 KiB over
  // the old path, beta from their difference; 5 times, to show its spread.
  for (int k = 0; k < 5 && r < 2; ++k) {
    auto mean = [&](size_t bytes, int reps) {
      br::Bytes m(bytes);
      auto t0 = br::Clock::now();
      for (int i = 0; i < reps; ++i) oldTrip(m, r);
      return br::secondsSince(t0) / (2.0 * reps);
    };
    mean(8, 2);
    const double small = mean(8, 8), big = mean(size_t(1) << 18, 4);
    if (r == 0)
      std::printf("old measurement %d: alpha %.3g s, beta %.3g B/s\n", k, small,
                  big > small ? double(1 << 18) / (big - small) : 0.0);
  }
  for (int h : {256, 933}) {
    const br::CommCosts c = br::measureCosts(comm, 1024, h);
    if (r == 0)
      std::printf(
          "auto's measureCosts at 1024x%d: alpha %.3g s, beta %.3g B/s, gamma %.3g s/pixel, mu "
          "%.3g s/pixel\n",
          h, c.alpha, c.secondsPerByte > 0 ? 1 / c.secondsPerByte : 0.0, c.secondsPerPixel,
          c.secondsPerPixelCopied);
  }
  return 0;
}

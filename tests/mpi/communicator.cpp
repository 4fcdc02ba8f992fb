// Real MPI: MpiCommunicator's messages arrive whole, exact and in order, whatever their length
// against the head it sends them in (composite/MpiCommunicator.h: the first 2 KiB, then the
// rest), with two tags interleaved and buffers reused from message to message. Run under
// mpirun at several rank counts (tests/CMakeLists.txt); every rank sends to every other. Prints
// each mismatch and exits non-zero on any.
#include <mpi.h>

#include <cstdio>
#include <vector>

#include "composite/MpiCommunicator.h"

namespace {

// Byte i of message k from `from` to `to` with `tag`: differs in every one of them.
std::byte pattern(int from, int to, int tag, int k, size_t i) {
  return std::byte((i * 131 + size_t(k) * 17 + size_t(from) * 7 + size_t(to) * 3 + size_t(tag)) &
                   0xFF);
}

}  // namespace

int main(int argc, char** argv) {
  br::MpiSession session(&argc, &argv);
  br::MpiCommunicator comm;
  const int me = comm.rank(), P = comm.size();
  // Around the head's 2 KiB on both sides, an empty message, and large ones.
  const std::vector<size_t> sizes = {0,    1,     2047,  2048,    2049,          4096,
                                     3000, 65535, 65536, 1 << 20, (3 << 20) + 5, 10};
  constexpr int kA = 0x100, kB = 0x101;
  int bad = 0;
  for (int round = 0; round < 3; ++round) {  // later rounds reuse the kept buffers
    // Tag A carries the sizes in order, tag B in reverse, all sent before any is received.
    for (int to = 0; to < P; ++to) {
      if (to == me) continue;
      for (int tag : {kA, kB})
        for (size_t k = 0; k < sizes.size(); ++k) {
          const size_t n = sizes[tag == kA ? k : sizes.size() - 1 - k];
          br::Bytes m = comm.spare(n);
          for (size_t i = 0; i < n; ++i) m[i] = pattern(me, to, tag, int(k), i);
          comm.send(to, tag, std::move(m));
        }
    }
    // B first: A's messages wait in MPI's queue meanwhile, heads and rests alike.
    for (int from = 0; from < P; ++from) {
      if (from == me) continue;
      for (int tag : {kB, kA})
        for (size_t k = 0; k < sizes.size(); ++k) {
          const size_t n = sizes[tag == kA ? k : sizes.size() - 1 - k];
          br::Bytes m = comm.recv(from, tag);
          size_t wrong = m.size() == n ? 0 : 1;
          for (size_t i = 0; i < m.size() && i < n; ++i)
            wrong += m[i] != pattern(from, me, tag, int(k), i);
          if (wrong) {
            std::fprintf(stderr,
                         "rank %d, round %d: message %zu of tag %d from %d: %zu bytes, expected "
                         "%zu, %zu wrong\n",
                         me, round, k, tag, from, m.size(), n, wrong);
            ++bad;
          }
          comm.recycle(std::move(m));
        }
    }
    comm.flush();
  }
  if (comm.spunSeconds() < 0 || comm.recvWorkSeconds() < 0) {
    std::fprintf(stderr, "rank %d: negative spun or receive seconds\n", me);
    ++bad;
  }
  double anyBad = bad;
  comm.allreduceMax(&anyBad, 1);
  if (me == 0) std::printf("communicator at P = %d: %s\n", P, anyBad > 0 ? "FAILED" : "passed");
  return anyBad > 0 ? 1 : 0;
}

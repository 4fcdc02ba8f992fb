// The Communicator over MPI (built with -DBRICKRAY_MPI=ON). Only the thread that called
// MPI_Init_thread calls into it (MPI_THREAD_FUNNELED): rendering threads never touch MPI.
#pragma once
#ifdef BRICKRAY_HAVE_MPI
#include <mpi.h>

#include <vector>

#include "core/Communicator.h"
#include "core/SparePool.h"

namespace br {

class MpiCommunicator final : public Communicator {
 public:
  explicit MpiCommunicator(MPI_Comm comm = MPI_COMM_WORLD);
  ~MpiCommunicator() override;
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void allreduceMax(double* v, int n) override;
  void allreduceMin(double* v, int n) override;
  void allreduceSum(double* v, int n) override;
  Verdict firstFailure(const Verdict& mine) override;
  void send(int to, int tag, Bytes message) override;
  Bytes recv(int from, int tag) override;
  void flush() override;
  void recycle(Bytes b) override;
  Bytes spare(size_t bytes) override;
  const void* mpiComm() const override { return &comm_; }

 private:
  // A message goes as two MPI messages of one tag, its first kHeadBytes (all of it, if shorter)
  // and, when it is that long or longer, the rest (possibly empty): the receiver posts a receive
  // for the head before it arrives, so a short message is matched on arrival with no probe
  // (a probe and a receive cost 0.1 us a message more than a posted receive here, docs/perf.md),
  // and probes for the rest, whose length the head's tells it is there. 2 KiB: under the eager
  // limits of shared memory transports (Open MPI's vader 4 KiB), and above the compositors'
  // short frames (an empty region's header).
  static constexpr size_t kHeadBytes = 2048;
  struct Pending {
    MPI_Request req[2];  // the head's, the rest's (MPI_REQUEST_NULL when not sent)
    Bytes bytes;         // lives here until both complete
  };
  void wait(MPI_Request& req);
  void allreduce(double* v, int n, MPI_Op op);
  void retireSends();

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  double pollSeconds_ = 0;  // one try of a wait when nothing has arrived (measured)
  // Sends in flight, in no order: the buffer lives here until its requests complete.
  std::vector<Pending> pending_;
  // Buffers of finished messages, for recv() and spare() to reuse.
  SparePool spares_;
};

// MPI_Init_thread (asking for MPI_THREAD_FUNNELED) / MPI_Finalize for main().
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  // The thread level MPI_Init_thread provided (MPI_THREAD_SINGLE ... MPI_THREAD_MULTIPLE).
  int providedThreadLevel() const { return provided_; }

 private:
  int provided_ = MPI_THREAD_SINGLE;
};

}  // namespace br
#endif

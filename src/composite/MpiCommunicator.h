// The Communicator over MPI (built with -DBRICKRAY_MPI=ON). Only the thread that called
// MPI_Init_thread calls into it (MPI_THREAD_FUNNELED): rendering threads never touch MPI.
#pragma once
#ifdef BRICKRAY_HAVE_MPI
#include <mpi.h>

#include <list>
#include <utility>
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
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  // Sends in flight: the buffer lives here until MPI_Wait completes its request (flush()).
  std::list<std::pair<MPI_Request, Bytes>> pending_;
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

// The seam for distributed rendering: the few collectives a frame needs. The single-process
// implementation is here; the MPI one (and threads-as-ranks for tests) sit on top later.
#pragma once
#include <string>

namespace br {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Element-wise reductions over all ranks, in place. Every rank must call them in the same order.
  virtual void allreduceMax(double* v, int n) = 0;
  virtual void allreduceMin(double* v, int n) = 0;
  virtual void allreduceSum(double* v, int n) = 0;
  // Every rank learns whether any rank failed, and rank 0's message, so all reach one verdict.
  virtual bool anyFailed(bool failed, std::string& message) = 0;
};

class SingleProcess final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void allreduceMax(double*, int) override {}
  void allreduceMin(double*, int) override {}
  void allreduceSum(double*, int) override {}
  bool anyFailed(bool failed, std::string&) override { return failed; }
};

}  // namespace br

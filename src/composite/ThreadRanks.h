// Ranks as threads inside one process: the same Communicator the MPI build uses, so tests run
// every compositor's real code path for P = 1..64 in milliseconds. Each rank is a std::thread
// (this is a test harness for parallel code, not a rendering thread pool).
#pragma once
#include <functional>

#include "core/Communicator.h"

namespace br {

// Runs fn(comm) on `ranks` threads, each with its own rank's communicator, and waits for all.
// An exception on any rank is rethrown here after every thread ended; a rank that throws
// while others wait in a collective would hang them, so fn must reach verdicts with firstFailure.
void runThreadRanks(int ranks, const std::function<void(Communicator&)>& fn);

}  // namespace br

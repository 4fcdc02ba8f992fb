// How brickray serve's frame commands travel from rank 0 to every rank: a length then the bytes.
// Over MPI the other ranks wait in a non-blocking broadcast that they poll with short sleeps, so an
// idle engine does not keep a core per rank busy; a rank that dies ends the job through mpirun
// (Open MPI's default error manager kills the other ranks and exits non-zero).
#pragma once
#include <atomic>
#include <string>

#include "core/Communicator.h"

namespace br {

// Collective: rank 0's `bytes` on every rank. Called from the thread that called MPI_Init.
// `stop`: this rank's SIGINT/SIGTERM flag; a rank other than 0 that has been told to stop and
// hears nothing from rank 0 for `patience` seconds ends itself with status 1 (so that mpirun
// ends the job) instead of waiting forever.
void broadcastCommand(Communicator& comm, std::string& bytes, const std::atomic<bool>& stop,
                      double patience = 4.0);

}  // namespace br

// Whether a launcher (mpirun, mpiexec, srun) started this process as one rank of a job, read
// from the environment the launchers set. A build with MPI initialises MPI then; a build without
// MPI must refuse, or P copies of one process would race to write the same files.
#pragma once
#include <functional>
#include <string>

namespace br {

struct Launch {
  bool underLauncher = false;  // some launcher variable is set
  int ranks = 0;               // ranks the launcher started; 0 when it does not say
  int rank = 0;                // this process's rank; 0 when the launcher does not say
  std::string variable;        // the variable that told, for messages ("OMPI_COMM_WORLD_SIZE=4")
};

// `env` is getenv or a stand-in for tests. Open MPI (OMPI_COMM_WORLD_SIZE), MPICH/Hydra and
// Intel MPI (PMI_SIZE), PMIx (PMIX_RANK, no size), Slurm's srun (SLURM_STEP_NUM_TASKS; a batch
// script's own environment, without a step, is not a launch).
Launch detectLaunch(const std::function<const char*(const char*)>& env);

// The refusal of a build without MPI started as one of several ranks (or of an unknown number);
// empty when it may run as one process. Every rank refuses; rank 0 alone prints it.
std::string refuseWithoutMpi(const Launch& l);

}  // namespace br

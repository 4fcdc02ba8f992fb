#include "app/Launcher.h"

#include <algorithm>
#include <cstdlib>

namespace br {

Launch detectLaunch(const std::function<const char*(const char*)>& env) {
  Launch l;
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_STEP_NUM_TASKS"}) {
    const char* s = env(v);
    if (!s) continue;
    char* end = nullptr;
    long n = std::strtol(s, &end, 10);
    l.underLauncher = true;
    if (end != s && *end == '\0' && n > l.ranks && n < (1L << 30)) {
      l.ranks = int(n);
      l.variable = std::string(v) + "=" + s;
    }
  }
  for (const char* v : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK", "SLURM_PROCID"}) {
    const char* s = env(v);
    if (!s || (std::string(v) == "SLURM_PROCID" && !env("SLURM_STEP_NUM_TASKS"))) continue;
    l.underLauncher = true;
    if (l.variable.empty()) l.variable = std::string(v) + "=" + s;
    l.rank = std::max(l.rank, std::atoi(s));
  }
  return l;
}

std::string refuseWithoutMpi(const Launch& l) {
  if (!l.underLauncher || l.ranks == 1) return "";
  std::string as =
      l.ranks > 1 ? "one of " + std::to_string(l.ranks) + " ranks" : "a rank of an MPI job";
  return "this brickray was built without MPI but was started as " + as + " (" + l.variable +
         "); run it without mpirun/srun, or build it with -DBRICKRAY_MPI=ON.";
}

}  // namespace br

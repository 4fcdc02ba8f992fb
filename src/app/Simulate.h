// `brickray simulate`: a compositor's real schedule replayed over a network model
// (composite/Simulator.h), printed as a table of rounds or as JSON.
#pragma once
#include <iosfwd>
#include <string>

namespace br {

struct SimulateArgs {
  int ranks = 0;
  std::string image = "1024x933";
  std::string compositor;
  double active = 1;
  std::string network = "local";
  std::string calibration;  // a stats JSON (cost_ops, cost_layout): the calibrated replay
  bool json = false;
};

// Prints the simulation to `out`; throws UsageError or InputError for bad arguments or a bad
// network file. Runs on one process (rank 0 alone calls it).
int runSimulate(const SimulateArgs& a, std::ostream& out);

}  // namespace br

// `brickray simulate`: parses the arguments, builds the schedule with the registry the
// compositors use, simulates it and prints it.
#include "app/Simulate.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>

#include "composite/Compositor.h"
#include "composite/ScheduleRunner.h"
#include "composite/Simulator.h"
#include "core/Error.h"

namespace br {
namespace {

constexpr int kMaxRanks = 1 << 20;

void imageSize(const std::string& s, int& w, int& h) {
  long long a = 0, b = 0;
  char x = 0, extra = 0;
  const bool ok = std::sscanf(s.c_str(), "%lld%c%lld%c", &a, &x, &b, &extra) == 3 &&
                  (x == 'x' || x == 'X') && a >= 1 && b >= 1 && a <= 32768 && b <= 32768;
  if (!ok)
    throw UsageError("--image must be WIDTHxHEIGHT from 1x1 to 32768x32768, not '" + s + "'");
  w = int(a), h = int(b);
}

const ScheduleEntry& entryNamed(const std::string& name) {
  std::string all;
  for (const ScheduleEntry& e : scheduleRegistry()) {
    if (name == e.name) return e;
    all += (all.empty() ? "" : ", ") + std::string(e.name);
  }
  throw UsageError("simulate has no compositor '" + name + "'; expected one of " + all +
                   " (auto chooses at run time and has no schedule of its own).");
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

void printTable(const SimulateArgs& a, const NetworkModel& net, const Simulation& sim,
                std::ostream& out) {
  out << a.compositor << ", " << a.ranks << " ranks, " << a.image << ", active "
      << fmt("%g", a.active) << ", network " << net.name << "\n";
  out << "round      messages          bytes  max-rank-bytes   wire-ms   link-ms  stretch  "
         "blend-ms     time-ms  busiest link\n";
  char b[240];
  for (const SimulatedRound& r : sim.rounds) {
    std::snprintf(b, sizeof b, "%-7s %11lld %14.0f %15.0f %9.4f %9.4f %8.2f %9.4f %11.4f",
                  r.label.c_str(), (long long)r.messages, r.bytes, r.maxRankBytes,
                  r.wireSeconds * 1e3, r.linkSeconds * 1e3, r.stretch, r.blendSeconds * 1e3,
                  r.seconds * 1e3);
    out << b << (r.busiestLink.empty() ? "" : "  " + r.busiestLink) << "\n";
  }
  std::snprintf(b, sizeof b, "%-7s %11lld %14.0f %65.4f\n", "total", (long long)sim.messages,
                sim.bytes, sim.seconds * 1e3);
  out << b;
}

void printJson(const SimulateArgs& a, const NetworkModel& net, const Simulation& sim,
               std::ostream& out) {
  nlohmann::json rounds = nlohmann::json::array();
  for (const SimulatedRound& r : sim.rounds)
    rounds.push_back({{"round", r.label},
                      {"messages", r.messages},
                      {"bytes", r.bytes},
                      {"max_rank_bytes", r.maxRankBytes},
                      {"wire_s", r.wireSeconds},
                      {"link_s", r.linkSeconds},
                      {"busiest_link", r.busiestLink},
                      {"stretch", r.stretch},
                      {"blend_s", r.blendSeconds},
                      {"copy_s", r.copySeconds},
                      {"seconds", r.seconds}});
  nlohmann::json j = {
      {"compositor", a.compositor}, {"ranks", a.ranks},    {"image", a.image},
      {"active", a.active},         {"network", net.name}, {"rounds", rounds},
      {"messages", sim.messages},   {"bytes", sim.bytes},  {"seconds", sim.seconds}};
  out << j.dump(2) << "\n";
}

// The calibration in a stats file (StatsFile.cpp's cost_ops and cost_layout). The layout is
// used only where the run had `ranks` ranks and a w x h image; *f becomes its active fraction.
Calibration loadCalibration(const std::string& path, int ranks, int w, int h, double* f) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot read the calibration file " + path);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("cost_ops") || !j["cost_ops"].is_object())
    throw InputError(path + " is not a brickray stats file with cost_ops (a bench run's --stats, " +
                     "more than one rank)");
  Calibration cal;
  try {
    for (int k = 0; k < kCostOps; ++k) {
      const auto& v = j["cost_ops"].at(costOpName(CostOp(k)));
      cal.costs.op[k] = {v.at(0).get<double>(), v.at(1).get<double>(), v.at(2).get<double>()};
    }
    const auto& L = j.at("cost_layout");
    const std::vector<int> owners = L.at("owners").get<std::vector<int>>();
    const std::vector<int> rects = L.at("rects").get<std::vector<int>>();
    const std::vector<double> active = L.at("active").get<std::vector<double>>();
    const std::vector<double> local = L.at("local_ops").get<std::vector<double>>();
    const std::vector<int> image = j.at("image").get<std::vector<int>>();
    const int runRanks = owners.empty() ? 0 : *std::max_element(owners.begin(), owners.end()) + 1;
    if (runRanks == ranks && image.size() == 2 && image[0] == w && image[1] == h &&
        rects.size() == 4 * owners.size() && active.size() == owners.size()) {
      cal.owners = owners;
      for (size_t p = 0; p < owners.size(); ++p)
        cal.layout.rects.push_back(
            {rects[4 * p], rects[4 * p + 1], rects[4 * p + 2], rects[4 * p + 3]});
      cal.layout.active = active;
      *f = activeFraction(cal.layout, w, h);
      if (local.size() == size_t(ranks) * kCostOps * 3)
        for (int r = 0; r < ranks; ++r) {
          OpCounts o;
          for (int k = 0; k < kCostOps; ++k) {
            const double* v = local.data() + (size_t(r) * kCostOps + size_t(k)) * 3;
            o.calls[k] = v[0], o.n[k] = v[1], o.m[k] = v[2];
          }
          cal.local.push_back(o);
        }
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": " + e.what());
  }
  return cal;
}

}  // namespace

int runSimulate(const SimulateArgs& a, std::ostream& out) {
  if (a.ranks < 1 || a.ranks > kMaxRanks)
    throw UsageError("--ranks must be from 1 to " + std::to_string(kMaxRanks) + ", not " +
                     std::to_string(a.ranks));
  if (!(a.active >= 0 && a.active <= 1))
    throw UsageError("--active must be a fraction from 0 to 1, not " + fmt("%g", a.active));
  int w = 0, h = 0;
  imageSize(a.image, w, h);
  const ScheduleEntry& entry = entryNamed(a.compositor);
  const NetworkModel net = loadNetwork(a.network);
  Simulation sim;
  if (a.calibration.empty()) {
    sim = simulateSchedule(entry.build(a.ranks, w, h, 0), net, a.active);
  } else {
    double f = a.active;
    const Calibration cal = loadCalibration(a.calibration, a.ranks, w, h, &f);
    // With the run's layout the schedule runs over its positions (fragments), rooted where
    // rank 0 sits, as the compositor ran it.
    const int positions = cal.owners.empty() ? a.ranks : int(cal.owners.size());
    const int rank0 = cal.owners.empty() ? 0 : firstPositionsOf(cal.owners, a.ranks)[0];
    const int root = entry.usesRank0Position ? rank0 : 0;
    sim = simulateCalibrated(entry.build(positions, w, h, root), net, cal, f, rank0);
  }
  if (a.json)
    printJson(a, net, sim, out);
  else
    printTable(a, net, sim, out);
  return 0;
}

}  // namespace br

// The compositing simulator: walks a schedule round by round with the model of Simulator.h.
#include "composite/Simulator.h"

#include <algorithm>
#include <cmath>

#include "composite/SparseImage.h"
#include "core/Error.h"

namespace br {
namespace {

// What one position does in a round.
struct Endpoint {
  double msgIn = 0, msgOut = 0, bytesIn = 0, bytesOut = 0, pixelsIn = 0, linkSeconds = 0;
  double pixelsCopied = 0;
  int hops = 0;
};

struct Message {
  int from, to;
  double bytes, pixels;
};

class RoundModel {
 public:
  RoundModel(const NetworkModel& m, const NetworkRoutes& routes, int ranks)
      : m_(m), routes_(routes), ends_(size_t(ranks)), load_(size_t(routes.linkCount()), 0.0) {}

  // Pass 1: every message's endpoints and the load it puts on its links.
  void add(const Message& msg) {
    Endpoint& out = ends_[size_t(msg.from)];
    Endpoint& in = ends_[size_t(msg.to)];
    const Route r = routes_.route(msg.from, msg.to);
    out.msgOut += 1, out.bytesOut += msg.bytes, out.hops = std::max(out.hops, r.hops);
    out.pixelsCopied += msg.pixels;  // encoded
    in.msgIn += 1, in.bytesIn += msg.bytes, in.pixelsIn += msg.pixels;
    in.hops = std::max(in.hops, r.hops);
    for (int i = 0; i < r.links; ++i) load_[size_t(r.link[i])] += msg.bytes;
    round_.messages += 1, round_.bytes += msg.bytes;
  }

  // Pixels a position copies off the wire (kept into its next buffer, or its own region).
  void copy(size_t position, double pixels) { ends_[position].pixelsCopied += pixels; }
  void setCopy(size_t position, double pixels) { ends_[position].pixelsCopied = pixels; }

  // Pass 2 (after every add): each message's endpoints wait for the busiest link it crosses.
  void contend(const Message& msg) {
    const Route r = routes_.route(msg.from, msg.to);
    double t = 0;
    for (int i = 0; i < r.links; ++i)
      t = std::max(t, load_[size_t(r.link[i])] / routes_.linkBytesPerSecond(r.link[i]));
    Endpoint& out = ends_[size_t(msg.from)];
    Endpoint& in = ends_[size_t(msg.to)];
    out.linkSeconds = std::max(out.linkSeconds, t);
    in.linkSeconds = std::max(in.linkSeconds, t);
  }

  SimulatedRound finish(std::string label) {
    round_.label = std::move(label);
    double free = 0;  // the round's time without contention
    for (const Endpoint& e : ends_) {
      const double bytes = std::max(e.bytesIn, e.bytesOut);
      const double wire = bytes / m_.bytesPerSecond;
      const double copied = m_.secondsPerPixelCopied * e.pixelsCopied;
      const double rest = m_.alpha * std::max(e.msgIn, e.msgOut) + m_.hopLatency * e.hops +
                          m_.secondsPerPixel * e.pixelsIn + copied;
      const double t = rest + std::max(wire, e.linkSeconds);
      free = std::max(free, rest + wire);
      round_.maxRankBytes = std::max(round_.maxRankBytes, bytes);
      round_.wireSeconds = std::max(round_.wireSeconds, wire);
      round_.blendSeconds = std::max(round_.blendSeconds, m_.secondsPerPixel * e.pixelsIn);
      round_.copySeconds = std::max(round_.copySeconds, copied);
      round_.seconds = std::max(round_.seconds, t);
    }
    if (free > 0) round_.stretch = round_.seconds / free;
    for (size_t l = 0; l < load_.size(); ++l) {
      if (load_[l] == 0) continue;
      const double t = load_[l] / routes_.linkBytesPerSecond(int64_t(l));
      if (t > round_.linkSeconds) {
        round_.linkSeconds = t;
        round_.busiestLink = routes_.linkName(int64_t(l));
      }
    }
    return round_;
  }

 private:
  const NetworkModel& m_;
  const NetworkRoutes& routes_;
  std::vector<Endpoint> ends_;
  std::vector<double> load_;  // bytes per link
  SimulatedRound round_;
};

// The sparse frame of a region of `pixels` pixels and `rows` rows at density d.
Message frame(int from, int to, const Rect& region, double d) {
  const double active = double(region.area()) * d;
  const double runs = d >= 1 ? 1 : double(region.height());
  return {from, to,
          double(kSparseHeaderBytes) + double(kSparseRunBytes) * runs +
              double(kSparsePixelBytes) * active,
          active};
}

}  // namespace

Simulation simulateSchedule(const Schedule& s, const NetworkModel& m, double f) {
  BR_CHECK(f >= 0 && f <= 1);
  const size_t P = size_t(s.ranks);
  const NetworkRoutes routes(m, s.ranks);
  auto density = [&](double g) { return f >= 1 ? 1.0 : 1.0 - std::pow(1.0 - f, g); };
  std::vector<double> g(P, 1.0);  // partials composited into each position's data
  Simulation sim;
  if (m.secondsPerPixelCopied > 0 && P > 0) {
    RoundModel local(m, routes, s.ranks);
    local.copy(0, (0.5 + f) * double(s.width) * double(s.height));
    sim.rounds.push_back(local.finish("local"));
  }
  for (size_t r = 0; r < s.rounds.size(); ++r) {
    const Round& round = s.rounds[r];
    RoundModel model(m, routes, s.ranks);
    std::vector<double> d(P);
    for (size_t p = 0; p < P; ++p) d[p] = density(g[p]);
    auto message = [&](const Transfer& t) {
      return frame(t.from, t.to, t.region, d[size_t(t.from)]);
    };
    for (const Transfer& t : round.transfers) model.add(message(t));
    for (const Transfer& t : round.transfers) model.contend(message(t));
    for (size_t p = 0; p < P; ++p)
      if (!round.keep[p].empty()) model.copy(p, double(round.keep[p].area()) * d[p]);
    sim.rounds.push_back(model.finish(std::to_string(r)));
    std::vector<double> next(P, 0.0);
    for (size_t p = 0; p < P; ++p)
      if (!round.keep[p].empty()) next[p] = g[p];
    for (const Transfer& t : round.transfers) next[size_t(t.to)] += g[size_t(t.from)];
    g = std::move(next);
  }
  // The gather: rank 0 (position 0) receives every other owned region.
  RoundModel gather(m, routes, s.ranks);
  std::vector<Message> msgs;
  for (size_t p = 1; p < P; ++p)
    if (!s.owned[p].empty()) msgs.push_back(frame(int(p), 0, s.owned[p], density(g[p])));
  for (const Message& msg : msgs) gather.add(msg);
  for (const Message& msg : msgs) gather.contend(msg);
  double slowest = P > 0 ? double(s.owned[0].area()) * density(g[0]) : 0;  // rank 0's own copy
  for (const Message& msg : msgs) slowest = std::max(slowest, msg.pixels);
  if (P > 0) gather.setCopy(0, slowest);
  sim.rounds.push_back(gather.finish("gather"));
  for (const SimulatedRound& r : sim.rounds) {
    sim.seconds += r.seconds;
    sim.bytes += r.bytes;
    sim.messages += r.messages;
  }
  return sim;
}

Simulation simulateCalibrated(const Schedule& s, const NetworkModel& m, const Calibration& cal,
                              double f, int rank0Position) {
  const bool fragments = !cal.owners.empty();
  if (fragments) BR_CHECK_EQ(cal.owners.size(), size_t(s.ranks));
  const Replay replay = replaySchedule(s, f, rank0Position, fragments ? &cal.owners : nullptr,
                                       fragments ? &cal.layout : nullptr);
  const size_t R = size_t(replay.ranks);
  const NetworkRoutes routes(m, int(R));
  Simulation sim;
  std::vector<double> busy(R, 0.0);  // each rank's seconds so far
  auto blendOf = [&](const OpCounts& o) {
    OpCounts b;
    for (CostOp k : {CostOp::Blend, CostOp::LocalBlend})
      b.calls[int(k)] = o.calls[int(k)], b.n[int(k)] = o.n[int(k)], b.m[int(k)] = o.m[int(k)];
    return b.seconds(cal.costs);
  };
  // The work before the schedule: the local counts of the run, and the active-pixel scan.
  {
    SimulatedRound local;
    local.label = "local";
    for (size_t r = 0; r < R; ++r) {
      OpCounts o;
      if (r < cal.local.size()) o.add(cal.local[r]);
      if (fragments) o.add(CostOp::Scan, scannedPixels(cal.layout, cal.owners, int(r)));
      const double t = o.seconds(cal.costs);
      busy[r] += t;
      local.seconds = std::max(local.seconds, t);
      local.blendSeconds = std::max(local.blendSeconds, blendOf(o));
      local.copySeconds = std::max(local.copySeconds, t - blendOf(o));
    }
    sim.rounds.push_back(local);
  }
  for (size_t i = 0; i < replay.rounds.size(); ++i) {
    SimulatedRound round;
    round.label = i + 1 < replay.rounds.size() ? std::to_string(i) : "gather";
    std::vector<double> in(R, 0.0), out(R, 0.0), mIn(R, 0.0), mOut(R, 0.0), link(R, 0.0);
    std::vector<int> hops(R, 0);
    std::vector<double> load(size_t(routes.linkCount()), 0.0);
    for (const ReplayMessage& msg : replay.messages[i]) {
      out[size_t(msg.from)] += msg.bytes, in[size_t(msg.to)] += msg.bytes;
      mOut[size_t(msg.from)] += 1, mIn[size_t(msg.to)] += 1;
      const Route rt = routes.route(msg.from, msg.to);
      hops[size_t(msg.from)] = std::max(hops[size_t(msg.from)], rt.hops);
      hops[size_t(msg.to)] = std::max(hops[size_t(msg.to)], rt.hops);
      for (int l = 0; l < rt.links; ++l) load[size_t(rt.link[l])] += msg.bytes;
      round.messages += 1, round.bytes += msg.bytes;
    }
    for (const ReplayMessage& msg : replay.messages[i]) {
      const Route rt = routes.route(msg.from, msg.to);
      double t = 0;
      for (int l = 0; l < rt.links; ++l)
        t = std::max(t, load[size_t(rt.link[l])] / routes.linkBytesPerSecond(rt.link[l]));
      link[size_t(msg.from)] = std::max(link[size_t(msg.from)], t);
      link[size_t(msg.to)] = std::max(link[size_t(msg.to)], t);
    }
    double free = 0;
    for (size_t r = 0; r < R; ++r) {
      const double work = replay.rounds[i][r].seconds(cal.costs);
      const double bytes = std::max(in[r], out[r]);
      const double wire = m.bytesPerSecond > 0 ? bytes / m.bytesPerSecond : 0;
      const double wait = m.alpha * std::max(mIn[r], mOut[r]) + m.hopLatency * hops[r];
      const double t = work + wait + std::max(0.0, link[r] - wire);
      busy[r] += t;
      free = std::max(free, work + wait);
      round.seconds = std::max(round.seconds, t);
      round.maxRankBytes = std::max(round.maxRankBytes, bytes);
      round.wireSeconds = std::max(round.wireSeconds, wire);
      const double blend = blendOf(replay.rounds[i][r]);
      round.blendSeconds = std::max(round.blendSeconds, blend);
      round.copySeconds = std::max(round.copySeconds, work - blend);
    }
    if (free > 0) round.stretch = round.seconds / free;
    for (size_t l = 0; l < load.size(); ++l) {
      if (load[l] == 0) continue;
      const double t = load[l] / routes.linkBytesPerSecond(int64_t(l));
      if (t > round.linkSeconds)
        round.linkSeconds = t, round.busiestLink = routes.linkName(int64_t(l));
    }
    sim.bytes += round.bytes, sim.messages += round.messages;
    sim.rounds.push_back(std::move(round));
  }
  sim.seconds = busy.empty() ? 0.0 : *std::max_element(busy.begin(), busy.end());
  return sim;
}

}  // namespace br

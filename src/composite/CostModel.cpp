// Walks a schedule with the cost model of CostModel.h; see there for the formula.
#include "composite/CostModel.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "composite/SparseImage.h"
#include "core/Error.h"

namespace br {
namespace {

double area(const Rect& r) {
  return r.empty() ? 0.0 : double(r.area());
}

std::string ms(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g ms", s * 1e3);
  return b;
}

}  // namespace

double sparseFrameBytes(const Rect& region, double activePixels) {
  const double runs = activePixels >= area(region) ? 1 : double(region.height());
  return double(kSparseHeaderBytes) + double(kSparseRunBytes) * runs +
         double(kSparsePixelBytes) * activePixels;
}

void OpCounts::add(const OpCounts& o) {
  for (int k = 0; k < kCostOps; ++k) calls[k] += o.calls[k], n[k] += o.n[k], m[k] += o.m[k];
}

double OpCounts::seconds(const CommCosts& c) const {
  double t = 0;
  for (int k = 0; k < kCostOps; ++k) t += c.op[k].seconds(calls[k], n[k], m[k]);
  return t;
}

void startupOpCosts(CommCosts& c) {
  const double mu = c.secondsPerPixelCopied, gamma = c.secondsPerPixel;
  c.op[int(CostOp::Encode)] = {0, 0.5 * mu, 0.5 * mu};
  c.op[int(CostOp::Blend)] = {0, gamma, 0};
  c.op[int(CostOp::Copy)] = {0, mu, 0};
  c.op[int(CostOp::Clear)] = {0, 0.5 * mu, 0};
  c.op[int(CostOp::Send)] = {0, 0, 0};
  c.op[int(CostOp::Recv)] = {c.alpha, c.secondsPerByte, 0};
  c.op[int(CostOp::Scan)] = {0, 0.5 * mu, 0};
  c.op[int(CostOp::LocalBlend)] = {0, gamma, 0};
  c.calibratedFrames = 0;
}

Replay replaySchedule(const Schedule& s, double f, int rank0Position,
                      const std::vector<int>* owners, const PartialsLayout* layout) {
  BR_CHECK(rank0Position >= 0 && rank0Position < s.ranks);
  f = std::clamp(f, 0.0, 1.0);
  const size_t P = size_t(s.ranks);
  if (owners) BR_CHECK_EQ(owners->size(), P);
  if (layout) BR_CHECK(layout->rects.size() == P && layout->active.size() == P);
  // Who does a position's work: itself, or with fragments the rank holding it.
  auto rankOf = [&](size_t p) { return owners ? size_t((*owners)[p]) : p; };
  size_t R = P;
  if (owners) R = size_t(*std::max_element(owners->begin(), owners->end())) + 1;
  Replay out;
  out.ranks = int(R);
  // Each position's extent (where its data can be non-transparent, as the executor derives it)
  // and its active pixels, spread evenly over the extent.
  const Rect image{0, 0, s.width, s.height};
  std::vector<Rect> ext(P, image);
  std::vector<double> active(P, f * area(image));
  if (layout)
    for (size_t p = 0; p < P; ++p) {
      ext[p] = clipRect(layout->rects[p], image);
      active[p] = std::clamp(layout->active[p], 0.0, area(ext[p]));
    }
  auto density = [&](size_t p) { return area(ext[p]) > 0 ? active[p] / area(ext[p]) : 0.0; };
  // A transfer of `region` from position `from` (clipped to its extent, not empty) to `to`.
  // (The gather's transfers too, to rank 0's position.)
  auto transfer = [&](std::vector<OpCounts>& ops, std::vector<ReplayMessage>& msgs, size_t from,
                      size_t to, const Rect& region) {
    const double a = area(region) * density(from);
    OpCounts& sender = ops[rankOf(from)];
    OpCounts& receiver = ops[rankOf(to)];
    sender.add(CostOp::Encode, area(region), a);
    if (&receiver != &sender) {  // between two positions of one rank no message
      const double bytes = sparseFrameBytes(region, a);
      sender.add(CostOp::Send, bytes);
      receiver.add(CostOp::Recv, bytes);
      msgs.push_back({int(rankOf(from)), int(rankOf(to)), bytes});
    }
    receiver.add(CostOp::Blend, a);
  };
  std::vector<bool> rewritten(P, false);  // held in the executor's own buffer (after a round)
  for (const Round& round : s.rounds) {
    std::vector<OpCounts> ops(R);
    std::vector<ReplayMessage> msgs;
    std::vector<Rect> next(P);
    // What contributes to each position's next data: (pixels covered, density), independent.
    std::vector<std::vector<std::pair<double, double>>> parts(P);
    for (size_t p = 0; p < P; ++p) {
      next[p] = clipRect(ext[p], round.keep[p]);
      if (!next[p].empty()) parts[p].emplace_back(area(next[p]), density(p));
    }
    for (const Transfer& t : round.transfers) {
      const size_t from = size_t(t.from), to = size_t(t.to);
      const Rect region = clipRect(t.region, ext[from]);
      if (region.empty()) continue;  // the executor sends nothing
      transfer(ops, msgs, from, to, region);
      next[to] = boundingUnion(next[to], region);
      parts[to].emplace_back(area(region), density(from));
    }
    for (size_t p = 0; p < P; ++p) {
      // The executor keeps its buffer where nothing is dropped; otherwise it clears a buffer over
      // the new extent and copies the kept part into it, densely.
      const bool reused = rewritten[p] && next[p] == ext[p] && contains(round.keep[p], ext[p]);
      if (!reused) {
        ops[rankOf(p)].add(CostOp::Clear, area(next[p]));
        ops[rankOf(p)].add(CostOp::Copy, area(clipRect(ext[p], round.keep[p])));
      }
      rewritten[p] = true;
      double transparent = 1;
      for (const auto& [pixels, d] : parts[p])
        transparent *= 1 - d * pixels / std::max(area(next[p]), 1.0);
      active[p] = area(next[p]) * (1 - transparent);
    }
    ext = std::move(next);
    out.rounds.push_back(std::move(ops));
    out.messages.push_back(std::move(msgs));
  }
  // The gather: rank 0 copies its own regions (densely); the others encode and send theirs,
  // which rank 0 receives and blends into the output.
  std::vector<OpCounts> ops(R);
  std::vector<ReplayMessage> msgs;
  const size_t root = rankOf(size_t(rank0Position));
  for (size_t p = 0; p < P; ++p) {
    const Rect region = clipRect(s.owned[p], ext[p]);
    if (region.empty()) continue;
    if (rankOf(p) == root)
      ops[root].add(CostOp::Copy, area(region));
    else
      transfer(ops, msgs, p, size_t(rank0Position), region);
  }
  out.rounds.push_back(std::move(ops));
  out.messages.push_back(std::move(msgs));
  return out;
}

std::vector<double> predictRankSeconds(const Schedule& s, const CommCosts& c, double f,
                                       int rank0Position, const std::vector<int>* owners,
                                       const PartialsLayout* layout) {
  const Replay r = replaySchedule(s, f, rank0Position, owners, layout);
  std::vector<double> t(size_t(r.ranks), 0.0);
  for (const std::vector<OpCounts>& round : r.rounds)
    for (size_t k = 0; k < round.size(); ++k) t[k] += round[k].seconds(c);
  return t;
}

double predictSeconds(const Schedule& s, const CommCosts& c, double f, int rank0Position,
                      const std::vector<int>* owners, const PartialsLayout* layout) {
  const std::vector<double> t = predictRankSeconds(s, c, f, rank0Position, owners, layout);
  return t.empty() ? 0.0 : *std::max_element(t.begin(), t.end());
}

CompositorChoice chooseCompositor(int ranks, int width, int height, double f, const CommCosts& c,
                                  int rank0Position, const std::vector<int>* owners,
                                  const PartialsLayout* layout, const std::string& current,
                                  double keepWithin) {
  std::vector<std::pair<std::string, double>> predicted;
  for (const std::string& name : scheduledAlgorithms())
    predicted.emplace_back(
        name, predictSeconds(scheduleByName(name, ranks, width, height, rank0Position), c, f,
                             rank0Position, owners, layout));
  size_t best = 0;
  for (size_t i = 1; i < predicted.size(); ++i)
    if (predicted[i].second < predicted[best].second) best = i;
  for (size_t i = 0; i < predicted.size(); ++i)
    if (predicted[i].first == current &&
        predicted[best].second >= predicted[i].second * (1 - keepWithin))
      best = i;
  CompositorChoice choice;
  choice.name = predicted[best].first;
  choice.seconds = predicted[best].second;
  choice.reason = choice.name + ": predicted " + ms(choice.seconds) + " vs";
  const char* sep = " ";
  for (size_t i = 0; i < predicted.size(); ++i) {
    if (i == best) continue;
    choice.reason += sep + predicted[i].first + " " + ms(predicted[i].second);
    sep = ", ";
  }
  char inputs[200];
  std::snprintf(inputs, sizeof inputs,
                " (P=%d, %dx%d, active %.1f%%, alpha %.3g us, beta %.3g MB/s, gamma %.3g Mpx/s, "
                "mu %.3g Mpx/s)",
                ranks, width, height, 100 * std::clamp(f, 0.0, 1.0), c.alpha * 1e6,
                c.secondsPerByte > 0 ? 1e-6 / c.secondsPerByte : INFINITY,
                c.secondsPerPixel > 0 ? 1e-6 / c.secondsPerPixel : INFINITY,
                c.secondsPerPixelCopied > 0 ? 1e-6 / c.secondsPerPixelCopied : INFINITY);
  choice.reason += inputs;
  return choice;
}

}  // namespace br

// Walks a schedule with the cost model of CostModel.h; see there for the formula.
#include "composite/CostModel.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/Error.h"

namespace br {
namespace {

constexpr double kMessageOverheadBytes = 40;  // frame header plus one run
constexpr double kBytesPerActivePixel = 16;

struct Load {
  double msgIn = 0, msgOut = 0, bytesIn = 0, bytesOut = 0, pixelsIn = 0, pixelsCopied = 0;
  double seconds(const CommCosts& c) const {
    return c.alpha * std::max(msgIn, msgOut) + c.secondsPerByte * std::max(bytesIn, bytesOut) +
           c.secondsPerPixel * pixelsIn + c.secondsPerPixelCopied * pixelsCopied;
  }
};

std::string ms(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g ms", s * 1e3);
  return b;
}

}  // namespace

double predictSeconds(const Schedule& s, const CommCosts& c, double f, int rank0Position,
                      const std::vector<int>* owners) {
  BR_CHECK(rank0Position >= 0 && rank0Position < s.ranks);
  f = std::clamp(f, 0.0, 1.0);
  auto density = [&](double g) { return 1.0 - std::pow(1.0 - f, g); };
  const size_t P = size_t(s.ranks);
  if (owners) BR_CHECK_EQ(owners->size(), P);
  // Who does a position's work: itself, or with fragments the rank holding it.
  auto rankOf = [&](size_t p) { return owners ? size_t((*owners)[p]) : p; };
  size_t R = P;
  if (owners) R = size_t(*std::max_element(owners->begin(), owners->end())) + 1;
  std::vector<double> g(P, 1.0);  // partials composited in each position's data
  double total = 0;
  for (const Round& round : s.rounds) {
    std::vector<Load> load(R);
    std::vector<double> next(P, 0.0);
    for (size_t p = 0; p < P; ++p)
      if (!round.keep[p].empty()) {
        next[p] = g[p];
        load[rankOf(p)].pixelsCopied += double(round.keep[p].area()) * density(g[p]);
      }
    for (const Transfer& t : round.transfers) {
      const double active = double(t.region.area()) * density(g[size_t(t.from)]);
      const double bytes = kBytesPerActivePixel * active + kMessageOverheadBytes;
      Load& in = load[rankOf(size_t(t.to))];
      Load& out = load[rankOf(size_t(t.from))];
      out.pixelsCopied += active, in.pixelsIn += active;
      if (&in != &out) {  // between two positions of one rank no message
        out.msgOut += 1, out.bytesOut += bytes;
        in.msgIn += 1, in.bytesIn += bytes;
      }
      next[size_t(t.to)] += g[size_t(t.from)];
    }
    double worst = 0;
    for (const Load& l : load) worst = std::max(worst, l.seconds(c));
    total += worst;
    g = std::move(next);
  }
  Load gather;  // rank 0 receives every other owned region, copies its own
  for (size_t p = 0; p < P; ++p) {
    const double active = double(s.owned[p].area()) * density(g[p]);
    gather.pixelsCopied = std::max(gather.pixelsCopied, active);  // in parallel: the slowest
    if (rankOf(p) == rankOf(size_t(rank0Position)) || s.owned[p].empty()) continue;
    gather.msgIn += 1;
    gather.bytesIn += kBytesPerActivePixel * active + kMessageOverheadBytes;
    gather.pixelsIn += active;
  }
  return total + gather.seconds(c);
}

double predictLocalSeconds(const std::vector<Rect>& rects, int width, int height,
                           const CommCosts& c) {
  const Rect image{0, 0, width, height};
  double worst = 0;
  for (size_t r = 0; r < rects.size(); ++r) {
    double pixels = double(clipRect(rects[r], image).area());
    if (r == 0) pixels += 0.5 * double(image.area());
    worst = std::max(worst, pixels);
  }
  return c.secondsPerPixelCopied * worst;
}

CompositorChoice chooseCompositor(int ranks, int width, int height, double f, const CommCosts& c,
                                  int rank0Position, const std::vector<int>* owners) {
  std::vector<std::pair<std::string, double>> predicted;
  for (const std::string& name : scheduledAlgorithms())
    predicted.emplace_back(
        name, predictSeconds(scheduleByName(name, ranks, width, height, rank0Position), c, f,
                             rank0Position, owners));
  size_t best = 0;
  for (size_t i = 1; i < predicted.size(); ++i)
    if (predicted[i].second < predicted[best].second) best = i;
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

// Walks a schedule with the cost model of CostModel.h; see there for the formula.
#include "composite/CostModel.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "composite/SparseImage.h"
#include "core/Error.h"

namespace br {
namespace {

struct Load {
  double msgIn = 0, msgOut = 0, bytesIn = 0, bytesOut = 0, pixelsIn = 0, pixelsCopied = 0;
  double seconds(const CommCosts& c) const {
    return c.alpha * std::max(msgIn, msgOut) + c.secondsPerByte * std::max(bytesIn, bytesOut) +
           c.secondsPerPixel * pixelsIn + c.secondsPerPixelCopied * pixelsCopied;
  }
};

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

double predictSeconds(const Schedule& s, const CommCosts& c, double f, int rank0Position,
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
  std::vector<bool> rewritten(P, false);  // held in the executor's own buffer (after a round)
  double total = 0;
  for (const Round& round : s.rounds) {
    std::vector<Load> load(R);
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
      const double a = area(region) * density(from);
      Load& in = load[rankOf(to)];
      Load& out = load[rankOf(from)];
      out.pixelsCopied += a, in.pixelsIn += a;  // encoded, then blended
      if (&in != &out) {                        // between two positions of one rank no message
        const double bytes = sparseFrameBytes(region, a);
        out.msgOut += 1, out.bytesOut += bytes;
        in.msgIn += 1, in.bytesIn += bytes;
      }
      next[to] = boundingUnion(next[to], region);
      parts[to].emplace_back(area(region), density(from));
    }
    for (size_t p = 0; p < P; ++p) {
      // The executor keeps its buffer where nothing is dropped; otherwise it clears a buffer over
      // the new extent (half a copy a pixel: it only writes) and copies the kept part, densely.
      const bool reused = rewritten[p] && next[p] == ext[p] && contains(round.keep[p], ext[p]);
      if (!reused)
        load[rankOf(p)].pixelsCopied += 0.5 * area(next[p]) + area(clipRect(ext[p], round.keep[p]));
      rewritten[p] = true;
      double transparent = 1;
      for (const auto& [pixels, d] : parts[p])
        transparent *= 1 - d * pixels / std::max(area(next[p]), 1.0);
      active[p] = area(next[p]) * (1 - transparent);
    }
    ext = std::move(next);
    double worst = 0;
    for (const Load& l : load) worst = std::max(worst, l.seconds(c));
    total += worst;
  }
  // The gather: rank 0 copies its own regions (densely) while the others encode theirs, then
  // receives and blends every other owned region.
  Load gather;
  std::vector<double> copied(R, 0.0);
  const size_t root = rankOf(size_t(rank0Position));
  for (size_t p = 0; p < P; ++p) {
    const Rect region = clipRect(s.owned[p], ext[p]);
    if (region.empty()) continue;
    const double a = area(region) * density(p);
    if (rankOf(p) == root) {
      copied[root] += area(region);
      continue;
    }
    copied[rankOf(p)] += a;
    gather.msgIn += 1;
    gather.bytesIn += sparseFrameBytes(region, a);
    gather.pixelsIn += a;
  }
  gather.pixelsCopied = *std::max_element(copied.begin(), copied.end());
  return total + gather.seconds(c);
}

double predictLocalSeconds(const CommCosts& c, double pixelsBlended, double pixelsCleared,
                           double pixelsScanned) {
  return c.secondsPerPixel * pixelsBlended +
         0.5 * c.secondsPerPixelCopied * (pixelsCleared + pixelsScanned);
}

CompositorChoice chooseCompositor(int ranks, int width, int height, double f, const CommCosts& c,
                                  int rank0Position, const std::vector<int>* owners,
                                  const PartialsLayout* layout) {
  std::vector<std::pair<std::string, double>> predicted;
  for (const std::string& name : scheduledAlgorithms())
    predicted.emplace_back(
        name, predictSeconds(scheduleByName(name, ranks, width, height, rank0Position), c, f,
                             rank0Position, owners, layout));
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

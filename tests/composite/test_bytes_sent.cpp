// Bytes on the wire against the least any implementation of the same schedule must send when
// inactive pixels never travel:
//   minimum = 16 * ( sum over transfers (s -> q, region R) of |A_s ∩ R|
//                  + sum over owners p other than rank 0 of |A_p ∩ owned_p| )
// where A_s is the set of pixels at which any partial composited into s's data so far is active
// (16 bytes per RGBA float pixel). For direct-send this is the closed form
//   16 * ( sum_r sum_{tile t not r's} |act_r ∩ tile_t| + |act_all outside rank 0's tile| ).
// The measured total may exceed it only by the sparse framing: 32 bytes a message plus 8 a run.
#include <gtest/gtest.h>

#include <cstdio>
#include <numeric>
#include <random>

#include "composite/Compositor.h"
#include "composite/Schedule.h"
#include "composite/ThreadRanks.h"

namespace br {
namespace {

struct Scene {
  int W = 96, H = 64;
  std::vector<PartialImage> partials;
  std::vector<Rect> rects;
  std::vector<int> order;
};

// Solid active rectangles (so runs are few and the framing overhead is visible as such), some
// ranks with nothing at all.
Scene makeScene(int P, unsigned seed) {
  std::mt19937 rng(seed);
  Scene s;
  auto uni = [&](int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); };
  for (int r = 0; r < P; ++r) {
    Rect rect;
    if (uni(0, 5) != 0) {
      int x0 = uni(-8, s.W - 8), y0 = uni(-8, s.H - 8);
      rect = {x0, y0, x0 + uni(8, 40), y0 + uni(8, 30)};
    }
    PartialImage p;
    p.reset(rect);
    for (size_t i = 0; i < p.rgba.size(); i += 4)
      p.rgba[i] = 0.3f, p.rgba[i + 1] = 0.1f * float(r % 5), p.rgba[i + 3] = 0.5f;
    s.rects.push_back(rect);
    s.partials.push_back(std::move(p));
  }
  s.order.resize(size_t(P));
  std::iota(s.order.begin(), s.order.end(), 0);
  std::shuffle(s.order.begin(), s.order.end(), rng);
  return s;
}

using Mask = std::vector<char>;

int64_t countIn(const Mask& m, const Rect& r, int W) {
  int64_t n = 0;
  for (int y = r.y0; y < r.y1 && !r.empty(); ++y)
    for (int x = r.x0; x < r.x1; ++x) n += m[size_t(y) * size_t(W) + size_t(x)];
  return n;
}

Mask maskOf(const Scene& s, int rank) {
  Mask m(size_t(s.W) * size_t(s.H), 0);
  Rect r = clipRect(s.rects[size_t(rank)], {0, 0, s.W, s.H});
  for (int y = r.y0; y < r.y1 && !r.empty(); ++y)
    for (int x = r.x0; x < r.x1; ++x) m[size_t(y) * size_t(s.W) + size_t(x)] = 1;
  return m;
}

// Active pixels the schedule must move (the formula at the top), by simulating active masks.
int64_t pixelsToMove(const Schedule& sch, const Scene& s) {
  const int P = sch.ranks;
  std::vector<Mask> m;
  for (int p = 0; p < P; ++p) m.push_back(maskOf(s, s.order[size_t(p)]));
  int64_t moved = 0;
  for (const Round& round : sch.rounds) {
    const std::vector<Mask> before = m;
    for (int p = 0; p < P; ++p)
      for (int y = 0; y < s.H; ++y)
        for (int x = 0; x < s.W; ++x)
          if (!contains(round.keep[size_t(p)], {x, y, x + 1, y + 1}))
            m[size_t(p)][size_t(y) * size_t(s.W) + size_t(x)] = 0;
    for (const Transfer& t : round.transfers) {
      moved += countIn(before[size_t(t.from)], t.region, s.W);
      for (int y = t.region.y0; y < t.region.y1; ++y)
        for (int x = t.region.x0; x < t.region.x1; ++x) {
          size_t i = size_t(y) * size_t(s.W) + size_t(x);
          m[size_t(t.to)][i] |= before[size_t(t.from)][i];
        }
    }
  }
  int rank0Position = int(std::find(s.order.begin(), s.order.end(), 0) - s.order.begin());
  for (int p = 0; p < P; ++p)
    if (p != rank0Position) moved += countIn(m[size_t(p)], sch.owned[size_t(p)], s.W);
  return moved;
}

// The direct-send closed form, independent of the mask simulation.
int64_t directSendClosedForm(const Scene& s) {
  const int P = int(s.partials.size());
  const Rect image{0, 0, s.W, s.H};
  std::vector<int> pos(static_cast<size_t>(P));
  for (int p = 0; p < P; ++p) pos[size_t(s.order[size_t(p)])] = p;
  Mask all(size_t(s.W) * size_t(s.H), 0);
  int64_t n = 0;
  for (int r = 0; r < P; ++r) {
    Mask m = maskOf(s, r);
    for (size_t i = 0; i < m.size(); ++i) all[i] |= m[i];
    for (int t = 0; t < P; ++t)
      if (t != pos[size_t(r)]) n += countIn(m, splitRect(image, P, t), s.W);
  }
  for (int t = 0; t < P; ++t)
    if (t != pos[0]) n += countIn(all, splitRect(image, P, t), s.W);
  return n;
}

uint64_t measure(const std::string& name, const Scene& s) {
  const int P = int(s.partials.size());
  std::vector<uint64_t> bytes(static_cast<size_t>(P));
  runThreadRanks(P, [&](Communicator& comm) {
    Image out(s.W, s.H);
    makeCompositor(name)->composite(comm, s.partials[size_t(comm.rank())], s.order, s.rects, s.W,
                                    s.H, out);
    bytes[size_t(comm.rank())] = comm.bytesSent();
  });
  return std::accumulate(bytes.begin(), bytes.end(), uint64_t(0));
}

void expectNearMinimum(const std::string& name, int P, unsigned seed) {
  Scene s = makeScene(P, seed);
  const int rank0Position = int(std::find(s.order.begin(), s.order.end(), 0) - s.order.begin());
  Schedule sch = scheduleByName(name, P, s.W, s.H, rank0Position);
  const int64_t pixels = pixelsToMove(sch, s);
  if (name == "direct-send") {
    EXPECT_EQ(pixels, directSendClosedForm(s));
  }
  size_t messages = size_t(P);  // gather
  for (const Round& r : sch.rounds) messages += r.transfers.size();
  const double minimum = 16.0 * double(pixels);
  const uint64_t measured = measure(name, s);
  std::printf("%-12s P=%2d %dx%d: measured %7llu bytes, minimum 16*%lld = %7.0f, ratio %.4f\n",
              name.c_str(), P, s.W, s.H, (unsigned long long)measured, (long long)pixels, minimum,
              minimum > 0 ? double(measured) / minimum : 0.0);
  EXPECT_GE(double(measured), minimum);
  // Framing: at most one 32-byte header per message, runs ~ rows of each active stretch.
  EXPECT_LE(double(measured), 1.08 * minimum + 48.0 * double(messages)) << name << " P=" << P;
}

TEST(BytesSent, DirectSendIsNearItsMinimum) {
  for (int P : {2, 4, 5, 8, 12}) expectNearMinimum("direct-send", P, unsigned(P));
}

TEST(BytesSent, BinarySwapIsNearItsMinimum) {
  for (int P : {2, 4, 5, 8, 12}) expectNearMinimum("binary-swap", P, unsigned(P));
}

// Sending the dense regions instead would cost 16 bytes for every pixel of every region; the
// sparse frames must be far below that when partials cover a small part of the image.
TEST(BytesSent, InactivePixelsAreNotSent) {
  Scene s = makeScene(8, 3);
  Schedule sch = binarySwapSchedule(8, s.W, s.H);
  double dense = 0;
  for (const Round& r : sch.rounds)
    for (const Transfer& t : r.transfers) dense += 16.0 * double(t.region.area());
  EXPECT_LT(double(measure("binary-swap", s)), 0.5 * dense);
}

}  // namespace
}  // namespace br

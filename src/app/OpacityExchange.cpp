// Distributed early ray termination: bricks rendered front to back in bands, transmittance
// bands sent to the ranks whose bricks lie behind, rear tiles skipped or stopped early.
#include "app/OpacityExchange.h"

#include <tbb/blocked_range2d.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "composite/Schedule.h"
#include "core/Clock.h"
#include "core/Error.h"

namespace br {
namespace {

constexpr uint32_t kMagic = 0x584F5242u;  // "BROX" read as little-endian bytes
constexpr uint16_t kVersion = 1;
constexpr size_t kHeaderBytes = 4 + 2 + 2 + 4 * 6 + 8;
constexpr int kSkipTile = 8;  // pixels a side of the tiles skipped or stopped as one

Rect bandRect(int band) {
  return {-(1 << 30), band * kOpacityBand, 1 << 30, (band + 1) * kOpacityBand};
}
int firstBand(const Rect& r) {
  return r.y0 / kOpacityBand;
}
int endBand(const Rect& r) {
  return (r.y1 + kOpacityBand - 1) / kOpacityBand;
}

template <typename T>
void put(Bytes& b, size_t& at, T v) {
  std::memcpy(b.data() + at, &v, sizeof v);
  at += sizeof v;
}
template <typename T>
T get(const Bytes& b, size_t& at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);
  at += sizeof v;
  return v;
}

// A remote front brick's transmittance as received so far, over its whole rectangle.
struct Remote {
  Rect rect;
  std::vector<uint16_t> t;    // 65535 where nothing has arrived (never needed there)
  std::vector<uint8_t> have;  // per band of rect, from firstBand(rect)
};

}  // namespace

OcclusionGraph occlusionGraph(const std::vector<int>& order, const std::vector<Rect>& rects) {
  OcclusionGraph g;
  g.order = order;
  g.rects = rects;
  g.front.resize(rects.size());
  for (size_t i = 0; i < order.size(); ++i) {
    const int b = order[i];
    const int64_t area = rects[size_t(b)].area();
    for (size_t j = 0; j < i; ++j) {
      const int f = order[j];
      const int64_t overlap = rects[size_t(f)].intersect(rects[size_t(b)]).area();
      if (area > 0 && overlap * 10 >= area) g.front[size_t(b)].push_back(f);
    }
  }
  g.level.assign(rects.size(), 0);
  for (int b : order)  // front bricks come first in the order, so their levels are final
    for (int f : g.front[size_t(b)])
      g.level[size_t(b)] = std::max(g.level[size_t(b)], g.level[size_t(f)] + 1);
  return g;
}

float tileThreshold(float ert, float maxFront) {
  if (ert >= 1.0f) return 2.0f;  // the kernel's "no termination"
  const float left = 1.0f - ert;
  if (maxFront <= left) return 0.0f;
  return 1.0f - left / maxFront;
}

Bytes encodeTransmittance(const PartialImage& src, int brick, int band, const Rect& region) {
  BR_CHECK(!region.empty());
  BR_CHECK(region.intersect(src.rect) == region);
  const size_t n = size_t(region.area());
  Bytes b(kHeaderBytes + 2 * n);
  size_t at = 0;
  put(b, at, kMagic);
  put(b, at, kVersion);
  put(b, at, uint16_t(0));
  for (int v : {brick, band, region.x0, region.y0, region.x1, region.y1}) put(b, at, int32_t(v));
  put(b, at, uint64_t(2 * n));
  for (int y = region.y0; y < region.y1; ++y) {
    const float* p = src.pixel(region.x0, y);
    for (int x = region.x0; x < region.x1; ++x, p += 4) {
      // Rounded up: the receiver may only think a pixel less opaque than it is.
      const float t = std::clamp(1.0f - p[3], 0.0f, 1.0f);
      put(b, at, uint16_t(std::min(65535.0f, std::ceil(t * 65535.0f))));
    }
  }
  return b;
}

TransmittanceBand decodeTransmittance(const Bytes& b) {
  if (b.size() < kHeaderBytes) throw InternalError("opacity frame shorter than its header");
  size_t at = 0;
  if (get<uint32_t>(b, at) != kMagic) throw InternalError("opacity frame with a bad magic");
  if (get<uint16_t>(b, at) != kVersion) throw InternalError("opacity frame of another version");
  get<uint16_t>(b, at);
  TransmittanceBand t;
  t.brick = get<int32_t>(b, at);
  t.band = get<int32_t>(b, at);
  t.region.x0 = get<int32_t>(b, at), t.region.y0 = get<int32_t>(b, at);
  t.region.x1 = get<int32_t>(b, at), t.region.y1 = get<int32_t>(b, at);
  const uint64_t len = get<uint64_t>(b, at);
  if (t.region.empty() || len != 2 * uint64_t(t.region.area()) || b.size() != kHeaderBytes + len)
    throw InternalError("opacity frame whose length does not match its region");
  t.t.resize(size_t(t.region.area()));
  std::memcpy(t.t.data(), b.data() + at, len);
  return t;
}

OrderedRenderResult renderInVisibilityOrder(const OrderedRenderInput& in, const OcclusionGraph& g,
                                            Communicator& comm,
                                            std::vector<PartialImage>& partials) {
  const Decomposition& d = *in.decomposition;
  const int me = comm.rank();
  const float ert = float(in.settings->ert);
  const size_t B = d.bricks.size();
  std::vector<int> local(B, -1);  // brick id -> index in in.bricks
  for (size_t i = 0; i < in.bricks->size(); ++i) local[size_t((*in.bricks)[i].id)] = int(i);

  // Receivers of each (front brick, band): the other ranks holding a brick behind it that
  // overlaps the band, with the part of the band those bricks cover (every rank computes the
  // same, so the receiver knows which messages come and in which order).
  struct Audience {
    int rank;
    Rect region;  // inside the front brick's rectangle
  };
  auto audience = [&](int f, int band) {
    std::vector<Audience> out;
    const Rect fr = g.rects[size_t(f)].intersect(bandRect(band));
    for (size_t b = 0; b < B; ++b) {
      const int r = d.rankOf(int(b));
      if (r == d.rankOf(f)) continue;
      const auto& fs = g.front[b];
      if (std::find(fs.begin(), fs.end(), f) == fs.end()) continue;
      const Rect part = fr.intersect(g.rects[b]);
      if (part.empty()) continue;
      auto it =
          std::find_if(out.begin(), out.end(), [&](const Audience& a) { return a.rank == r; });
      if (it == out.end())
        out.push_back({r, part});
      else
        it->region = boundingUnion(it->region, part);
    }
    return out;
  };

  std::map<int, Remote> remote;  // front bricks of other ranks this rank waits for
  for (int b : g.order) {
    if (d.rankOf(b) != me) continue;
    for (int f : g.front[size_t(b)]) {
      if (d.rankOf(f) == me || remote.count(f)) continue;
      Remote& r = remote[f];
      r.rect = g.rects[size_t(f)];
      r.t.assign(size_t(r.rect.area()), 65535);
      r.have.assign(size_t(std::max(0, endBand(r.rect) - firstBand(r.rect))), 0);
    }
  }
  // Drains the FIFO from the owner of f until its band `band` is in.
  double waited = 0;
  auto await = [&](int f, int band) {
    Remote& want = remote.at(f);
    if (want.have[size_t(band - firstBand(want.rect))]) return;
    const auto t0 = Clock::now();
    while (!want.have[size_t(band - firstBand(want.rect))]) {
      Bytes frame = comm.recv(d.rankOf(f), kOpacityTag);
      TransmittanceBand t = decodeTransmittance(frame);
      comm.recycle(std::move(frame));
      auto it = remote.find(t.brick);
      BR_CHECK(it != remote.end());
      Remote& r = it->second;
      BR_CHECK(t.region.intersect(r.rect) == t.region);
      for (int y = t.region.y0; y < t.region.y1; ++y)
        std::memcpy(
            &r.t[size_t(y - r.rect.y0) * size_t(r.rect.width()) + size_t(t.region.x0 - r.rect.x0)],
            &t.t[size_t(y - t.region.y0) * size_t(t.region.width())], size_t(t.region.width()) * 2);
      r.have[size_t(t.band - firstBand(r.rect))] = 1;
    }
    waited += secondsSince(t0);
  };

  tbb::combinable<MarchStats> acc;
  std::vector<float> through;  // per band, reused
  std::vector<int> mine;       // this rank's bricks by level, then in g.order
  for (int b : g.order)
    if (d.rankOf(b) == me) mine.push_back(b);
  std::stable_sort(mine.begin(), mine.end(),
                   [&](int a, int b) { return g.level[size_t(a)] < g.level[size_t(b)]; });
  for (int b : mine) {
    const Brick& brick = (*in.bricks)[size_t(local[size_t(b)])];
    PartialImage& out = partials[size_t(b)];
    out.brick = b;
    out.reset(g.rects[size_t(b)]);
    if (out.rect.empty()) continue;
    const MacrocellGrid* cells =
        in.settings->skipEmpty ? &(*in.cells)[size_t(local[size_t(b)])] : nullptr;
    const MarchParams p =
        marchParams(brick, cells, *in.info, *in.camera, *in.sampling, *in.settings);
    const std::vector<int>& front = g.front[size_t(b)];
    for (int band = firstBand(out.rect); band < endBand(out.rect); ++band) {
      const Rect R = out.rect.intersect(bandRect(band));
      for (int f : front)
        if (d.rankOf(f) != me && !g.rects[size_t(f)].intersect(R).empty()) await(f, band);
      // The light each pixel of the band gets through the front bricks.
      const size_t w = size_t(R.width());
      through.assign(size_t(R.area()), 1.0f);
      for (int f : front) {
        const Rect o = g.rects[size_t(f)].intersect(R);
        if (o.empty()) continue;
        const bool own = d.rankOf(f) == me;
        for (int y = o.y0; y < o.y1; ++y) {
          float* t = &through[size_t(y - R.y0) * w + size_t(o.x0 - R.x0)];
          if (own) {
            const float* px = partials[size_t(f)].pixel(o.x0, y);
            for (int x = o.x0; x < o.x1; ++x, px += 4) *t++ *= 1.0f - px[3];
          } else {
            const Remote& r = remote.at(f);
            const uint16_t* q =
                &r.t[size_t(y - r.rect.y0) * size_t(r.rect.width()) + size_t(o.x0 - r.rect.x0)];
            for (int x = o.x0; x < o.x1; ++x) *t++ *= float(*q++) * (1.0f / 65535.0f);
          }
        }
      }
      // Tiles on a fixed grid from the band's corner, whatever the threads' split: each pixel's
      // threshold, and so the picture, must not depend on how TBB divides the work.
      const int tilesX = (R.width() + kSkipTile - 1) / kSkipTile;
      const int tilesY = (R.height() + kSkipTile - 1) / kSkipTile;
      tbb::parallel_for(tbb::blocked_range2d<int>(0, tilesY, 0, tilesX), [&](const tbb::
                                                                                 blocked_range2d<
                                                                                     int>& r) {
        for (int ty = r.rows().begin(); ty < r.rows().end(); ++ty)
          for (int tx = r.cols().begin(); tx < r.cols().end(); ++tx) {
            const int x0 = R.x0 + tx * kSkipTile, y0 = R.y0 + ty * kSkipTile;
            const Rect tile{x0, y0, std::min(x0 + kSkipTile, R.x1), std::min(y0 + kSkipTile, R.y1)};
            // The most light any pixel of the tile gets through the front bricks.
            float maxFront = 0;
            for (int y = tile.y0; y < tile.y1; ++y)
              for (int x = tile.x0; x < tile.x1; ++x)
                maxFront = std::max(maxFront, through[size_t(y - R.y0) * w + size_t(x - R.x0)]);
            const float thr = tileThreshold(ert, maxFront);
            if (thr <= 0.0f) continue;  // hidden: stays transparent
            MarchParams q = p;
            q.ert = thr;
            marchTile(q, tile, out, acc.local(), in.settings->simd);
          }
      });
      for (const Audience& a : audience(b, band))
        comm.send(a.rank, kOpacityTag, encodeTransmittance(out, b, band, a.region));
    }
  }
  // Every band this rank was sent was awaited by one of its bricks (the same rule on both
  // sides), so nothing is left for the next frame.
  OrderedRenderResult result;
  result.waitSeconds = waited;
  acc.combine_each([&](const MarchStats& m) {
    result.stats.samples += m.samples;
    result.stats.rays += m.rays;
  });
  return result;
}

}  // namespace br

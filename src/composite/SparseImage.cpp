// Run-length sparse frames: encode a region of a partial image, check and blend a frame.
#include "composite/SparseImage.h"

#include <cstring>
#include <limits>
#include <string>

#include "core/Error.h"

namespace br {
namespace {

Rect normalized(const Rect& r) {
  return r.empty() ? Rect{} : r;
}

// Visits the region's pixels in row-major order: inactive(count) for runs of inactive pixels
// (including those outside src.rect) and active(pixel) for each active one.
template <typename Inactive, typename Active>
void scanRegion(const PartialImage& src, const Rect& r, Inactive&& inactive, Active&& active) {
  const Rect& s = src.rect;
  for (int y = r.y0; y < r.y1; ++y) {
    int ix0 = std::max(r.x0, s.x0), ix1 = std::min(r.x1, s.x1);
    if (y < s.y0 || y >= s.y1 || ix0 >= ix1) {
      inactive(uint64_t(r.width()));
      continue;
    }
    if (ix0 > r.x0) inactive(uint64_t(ix0 - r.x0));
    const float* p = src.pixel(ix0, y);
    for (int x = ix0; x < ix1; ++x, p += 4) {
      if (isActive(p))
        active(p);
      else
        inactive(1);
    }
    if (r.x1 > ix1) inactive(uint64_t(r.x1 - ix1));
  }
}

template <typename T>
void put(std::byte*& w, T v) {
  std::memcpy(w, &v, sizeof v);
  w += sizeof v;
}
template <typename T>
T get(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

[[noreturn]] void badFrame(const std::string& why) {
  throw InternalError("bad sparse image frame: " + why);
}

// Checks the header (magic, version, kind, region, payload length) and returns the region.
Rect readHeader(const Bytes& f) {
  if (f.size() < kSparseHeaderBytes)
    badFrame(std::to_string(f.size()) + " bytes, shorter than the header");
  const std::byte* b = f.data();
  if (get<uint32_t>(b) != kSparseMagic) badFrame("wrong magic");
  if (get<uint16_t>(b + 4) != kSparseVersion)
    badFrame("version " + std::to_string(get<uint16_t>(b + 4)) + ", expected " +
             std::to_string(kSparseVersion));
  if (get<uint16_t>(b + 6) != kSparseRgba32f)
    badFrame("unknown kind " + std::to_string(get<uint16_t>(b + 6)));
  Rect r{get<int32_t>(b + 8), get<int32_t>(b + 12), get<int32_t>(b + 16), get<int32_t>(b + 20)};
  if (r.x1 < r.x0 || r.y1 < r.y0) badFrame("negative region");
  uint64_t payload = get<uint64_t>(b + 24);
  if (payload != f.size() - kSparseHeaderBytes)
    badFrame("payload length " + std::to_string(payload) + " but " +
             std::to_string(f.size() - kSparseHeaderBytes) + " bytes follow the header");
  return r;
}

// Calls run(firstPixel, active, pixelBytes) for every run, checking as it goes that the runs
// tile the region and fill the payload exactly.
template <typename Run>
Rect walkFrame(const Bytes& f, Run&& run) {
  const Rect r = readHeader(f);
  const uint64_t area = uint64_t(r.area());
  const std::byte* p = f.data() + kSparseHeaderBytes;
  const std::byte* end = f.data() + f.size();
  uint64_t at = 0;
  while (p != end) {
    if (size_t(end - p) < kSparseRunBytes) badFrame("truncated run header");
    uint64_t inactive = get<uint32_t>(p), active = get<uint32_t>(p + 4);
    p += kSparseRunBytes;
    if (inactive + active > area - at) badFrame("runs overflow the region");
    if (uint64_t(end - p) < active * kSparsePixelBytes) badFrame("truncated active pixels");
    run(at + inactive, active, p);
    at += inactive + active;
    p += active * kSparsePixelBytes;
  }
  if (at != area) badFrame("runs cover " + std::to_string(at) + " of " + std::to_string(area));
  return normalized(r);
}

// Counts (pass 1) or writes (pass 2) the runs; a run opens at its first active pixel.
template <bool Write>
struct RunEncoder {
  std::byte* w = nullptr;
  std::byte* runHeader = nullptr;
  uint64_t pendingInactive = 0, active = 0, runs = 0, activeTotal = 0;
  void closeRun() {
    if constexpr (Write) {
      std::byte* h = runHeader;
      put(h, uint32_t(pendingInactive));
      put(h, uint32_t(active));
    }
    ++runs;
    pendingInactive = 0;
    active = 0;
  }
  void inactive(uint64_t n) {
    if (active > 0) closeRun();
    pendingInactive += n;
  }
  void openRun() {
    runHeader = w;
    if constexpr (Write) w += kSparseRunBytes;
  }
  void pixel(const float* px) {
    if (active == 0) openRun();
    if constexpr (Write) {
      std::memcpy(w, px, kSparsePixelBytes);
      w += kSparsePixelBytes;
    }
    ++active;
    ++activeTotal;
  }
  void finish() {
    if (active == 0 && pendingInactive > 0) openRun();  // the trailing inactive run
    if (active > 0 || pendingInactive > 0) closeRun();
  }
};

template <bool Write>
void encodePass(RunEncoder<Write>& e, const PartialImage& src, const Rect& r) {
  scanRegion(
      src, r, [&](uint64_t n) { e.inactive(n); }, [&](const float* p) { e.pixel(p); });
  e.finish();
}

}  // namespace

namespace {
// encodeSparse in the buffer of n bytes that buffer(n) returns.
template <typename Buffer>
Bytes encodeWith(const PartialImage& src, const Rect& regionIn, Buffer&& buffer,
                 SparseFrameInfo* info) {
  const Rect region = normalized(regionIn);
  if (uint64_t(region.area()) > std::numeric_limits<uint32_t>::max())
    throw InternalError("sparse image region of " + std::to_string(region.area()) +
                        " pixels exceeds the 32-bit run counts");
  BR_CHECK_EQ(src.rgba.size(), size_t(src.rect.area()) * 4);
  RunEncoder<false> count;
  encodePass(count, src, region);
  const uint64_t payload = count.runs * kSparseRunBytes + count.activeTotal * kSparsePixelBytes;
  const size_t bytes = size_t(kSparseHeaderBytes + payload);
  Bytes f = buffer(bytes);  // every byte is written below
  BR_CHECK_EQ(f.size(), bytes);
  std::byte* w = f.data();
  put(w, kSparseMagic);
  put(w, kSparseVersion);
  put(w, kSparseRgba32f);
  put(w, int32_t(region.x0));
  put(w, int32_t(region.y0));
  put(w, int32_t(region.x1));
  put(w, int32_t(region.y1));
  put(w, payload);
  RunEncoder<true> write;
  write.w = w;
  encodePass(write, src, region);
  BR_CHECK_EQ(size_t(write.w - f.data()), f.size());
  if (info) *info = {region, int64_t(count.runs), int64_t(count.activeTotal)};
  return f;
}
}  // namespace

Bytes encodeSparse(const PartialImage& src, const Rect& region, Bytes reuse,
                   SparseFrameInfo* info) {
  return encodeWith(
      src, region,
      [&](size_t n) {
        growOnce(reuse, n);
        reuse.resize(n);
        return std::move(reuse);
      },
      info);
}

Bytes encodeSparse(const PartialImage& src, const Rect& region, Communicator& comm,
                   SparseFrameInfo* info) {
  return encodeWith(
      src, region, [&](size_t n) { return comm.spare(n); }, info);
}

SparseFrameInfo inspectSparse(const Bytes& frame) {
  SparseFrameInfo info;
  info.region = walkFrame(frame, [&](uint64_t, uint64_t active, const std::byte*) {
    ++info.runs;
    info.activePixels += int64_t(active);
  });
  return info;
}

SparseFrameInfo blendSparse(const Bytes& frame, const Rect& expected, PixelView dst, bool inFront) {
  // Check the header before touching dst: the region decides where pixels land.
  const Rect r = normalized(readHeader(frame));
  const Rect& d = dst.rect;
  if (r != normalized(expected)) badFrame("region is not the one the schedule sends");
  if (!r.empty() && (r.x0 < d.x0 || r.y0 < d.y0 || r.x1 > d.x1 || r.y1 > d.y1))
    badFrame("region lies outside the receiving buffer");
  SparseFrameInfo info;
  info.region = walkFrame(frame, [&](uint64_t first, uint64_t active, const std::byte* px) {
    ++info.runs;
    info.activePixels += int64_t(active);
    const uint64_t w = uint64_t(r.width());
    int x = r.x0 + int(first % w), y = r.y0 + int(first / w);
    float* o = dst.rgba + (size_t(y - d.y0) * d.width() + (x - d.x0)) * 4;
    for (uint64_t i = 0; i < active; ++i, px += kSparsePixelBytes) {
      float s[4];
      std::memcpy(s, px, sizeof s);
      if (inFront) {  // o = s over o
        float t = 1.0f - s[3];
        for (int c = 0; c < 4; ++c) o[c] = s[c] + t * o[c];
      } else {  // o = o over s
        float t = 1.0f - o[3];
        for (int c = 0; c < 4; ++c) o[c] += t * s[c];
      }
      o += 4;
      if (++x == r.x1 && i + 1 < active) {  // the run goes on in the region's next row
        x = r.x0;
        ++y;
        o = dst.rgba + (size_t(y - d.y0) * d.width() + (x - d.x0)) * 4;
      }
    }
  });
  return info;
}

PartialImage decodeSparse(const Bytes& frame) {
  SparseFrameInfo info = inspectSparse(frame);
  PartialImage p;
  p.reset(info.region);
  blendSparse(frame, info.region, viewOf(p), false);  // behind transparent: an exact copy
  return p;
}

void copyPixels(const PartialImage& src, PixelView dst, const Rect& r) {
  if (r.empty()) return;
  for (int y = r.y0; y < r.y1; ++y)
    std::memcpy(dst.rgba + (size_t(y - dst.rect.y0) * dst.rect.width() + (r.x0 - dst.rect.x0)) * 4,
                src.pixel(r.x0, y), size_t(r.width()) * 4 * sizeof(float));
}

}  // namespace br

// Sparse image frames: exact round trips, the awkward shapes, the byte count of the wire format
// (16 bytes per active pixel plus 8 per run plus a 32-byte header) and bad frames failing cleanly.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <random>

#include "composite/LocalComposite.h"
#include "composite/SparseImage.h"
#include "core/Error.h"
#include "core/SparePool.h"

namespace br {
namespace {

// Premultiplied random pixels; a fraction `holes` of them exactly transparent (inactive).
PartialImage randomPartial(const Rect& r, double holes, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  PartialImage p;
  p.reset(r);
  for (size_t i = 0; i < p.rgba.size(); i += 4) {
    if (u(rng) < holes) continue;
    float a = u(rng);
    p.rgba[i] = a * u(rng), p.rgba[i + 1] = a * u(rng), p.rgba[i + 2] = a * u(rng);
    p.rgba[i + 3] = a;
  }
  return p;
}

int64_t activeIn(const PartialImage& p, const Rect& region) {
  int64_t n = 0;
  Rect r = p.rect.intersect(region);
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) n += isActive(p.pixel(x, y));
  return n;
}

// Decoding must give back exactly src's pixels inside src.rect and transparency outside.
void expectRoundTrip(const PartialImage& src, const Rect& region) {
  Bytes f = encodeSparse(src, region);
  SparseFrameInfo info = inspectSparse(f);
  const int64_t active = activeIn(src, region);
  EXPECT_EQ(info.activePixels, active);
  EXPECT_EQ(f.size(), kSparseHeaderBytes + kSparseRunBytes * size_t(info.runs) +
                          kSparsePixelBytes * size_t(active));
  PartialImage d = decodeSparse(f);
  ASSERT_EQ(d.rect, region.empty() ? Rect{} : region);
  for (int y = region.y0; y < region.y1; ++y)
    for (int x = region.x0; x < region.x1; ++x) {
      const float* got = d.pixel(x, y);
      bool inside = x >= src.rect.x0 && x < src.rect.x1 && y >= src.rect.y0 && y < src.rect.y1;
      for (int c = 0; c < 4; ++c)
        ASSERT_EQ(got[c], inside ? src.pixel(x, y)[c] : 0.0f) << x << "," << y << " c" << c;
    }
}

TEST(SparseImage, RoundTripsOverlappingAndOverhangingRegions) {
  std::mt19937 rng(1);
  PartialImage p = randomPartial({3, 2, 40, 31}, 0.4, rng);
  for (Rect region : {Rect{3, 2, 40, 31}, Rect{0, 0, 50, 40}, Rect{10, 5, 20, 6},
                      Rect{35, 0, 45, 40}, Rect{0, 0, 3, 2}, Rect{39, 30, 40, 31}})
    expectRoundTrip(p, region);
}

TEST(SparseImage, AllInactiveIsOneRunAndNoPixels) {
  PartialImage p;
  p.reset({0, 0, 17, 9});
  Bytes f = encodeSparse(p, p.rect);
  EXPECT_EQ(f.size(), kSparseHeaderBytes + kSparseRunBytes);
  EXPECT_EQ(inspectSparse(f).activePixels, 0);
  expectRoundTrip(p, p.rect);
}

TEST(SparseImage, AllActiveIsOneRunOfEveryPixel) {
  std::mt19937 rng(2);
  PartialImage p = randomPartial({5, 5, 30, 20}, 0.0, rng);
  p.rgba[3] = 0.5f;  // make sure no pixel drew all-zero by chance
  Bytes f = encodeSparse(p, p.rect);
  EXPECT_EQ(inspectSparse(f).runs, 1);
  EXPECT_EQ(f.size(), kSparseHeaderBytes + kSparseRunBytes + kSparsePixelBytes * 25 * 15);
  expectRoundTrip(p, p.rect);
}

TEST(SparseImage, OnePixelWideTallAndSinglePixel) {
  std::mt19937 rng(3);
  for (Rect r : {Rect{4, 0, 5, 33}, Rect{0, 7, 29, 8}, Rect{2, 2, 3, 3}})
    for (double holes : {0.0, 0.5, 1.0}) {
      PartialImage p = randomPartial(r, holes, rng);
      expectRoundTrip(p, r);
      expectRoundTrip(p, {0, 0, 40, 40});
    }
}

TEST(SparseImage, EmptyRegionIsAHeaderOnly) {
  std::mt19937 rng(4);
  PartialImage p = randomPartial({0, 0, 8, 8}, 0.2, rng);
  Bytes f = encodeSparse(p, {4, 4, 4, 9});
  EXPECT_EQ(f.size(), kSparseHeaderBytes);
  EXPECT_EQ(decodeSparse(f).rect, Rect{});
}

// A disc of N active pixels in a 64x64 region: 16 N bytes of pixels plus one run per row it
// touches plus one trailing run, plus the header. Noise costs a run per active stretch instead.
TEST(SparseImage, BytesAreSixteenPerActivePixelPlusSmallOverhead) {
  PartialImage p;
  p.reset({0, 0, 64, 64});
  int64_t n = 0, rows = 0;
  for (int y = 0; y < 64; ++y) {
    bool any = false;
    for (int x = 0; x < 64; ++x)
      if ((x - 31.5) * (x - 31.5) + (y - 30.5) * (y - 30.5) < 20.0 * 20.0) {
        float* px = p.pixel(x, y);
        px[0] = px[3] = 0.5f;
        ++n, any = true;
      }
    rows += any;
  }
  Bytes f = encodeSparse(p, p.rect);
  EXPECT_EQ(inspectSparse(f).runs, rows + 1);
  EXPECT_EQ(f.size(), size_t(16 * n + 8 * (rows + 1) + 32));
  EXPECT_LT(double(f.size()), 16.0 * double(n) * 1.03 + 32);
  std::printf("disc: %lld active pixels -> %zu bytes (16 N = %lld)\n", (long long)n, f.size(),
              (long long)(16 * n));
}

TEST(SparseImage, BlendsInFrontAndBehind) {
  PartialImage held, in;
  held.reset({0, 0, 2, 1});
  in.reset({0, 0, 2, 1});
  const float h[4] = {0.2f, 0.1f, 0.0f, 0.4f}, s[4] = {0.0f, 0.3f, 0.3f, 0.5f};
  for (int x = 0; x < 2; ++x) std::memcpy(held.pixel(x, 0), h, sizeof h);
  std::memcpy(in.pixel(1, 0), s, sizeof s);  // pixel 0 of `in` is inactive: held stays as is
  PartialImage a = held, b = held;
  Bytes f = encodeSparse(in, in.rect);
  blendSparse(f, in.rect, viewOf(a), true);
  blendSparse(f, in.rect, viewOf(b), false);
  for (int c = 0; c < 4; ++c) {
    EXPECT_EQ(a.pixel(0, 0)[c], h[c]);
    EXPECT_EQ(b.pixel(0, 0)[c], h[c]);
    EXPECT_FLOAT_EQ(a.pixel(1, 0)[c], s[c] + (1 - s[3]) * h[c]);  // in over held
    EXPECT_FLOAT_EQ(b.pixel(1, 0)[c], h[c] + (1 - h[3]) * s[c]);  // held over in
  }
}

class BadFrame : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 rng(5);
    src = randomPartial({0, 0, 6, 5}, 0.3, rng);
    good = encodeSparse(src, src.rect);
    dst.reset(src.rect);
  }
  void expectRejected(const Bytes& f, const Rect& expected) {
    EXPECT_THROW(inspectSparse(f), InternalError);
    EXPECT_THROW(blendSparse(f, expected, viewOf(dst), false), InternalError);
  }
  PartialImage src, dst;
  Bytes good;
};

TEST_F(BadFrame, GoodFrameIsAccepted) {
  EXPECT_NO_THROW(inspectSparse(good));
  EXPECT_NO_THROW(blendSparse(good, src.rect, viewOf(dst), false));
}

TEST_F(BadFrame, HeaderFieldsAreChecked) {
  expectRejected(Bytes(good.begin(), good.begin() + 20), src.rect);  // truncated header
  for (size_t at : {size_t(0), size_t(4), size_t(6)}) {              // magic, version, kind
    Bytes f = good;
    f[at] ^= std::byte{0x40};
    expectRejected(f, src.rect);
  }
  Bytes neg = good;  // x1 < x0
  int32_t x1 = -3;
  std::memcpy(neg.data() + 16, &x1, 4);
  expectRejected(neg, src.rect);
}

TEST_F(BadFrame, PayloadLengthAndRunsAreChecked) {
  Bytes extra = good;
  extra.push_back(std::byte{0});
  expectRejected(extra, src.rect);
  expectRejected(Bytes(good.begin(), good.end() - 4), src.rect);  // length says more
  Bytes lie = Bytes(good.begin(), good.end() - 16);               // length field fixed up
  uint64_t len = lie.size() - kSparseHeaderBytes;
  std::memcpy(lie.data() + 24, &len, 8);
  expectRejected(lie, src.rect);  // runs now claim pixels the payload lacks
  Bytes over = good;              // first run's inactive count overflows the region
  uint32_t big = 1000;
  std::memcpy(over.data() + kSparseHeaderBytes, &big, 4);
  expectRejected(over, src.rect);
}

TEST_F(BadFrame, RegionMustBeTheExpectedOneInsideTheBuffer) {
  EXPECT_THROW(blendSparse(good, {0, 0, 6, 4}, viewOf(dst), false), InternalError);
  PartialImage small;
  small.reset({0, 0, 3, 3});
  EXPECT_THROW(blendSparse(good, src.rect, viewOf(small), false), InternalError);
}

}  // namespace
}  // namespace br

namespace br {
namespace {

// Buffers reused frame after frame keep their memory as they grow within the image: the same
// allocation (whose pages stay mapped), never a fresh one to fault in again.
TEST(ReusedBuffers, ResetWithinImageGrowsOnceToTheImage) {
  const Rect image{0, 0, 64, 48};
  PartialImage buf;
  resetWithinImage(buf, {0, 0, 8, 8}, image);
  const float* first = buf.rgba.data();
  EXPECT_EQ(buf.rgba.size(), 8u * 8 * 4);
  EXPECT_GE(buf.rgba.capacity(), size_t(image.area()) * 4);
  buf.rgba[5] = 1.0f;
  resetWithinImage(buf, {10, 10, 64, 48}, image);  // larger: the same memory, transparent
  EXPECT_EQ(buf.rgba.data(), first);
  EXPECT_EQ(buf.rect, (Rect{10, 10, 64, 48}));
  EXPECT_EQ(std::count(buf.rgba.begin(), buf.rgba.end(), 0.0f), ptrdiff_t(buf.rgba.size()));
}

// A reset that first writes room reserved earlier faults in those pages: it counts as a growth
// (for the cost calibration to leave out), and one within what was written before does not.
TEST(ReusedBuffers, FirstWriteOfReservedRoomCountsAsAGrowth) {
  const Rect image{0, 0, 640, 480};
  PartialImage buf;
  uint64_t grown = buffersGrown();
  resetWithinImage(buf, {0, 0, 64, 64}, image);  // allocates room for the image
  EXPECT_EQ(buffersGrown(), grown + 1);
  grown = buffersGrown();
  resetWithinImage(buf, {0, 0, 32, 64}, image);  // within the written part
  resetWithinImage(buf, {100, 100, 164, 164}, image);
  EXPECT_EQ(buffersGrown(), grown);
  resetWithinImage(buf, {0, 0, 320, 240}, image);  // beyond it: pages written first now
  EXPECT_EQ(buffersGrown(), grown + 1);
  grown = buffersGrown();
  resetWithinImage(buf, {0, 0, 320, 240}, image);
  resetWithinImage(buf, {0, 0, 64, 64}, image);
  EXPECT_EQ(buffersGrown(), grown);
  PartialImage other;
  other.reset({0, 0, 16, 16});  // allocated to fit: counted once, by assignZeroed
  EXPECT_EQ(buffersGrown(), grown + 1);
  std::swap(buf, other);  // what was written moves with the storage
  grown = buffersGrown();
  other.reset({0, 0, 320, 240});
  buf.reset({0, 0, 16, 16});
  EXPECT_EQ(buffersGrown(), grown);
}

TEST(ReusedBuffers, GrowOnceLeavesRoomForLargerMessages) {
  Bytes b;
  growOnce(b, 1000);
  const std::byte* first = b.data();
  EXPECT_GE(b.capacity(), 2000u);
  b.resize(1000);
  growOnce(b, 1900);  // fits: nothing moves
  EXPECT_EQ(b.data(), first);
  EXPECT_EQ(b.size(), 1000u);
}

// growOnce writes its whole room once: a page a later, larger message first wrote faulted in
// that message's encode (docs/perf.md). Every page of the capacity is resident after it.
TEST(ReusedBuffers, GrowOnceMapsEveryPageOfItsRoom) {
  Bytes b;
  growOnce(b, size_t(3) << 20);
  const long page = sysconf(_SC_PAGESIZE);
  const uintptr_t begin = reinterpret_cast<uintptr_t>(b.data()) & ~uintptr_t(page - 1);
  const uintptr_t end = reinterpret_cast<uintptr_t>(b.data()) + b.capacity();
  std::vector<unsigned char> resident((end - begin + page - 1) / page);
  ASSERT_EQ(mincore(reinterpret_cast<void*>(begin), end - begin, resident.data()), 0);
  EXPECT_EQ(std::count_if(resident.begin(), resident.end(), [](unsigned char r) { return r & 1; }),
            ptrdiff_t(resident.size()));
}

TEST(SparePool, TakeGivesTheSmallestThatHoldsElseTheLargest) {
  SparePool pool;
  for (size_t n : {100, 5000, 2000}) {
    Bytes b;
    b.reserve(n);
    pool.recycle(std::move(b));
  }
  EXPECT_EQ(pool.take(1500).capacity(), 2000u);
  EXPECT_EQ(pool.take(9000).capacity(), 5000u);  // none holds it: the largest, to grow
  EXPECT_EQ(pool.take(10).capacity(), 100u);
  EXPECT_EQ(pool.take(10).capacity(), 0u);  // empty
}

TEST(SparePool, KeepsTheLargest) {
  SparePool pool(2);
  for (size_t n : {300, 100, 200}) {
    Bytes b;
    b.reserve(n);
    pool.recycle(std::move(b));
  }
  EXPECT_EQ(pool.size(), 2u);
  EXPECT_EQ(pool.take(0).capacity(), 200u);
  EXPECT_EQ(pool.take(0).capacity(), 300u);
}

// A receive that learns its length from its first part takes a buffer at least that large and
// keeps the buffer's size where it is larger, so growing to the whole writes nothing.
TEST(SparePool, AtLeastKeepsALargerSizeAndCountsTheBufferOut) {
  SparePool pool(1);
  Bytes kept(5000, std::byte{7});
  const std::byte* at = kept.data();
  pool.recycle(std::move(kept));
  Bytes b = pool.atLeast(2048);
  EXPECT_EQ(b.data(), at);
  EXPECT_EQ(b.size(), 5000u);  // not shrunk to 2048
  EXPECT_EQ(b[4999], std::byte{7});
  Bytes fresh = pool.atLeast(100);  // nothing kept: grown, sized to what was asked
  EXPECT_EQ(fresh.size(), 100u);
  // Two were out at once, so both are kept though the pool keeps 1 at least.
  pool.recycle(std::move(b));
  pool.recycle(std::move(fresh));
  EXPECT_EQ(pool.size(), 2u);
}

// The receive bug of session 16: after a large message, each small one was grown to twice the
// largest (megabytes allocated and faulted in for 17 KB). A small one now keeps its buffer;
// one no buffer holds grows to twice its own size, however large the messages before it.
TEST(SparePool, ASmallReceiveAfterALargeOneKeepsItsSmallBuffer) {
  SparePool pool;
  Bytes big = pool.sized(1 << 20);
  EXPECT_EQ(big.size(), size_t(1) << 20);
  EXPECT_GE(big.capacity(), size_t(2) << 20);
  Bytes small;
  small.reserve(20000);
  const std::byte* at = small.data();
  pool.recycle(std::move(small));
  pool.recycle(std::move(big));
  Bytes got = pool.sized(17000);
  EXPECT_EQ(got.data(), at);  // the small spare, not grown
  EXPECT_EQ(got.size(), 17000u);
  Bytes larger = pool.sized(3 << 20);  // holds none: the largest spare grows to 2 x 3 MiB
  EXPECT_GE(larger.capacity(), size_t(6) << 20);
  Bytes fresh = pool.sized(5000);  // the spares are taken: a fresh one of 2 x 5000, not 12 MiB
  EXPECT_EQ(fresh.size(), 5000u);
  EXPECT_LT(fresh.capacity(), size_t(1) << 20);
}

// Direct-send with 16 fragments keeps some 20-30 messages a rank in flight: all of them come
// back to the pool, and a frame like the last one takes them again without growing any.
TEST(SparePool, KeepsAFramesMessagesInFlight) {
  SparePool pool;
  auto frame = [&] {
    std::vector<Bytes> inFlight;
    for (int i = 0; i < 30; ++i) inFlight.push_back(pool.sized(size_t(1000 + 100 * i)));
    for (Bytes& b : inFlight) pool.recycle(std::move(b));
  };
  frame();
  const uint64_t grown = buffersGrown();
  frame();
  EXPECT_EQ(buffersGrown(), grown);
}

}  // namespace
}  // namespace br

// The opacity exchange's pieces (app/OpacityExchange.h): the per-tile threshold that makes front
// and rear together reach `ert`, the transmittance frames (rounded up, every field checked) and
// who waits for whom.
#include <gtest/gtest.h>

#include "app/OpacityExchange.h"
#include "core/Error.h"

namespace br {
namespace {

TEST(OpacityExchange, TileThresholdStopsWhenFrontAndRearReachErt) {
  EXPECT_FLOAT_EQ(tileThreshold(0.99f, 1.0f), 0.99f);  // nothing in front: the plain threshold
  EXPECT_EQ(tileThreshold(0.99f, 0.0099f), 0.0f);      // hidden: no samples at all
  EXPECT_EQ(tileThreshold(0.99f, 0.005f), 0.0f);
  EXPECT_GT(tileThreshold(1.0f, 0.001f), 1.0f);  // termination off: the kernel never stops
  for (float ert : {0.6f, 0.9f, 0.99f})
    for (float front : {0.02f, 0.1f, 0.5f, 0.9f}) {
      const float thr = tileThreshold(ert, front);
      if (front <= 1 - ert) continue;
      // At the rear's stop its transmittance is 1 - thr; with the front's, at most 1 - ert.
      EXPECT_LE(front * (1 - thr), (1 - ert) * (1 + 1e-5f)) << ert << " " << front;
      EXPECT_GT(thr, 0.0f);
      EXPECT_LE(thr, ert);
    }
}

TEST(OpacityExchange, TransmittanceFramesRoundUpAndCheckEveryField) {
  PartialImage p;
  p.reset({2, 3, 7, 6});
  for (int y = 3; y < 6; ++y)
    for (int x = 2; x < 7; ++x) p.pixel(x, y)[3] = float(x + 5 * y) / 40.0f;
  const Rect region{3, 4, 6, 6};
  Bytes frame = encodeTransmittance(p, 5, 1, region);
  TransmittanceBand t = decodeTransmittance(frame);
  EXPECT_EQ(t.brick, 5);
  EXPECT_EQ(t.band, 1);
  EXPECT_EQ(t.region, region);
  ASSERT_EQ(t.t.size(), 6u);
  for (int y = 4; y < 6; ++y)
    for (int x = 3; x < 6; ++x) {
      const float sent = float(t.t[size_t((y - 4) * 3 + (x - 3))]) / 65535.0f;
      const float truth = 1.0f - p.pixel(x, y)[3];
      EXPECT_GE(sent, truth) << "never more opaque than it is";
      EXPECT_LE(sent, truth + 2.0f / 65535.0f);
    }
  Bytes shorter(frame.begin(), frame.end() - 1);
  EXPECT_THROW(decodeTransmittance(shorter), InternalError);
  Bytes badMagic = frame;
  badMagic[0] = std::byte{0};
  EXPECT_THROW(decodeTransmittance(badMagic), InternalError);
  Bytes badVersion = frame;
  badVersion[4] = std::byte{9};
  EXPECT_THROW(decodeTransmittance(badVersion), InternalError);
  EXPECT_THROW(decodeTransmittance(Bytes(3)), InternalError);
}

TEST(OpacityExchange, RearBricksWaitOnlyForBricksThatHideMuchOfThem) {
  // Brick 0 in front of 1 (same rectangle), 2 beside 0 sharing a 2-pixel strip with it and 1.
  std::vector<Rect> rects = {{0, 0, 40, 40}, {2, 2, 38, 38}, {38, 0, 80, 40}};
  OcclusionGraph g = occlusionGraph({0, 2, 1}, rects);
  EXPECT_TRUE(g.front[0].empty());
  EXPECT_TRUE(g.front[2].empty());  // a strip of 2 x 40 is < 10% of 42 x 40: side by side
  EXPECT_EQ(g.front[1], (std::vector<int>{0}));
}

}  // namespace
}  // namespace br

// The image comparison of `brickray compare` (8-bit levels) and the --background parser.
#include <gtest/gtest.h>

#include <cmath>

#include "../core/TempDir.h"
#include "core/Error.h"
#include "deliver/Background.h"
#include "deliver/ImageCompare.h"
#include "deliver/ImageFile.h"

namespace br {
namespace {

ImageLevels levels(int w, int h, uint8_t v = 0) {
  ImageLevels img;
  img.width = w, img.height = h;
  img.rgba.assign(size_t(w) * size_t(h) * 4, v);
  return img;
}
uint8_t* at(ImageLevels& img, int x, int y) {
  return img.rgba.data() + (size_t(y) * size_t(img.width) + size_t(x)) * 4;
}

TEST(ImageCompare, MeasuresTheLargestChannelDifference) {
  ImageLevels a = levels(4, 3), b = levels(4, 3);
  EXPECT_EQ(imageDiff(a, b).maxDiff, 0);
  EXPECT_EQ(imageDiff(a, b).worstX, -1);
  // 3 levels in green at (2, 1), 1 level in alpha at (0, 0).
  at(b, 2, 1)[1] = 3;
  at(b, 0, 0)[3] = 1;
  ImageDiff d = imageDiff(a, b);
  EXPECT_EQ(d.maxDiff, 3);
  EXPECT_EQ(d.worstX, 2);
  EXPECT_EQ(d.worstY, 1);
  EXPECT_EQ(d.pixelsOver, 2);
  EXPECT_EQ(imageDiff(a, b, 2).pixelsOver, 1);
  EXPECT_EQ(imageDiff(a, b, 3).pixelsOver, 0);
  // Either way round: a darker b is as different as a brighter one.
  EXPECT_EQ(imageDiff(b, a).maxDiff, 3);
  EXPECT_THROW(imageDiff(a, levels(3, 4)), InputError);
}

// A one-level difference is exactly one level at every level and in every channel: it passes
// tolerance 1 and fails tolerance 0 (scaled to floats, 1/255 * 255 came out above 1 at levels
// 1, 2, 4, ..., 128 and tolerance 1 rejected them).
TEST(ImageCompare, OneLevelPassesToleranceOneAtEveryLevel) {
  for (int level = 0; level <= 254; ++level)
    for (int k = 0; k < 4; ++k) {
      ImageLevels a = levels(2, 1, uint8_t(level)), b = a;
      at(b, 1, 0)[k] = uint8_t(level + 1);
      ImageDiff d = imageDiff(a, b, 1);
      EXPECT_EQ(d.maxDiff, 1) << "level " << level << " channel " << k;
      EXPECT_EQ(d.pixelsOver, 0) << "level " << level << " channel " << k;
      EXPECT_EQ(imageDiff(a, b, 0).pixelsOver, 1) << "level " << level << " channel " << k;
    }
}

// The same through the files `brickray compare` reads: two PNGs one level apart at every level.
TEST(ImageCompare, PngsOneLevelApartPassToleranceOne) {
  test::TempDir dir;
  Image lo(255, 1), hi(255, 1);
  for (int x = 0; x < 255; ++x)
    for (int k = 0; k < 3; ++k) {
      lo.pixel(x, 0)[k] = float(x) / 255.0f;
      hi.pixel(x, 0)[k] = float(x + 1) / 255.0f;
      lo.pixel(x, 0)[3] = hi.pixel(x, 0)[3] = 1;
    }
  writeImage(lo, {0, 0, 0}, dir.file("lo.png"), false);
  writeImage(hi, {0, 0, 0}, dir.file("hi.png"), false);
  ImageLevels a = readPngLevels(dir.file("lo.png")), b = readPngLevels(dir.file("hi.png"));
  for (int x = 0; x < 255; ++x) ASSERT_EQ(at(a, x, 0)[0], x);  // the levels were written exactly
  EXPECT_EQ(imageDiff(a, b, 1).pixelsOver, 0);
  EXPECT_EQ(imageDiff(a, b, 1).maxDiff, 1);
  EXPECT_EQ(imageDiff(a, b, 0).pixelsOver, 255);
}

TEST(ImageCompare, DiffPngShowsWhereImagesDiffer) {
  test::TempDir dir;
  ImageLevels a = levels(3, 2), b = levels(3, 2);
  at(b, 1, 1)[0] = 10;   // times gain 8 -> 80
  at(b, 2, 0)[3] = 128;  // alpha difference shows in all three channels (saturated)
  std::string f = dir.file("diff.png");
  writeDiffPng(a, b, f, 8);
  ImageLevels d = readPngLevels(f);
  EXPECT_EQ(at(d, 1, 1)[0], 80);
  EXPECT_EQ(at(d, 1, 1)[1], 0);
  EXPECT_EQ(at(d, 2, 0)[2], 255);
  EXPECT_EQ(at(d, 0, 0)[0], 0);
  // Written by brickray, so the next failing run may replace it.
  EXPECT_NO_THROW(writeDiffPng(a, b, f, 8));
}

TEST(Background, ParsesFloatsAndHex) {
  auto c = parseBackground("0,0.5,1");
  EXPECT_EQ(c[0], 0);
  EXPECT_EQ(c[1], 0.5f);
  EXPECT_EQ(c[2], 1);
  c = parseBackground(" 0.25 , 1e-1,0 ");
  EXPECT_EQ(c[0], 0.25f);
  EXPECT_EQ(c[1], 0.1f);
  c = parseBackground("#FF8000");
  EXPECT_EQ(c[0], 1);
  EXPECT_EQ(c[1], 128 / 255.f);
  EXPECT_EQ(c[2], 0);
  EXPECT_EQ(parseBackground("#ff80aa")[2], 170 / 255.f);
}

TEST(Background, RefusesAnythingElse) {
  for (const char* bad : {"", "1,1", "1,1,1,1", "2,0,0", "-0.1,0,0", "1,1,", ",1,1", "a,b,c",
                          "#12345", "#1234567", "#GG0000", "red", "nan,0,0", "1,,1"}) {
    try {
      parseBackground(bad);
      ADD_FAILURE() << "accepted \"" << bad << "\"";
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("--background"), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace br

// The image comparison helper and the --background parser.
#include <gtest/gtest.h>

#include <cmath>

#include "../core/TempDir.h"
#include "core/Error.h"
#include "deliver/Background.h"
#include "deliver/ImageCompare.h"
#include "deliver/ImageFile.h"

namespace br {
namespace {

TEST(ImageCompare, MeasuresTheLargestChannelDifference) {
  Image a(4, 3), b(4, 3);
  EXPECT_EQ(imageDiff(a, b).maxDiff, 0);
  EXPECT_EQ(imageDiff(a, b).worstX, -1);
  // 3/255 in green at (2, 1), 1/255 in alpha at (0, 0).
  b.pixel(2, 1)[1] = 3 / 255.f;
  b.pixel(0, 0)[3] = 1 / 255.f;
  ImageDiff d = imageDiff(a, b);
  EXPECT_NEAR(d.maxDiff, 3, 1e-4);
  EXPECT_EQ(d.worstX, 2);
  EXPECT_EQ(d.worstY, 1);
  EXPECT_EQ(d.pixelsOver, 2);
  EXPECT_EQ(imageDiff(a, b, 2).pixelsOver, 1);
  EXPECT_EQ(imageDiff(a, b, 3.5).pixelsOver, 0);
  // A NaN is as different as it gets.
  b.pixel(3, 2)[0] = std::nanf("");
  EXPECT_TRUE(std::isinf(imageDiff(a, b).maxDiff));
  EXPECT_THROW(imageDiff(a, Image(3, 4)), InputError);
}

TEST(ImageCompare, DiffPngShowsWhereImagesDiffer) {
  test::TempDir dir;
  Image a(3, 2), b(3, 2);
  b.pixel(1, 1)[0] = 10 / 255.f;  // times gain 8 -> 80
  b.pixel(2, 0)[3] = 0.5f;        // alpha difference shows in all three channels (saturated)
  std::string f = dir.file("diff.png");
  writeDiffPng(a, b, f, 8);
  Image d = readPng(f);
  EXPECT_EQ(std::lround(d.pixel(1, 1)[0] * 255), 80);
  EXPECT_EQ(std::lround(d.pixel(1, 1)[1] * 255), 0);
  EXPECT_EQ(std::lround(d.pixel(2, 0)[2] * 255), 255);
  EXPECT_EQ(std::lround(d.pixel(0, 0)[0] * 255), 0);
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

// Generated volumes: metadata, known values, sub-box fills equal to cuts of the whole, and the
// refusal of bad names and sizes.
#include <cmath>
#include <numbers>

#include "read/TestUtil.h"

namespace br::test {
namespace {

// The published formula, written out again here rather than shared with the generator.
double mlReference(double x, double y, double z) {
  const double pi = std::numbers::pi, fm = 6.0, alpha = 0.25;
  const double rho = std::cos(2 * pi * fm * std::cos(pi * std::hypot(x, y) / 2));
  return (1 - std::sin(pi * z / 2) + alpha * (1 + rho)) / (2 * (1 + alpha));
}

float valueAt(VolumeSource& s, int64_t i, int64_t j, int64_t k) {
  return readPart<float>(s, {{i, j, k}, {i + 1, j + 1, k + 1}})[0];
}

TEST(Builtin, MarschnerLobbDefaultsFollowTheContract) {
  auto s = openVolume("builtin:marschner-lobb");
  const VolumeInfo& info = s->info();
  EXPECT_EQ(info.dims, (Vec3i{256, 256, 256}));
  EXPECT_EQ(info.type, ScalarType::Float32);
  EXPECT_EQ(info.centering, Centering::Nodal);
  for (int a = 0; a < 3; ++a) {
    EXPECT_DOUBLE_EQ(info.origin[a], -1.0);
    EXPECT_DOUBLE_EQ(info.spacing[a], 2.0 / 255.0);
  }
  EXPECT_DOUBLE_EQ(info.domain().hi.x, 1.0);
  EXPECT_EQ(openVolume("builtin:shells")->info().dims, (Vec3i{128, 128, 128}));
  EXPECT_EQ(openVolume("builtin:noise")->info().dims, (Vec3i{128, 128, 128}));
}

TEST(Builtin, MarschnerLobbKnownValues) {
  // On a 5^3 grid the values sit at -1, -0.5, 0, 0.5, 1.
  auto s = openVolume("builtin:marschner-lobb:5");
  EXPECT_NEAR(valueAt(*s, 2, 2, 2), 0.6, 1e-6);  // centre: rho(0) = cos(12 pi) = 1
  EXPECT_NEAR(valueAt(*s, 2, 2, 4), 0.2, 1e-6);  // top: sin(pi/2) = 1
  EXPECT_NEAR(valueAt(*s, 2, 2, 0), 1.0, 1e-6);  // bottom: sin(-pi/2) = -1
  EXPECT_NEAR(valueAt(*s, 4, 2, 2), 0.6, 1e-6);  // r = 1: rho = cos(0) = 1
  EXPECT_NEAR(valueAt(*s, 3, 2, 3), mlReference(0.5, 0, 0.5), 1e-6);
  EXPECT_NEAR(valueAt(*s, 0, 0, 1), mlReference(-1, -1, -0.5), 1e-6);
}

TEST(Builtin, MarschnerLobbAnisotropicSizeSetsEachAxis) {
  auto s = openVolume("builtin:marschner-lobb:9x5x3");
  EXPECT_EQ(s->info().dims, (Vec3i{9, 5, 3}));
  EXPECT_DOUBLE_EQ(s->info().spacing.x, 0.25);
  EXPECT_DOUBLE_EQ(s->info().spacing.y, 0.5);
  EXPECT_DOUBLE_EQ(s->info().spacing.z, 1.0);
  auto v = readAll<float>(*s);
  for (int64_t k = 0; k < 3; ++k)
    for (int64_t j = 0; j < 5; ++j)
      for (int64_t i = 0; i < 9; ++i)
        EXPECT_NEAR(v[size_t((k * 5 + j) * 9 + i)],
                    mlReference(-1 + 0.25 * i, -1 + 0.5 * j, -1.0 + k), 1e-6);
}

TEST(Builtin, SubBoxIsBitIdenticalToTheCutOfTheWhole) {
  for (std::string name : {"marschner-lobb", "shells", "noise"}) {
    const Vec3i d{11, 7, 6};
    auto s = openVolume("builtin:" + name + ":11x7x6");
    auto whole = readAll<float>(*s);
    for (const Box3i& b : awkwardBoxes(d)) {
      auto part = readPart<float>(*s, b);
      auto expect = cut(whole, d, b);
      ASSERT_EQ(part.size(), expect.size());
      EXPECT_EQ(std::memcmp(part.data(), expect.data(), part.size() * sizeof(float)), 0) << name;
    }
  }
}

TEST(Builtin, MoreThan2To32ValuesDoNotWrap) {
  // 2048 * 2048 * 1025 = 4299161600 > 2^32: a wrapped index would land elsewhere.
  auto s = openVolume("builtin:marschner-lobb:2048x2048x1025");
  EXPECT_EQ(s->info().dims.product(), int64_t(4299161600));
  const Box3i corner{{2046, 2045, 1023}, {2048, 2048, 1025}};
  auto v = readPart<float>(*s, corner);
  size_t n = 0;
  for (int64_t k = corner.lo.z; k < corner.hi.z; ++k)
    for (int64_t j = corner.lo.y; j < corner.hi.y; ++j)
      for (int64_t i = corner.lo.x; i < corner.hi.x; ++i)
        EXPECT_NEAR(v[n++],
                    mlReference(-1 + i * 2.0 / 2047, -1 + j * 2.0 / 2047, -1 + k * 2.0 / 1024),
                    1e-5);
}

TEST(Builtin, ShellsPeakAtTheirRadii) {
  // 41 values per axis: spacing 0.05, so x = 0.3, 0.55, 0.8 are grid points 26, 31, 36.
  auto s = openVolume("builtin:shells:41");
  EXPECT_NEAR(valueAt(*s, 26, 20, 20), 1.0, 1e-6);
  EXPECT_NEAR(valueAt(*s, 31, 20, 20), 0.66, 1e-6);
  EXPECT_NEAR(valueAt(*s, 36, 20, 20), 0.33, 1e-6);
  EXPECT_LT(valueAt(*s, 20, 20, 20), 1e-6);                             // empty centre
  EXPECT_LT(valueAt(*s, 0, 0, 0), 1e-6);                                // empty corner
  EXPECT_NEAR(valueAt(*s, 20, 26, 20), valueAt(*s, 20, 20, 14), 1e-6);  // spherical
}

TEST(Builtin, NoiseIsDeterministicSmoothAndInUnitRange) {
  auto a = readAll<float>(*openVolume("builtin:noise:32"));
  auto b = readAll<float>(*openVolume("builtin:noise:32"));
  EXPECT_EQ(a, b);
  float lo = 1, hi = 0, maxStep = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    lo = std::min(lo, a[i]);
    hi = std::max(hi, a[i]);
    if (i % 32 != 31) maxStep = std::max(maxStep, std::fabs(a[i + 1] - a[i]));
  }
  EXPECT_GE(lo, 0.0f);
  EXPECT_LE(hi, 1.0f);
  EXPECT_GT(hi - lo, 0.3f);   // has structure
  EXPECT_LT(maxStep, 0.25f);  // but no jumps between neighbours
}

TEST(Builtin, RejectsUnknownNamesAndBadSizes) {
  EXPECT_TRUE(
      throwsWith<UsageError>([] { openVolume("builtin:"); }, {"builtin:", "marschner-lobb"}));
  EXPECT_TRUE(throwsWith<UsageError>([] { openVolume("builtin:teapot"); },
                                     {"teapot", "marschner-lobb, shells, noise"}));
  struct Bad {
    const char* size;
    const char* why;
  };
  for (Bad b : {Bad{"0", "at least 2"}, Bad{"1", "at least 2"}, Bad{"-3", "at least 2"},
                Bad{"abc", "whole numbers"}, Bad{"", "whole numbers"}, Bad{"4x4", "three sizes"},
                Bad{"4x4x4x4", "three sizes"}, Bad{"4x0x4", "positive whole numbers"},
                Bad{"4xx4", "whole numbers"}, Bad{"99999999999999999999", "whole numbers"},
                Bad{"5000", "2^36"}, Bad{"100000x100000x100000", "2^36"},
                Bad{"4000000000x4000000000x4000000000", "2^36"}, Bad{"8:2", "whole numbers"}}) {
    const std::string input = std::string("builtin:noise:") + b.size;
    EXPECT_TRUE(throwsWith<UsageError>([&] { openVolume(input); }, {input, b.why})) << input;
  }
}

}  // namespace
}  // namespace br::test

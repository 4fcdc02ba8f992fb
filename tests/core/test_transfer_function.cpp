// The transfer-function table: colour maps, opacity SPECs (docs/transfer-function.md), ParaView
// colour-map JSON and --range, with expected values derived by hand in the comments.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "TempDir.h"
#include "core/ColorMaps.h"
#include "core/Error.h"
#include "core/TransferFunction.h"

namespace br {
namespace {

constexpr int kN = TransferFunction::kSize;
double u(int i) {
  return double(i) / (kN - 1);
}

TransferFunction build(const std::string& colormap, const std::string& opacity = "",
                       const std::string& range = "") {
  return buildTransferFunction({colormap, opacity, range});
}
TransferFunction opacity(const std::string& spec) {
  return build("grayscale", spec);
}
float alpha(const TransferFunction& tf, int i) {
  return tf.table[size_t(i)][3];
}

// A decimal that parses back to exactly i / 1023, so a control point can sit on entry i.
std::string at(int i) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", u(i));
  return buf;
}

void expectRgb(const TransferFunction& tf, int i, double r, double g, double b, double eps) {
  EXPECT_NEAR(tf.table[size_t(i)][0], r, eps) << "entry " << i;
  EXPECT_NEAR(tf.table[size_t(i)][1], g, eps) << "entry " << i;
  EXPECT_NEAR(tf.table[size_t(i)][2], b, eps) << "entry " << i;
}

template <typename E>
std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception of the expected type";
  return "";
}

// ---------------------------------------------------------------- range

TEST(TransferFunction, RangeParsesAndRefusesNonsense) {
  TransferFunction tf = build("grayscale", "", "-5.5:1e3");
  EXPECT_TRUE(tf.hasRange);
  EXPECT_EQ(tf.lo, -5.5);
  EXPECT_EQ(tf.hi, 1000);
  EXPECT_FALSE(build("grayscale").hasRange);
  for (const char* bad : {"5:1", "1:1", "a:b", "1", "1:2:3", "nan:1", "1:inf", ":1", "1:"}) {
    std::string msg = messageOf<UsageError>([&] { build("grayscale", "", bad); });
    EXPECT_NE(msg.find("--range"), std::string::npos) << bad << ": " << msg;
  }
}

// ---------------------------------------------------------------- opacity

TEST(Opacity, DefaultIsTransparentLowThenRisesToHalf) {
  // Empty SPEC = points:0.1,0;0.4,0.02;1,0.5: 0 up to u = 0.1, 0.02 at 0.4, 0.5 at 1.
  TransferFunction tf = opacity("");
  EXPECT_EQ(alpha(tf, 0), 0);
  EXPECT_EQ(alpha(tf, 100), 0);  // u = 0.0978
  EXPECT_NEAR(alpha(tf, 1023), 0.5, 1e-6);
  EXPECT_NEAR(alpha(tf, 200), 0.02 * (u(200) - 0.1) / 0.3, 1e-6);
  EXPECT_NEAR(alpha(tf, 700), 0.02 + 0.48 * (u(700) - 0.4) / 0.6, 1e-6);
  // "default" names the same function, so it can be combined with others.
  TransferFunction d = opacity("default");
  for (int i = 0; i < kN; ++i) ASSERT_EQ(alpha(tf, i), alpha(d, i));
}

TEST(Opacity, RampFlatAndPoints) {
  TransferFunction r = opacity("ramp");  // alpha = u
  for (int i : {0, 1, 333, 1023}) EXPECT_NEAR(alpha(r, i), u(i), 1e-6);
  TransferFunction f = opacity("flat:0.3");
  for (int i : {0, 512, 1023}) EXPECT_NEAR(alpha(f, i), 0.3, 1e-6);
  // points:0,0;0.3,0;1,0.8 -> 0 up to 0.3, then 0.8 * (u - 0.3) / 0.7.
  TransferFunction p = opacity("points:0,0;0.3,0;1,0.8");
  EXPECT_EQ(alpha(p, 200), 0);
  EXPECT_NEAR(alpha(p, 700), 0.8 * (u(700) - 0.3) / 0.7, 1e-6);
  EXPECT_NEAR(alpha(p, 1023), 0.8, 1e-6);
  // One point: a constant; points past the ends hold the end values.
  TransferFunction one = opacity("points:0.5,0.2");
  EXPECT_NEAR(alpha(one, 0), 0.2, 1e-6);
  EXPECT_NEAR(alpha(one, 1023), 0.2, 1e-6);
  TransferFunction mid = opacity("points:0.25,0.1;0.75,0.9");
  EXPECT_NEAR(alpha(mid, 10), 0.1, 1e-6);
  EXPECT_NEAR(alpha(mid, 1000), 0.9, 1e-6);
  // ramp:U0,U1 reaches 1.
  EXPECT_NEAR(alpha(opacity("ramp:0.2,0.4"), 800), 1, 1e-6);
}

TEST(Opacity, GaussianMatchesVisItShape) {
  // Peak on entry 512, width 100 entries: x1 = k / 100 for entry 512 + k.
  const std::string x = at(512), w = at(100);
  // yBias 0: exp(-4 x1^2): k = 0 -> 1, k = 50 -> e^-1, k = 99 -> exp(-3.9204); k = 101 outside.
  TransferFunction g = opacity("gauss:" + x + ",1," + w);
  EXPECT_NEAR(alpha(g, 512), 1, 1e-6);
  EXPECT_NEAR(alpha(g, 562), std::exp(-1.0), 1e-6);
  EXPECT_NEAR(alpha(g, 462), std::exp(-1.0), 1e-6);
  EXPECT_NEAR(alpha(g, 611), std::exp(-3.9204), 1e-6);
  EXPECT_EQ(alpha(g, 613), 0);
  EXPECT_EQ(alpha(g, 411), 0);
  // Height scales it.
  EXPECT_NEAR(alpha(opacity("gauss:" + x + ",0.5," + w), 562), 0.5 * std::exp(-1.0), 1e-6);
  // yBias 1: parabola 1 - x1^2 = 0.75 at k = 50; yBias 0.5: halfway, 0.5 * 0.75 + 0.5 / e;
  // yBias 2: flat top, 1 across the support; yBias 1.5: 0.5 * 0.75 + 0.5.
  EXPECT_NEAR(alpha(opacity("gauss:" + x + ",1," + w + ",0,1"), 562), 0.75, 1e-6);
  EXPECT_NEAR(alpha(opacity("gauss:" + x + ",1," + w + ",0,0.5"), 562),
              0.375 + 0.5 * std::exp(-1.0), 1e-6);
  EXPECT_NEAR(alpha(opacity("gauss:" + x + ",1," + w + ",0,2"), 605), 1, 1e-6);
  EXPECT_NEAR(alpha(opacity("gauss:" + x + ",1," + w + ",0,1.5"), 562), 0.875, 1e-6);
  // xBias 50 entries moves the peak to 562 and keeps the support 412..612: the right side is
  // squeezed to 50 entries (x1 = 25 / 50 at entry 587), the left stretched to 150 (75 / 150 at
  // entry 487).
  TransferFunction b = opacity("gauss:" + x + ",1," + w + "," + at(50) + ",0");
  EXPECT_NEAR(alpha(b, 562), 1, 1e-6);
  EXPECT_NEAR(alpha(b, 587), std::exp(-1.0), 1e-6);
  EXPECT_NEAR(alpha(b, 487), std::exp(-1.0), 1e-6);
  EXPECT_EQ(alpha(b, 614), 0);
}

TEST(Opacity, TermsCombineByMaximum) {
  const std::string g1 = "gauss:" + at(200) + ",1," + at(50);
  const std::string g2 = "gauss:" + at(800) + ",0.5," + at(30);
  TransferFunction both = opacity(g1 + "+" + g2);
  EXPECT_NEAR(alpha(both, 200), 1, 1e-6);
  EXPECT_NEAR(alpha(both, 800), 0.5, 1e-6);
  EXPECT_EQ(alpha(both, 500), 0);
  // The same bump twice is not twice as high (max, not sum).
  TransferFunction twice = opacity(g1 + "+" + g1);
  EXPECT_NEAR(alpha(twice, 200), 1, 1e-6);
  EXPECT_NEAR(alpha(twice, 225), std::exp(-1.0), 1e-6);
  // A floor under a bump; "1e+0"-style exponents are numbers, not term separators.
  TransferFunction floor = opacity("gauss:5e-1,1e+0,1e-1 + flat:2e-2");
  EXPECT_NEAR(alpha(floor, 0), 0.02, 1e-6);
  EXPECT_NEAR(alpha(floor, 1023), 0.02, 1e-6);
  EXPECT_GT(alpha(floor, 512), 0.99);
}

TEST(Opacity, MalformedSpecsAreRefusedClearly) {
  for (const char* bad : {"foo",
                          "gauss:0.5,1",
                          "gauss:0.5,1,0",
                          "gauss:0.5,1,0.1,0.2,0",
                          "gauss:0.5,1,0.1,0,3",
                          "gauss:0.5,2,0.1",
                          "points:0,0;0.3",
                          "points:0.5,0;0.2,1",
                          "points:",
                          "points:0,1.5",
                          "flat:2",
                          "flat:abc",
                          "flat:",
                          "ramp:0.8,0.2",
                          "ramp:0.1",
                          "ramp:0,1,0.5,1",
                          "ramp+",
                          "+ramp",
                          "ramp++flat:0.1",
                          "default:1"}) {
    std::string msg = messageOf<UsageError>([&] { opacity(bad); });
    EXPECT_NE(msg.find("--opacity"), std::string::npos) << bad << ": " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_EQ(msg.back(), '.') << msg;
  }
}

// ---------------------------------------------------------------- colour maps

TEST(ColorMap, EveryNameBuildsAndUnknownNamesAreRefused) {
  std::vector<std::string> names = colorMapNames();
  EXPECT_EQ(names.size(), 10u);
  for (const auto& n : names) {
    TransferFunction tf = build(n);
    for (const auto& e : tf.table)
      for (float c : e) ASSERT_TRUE(c >= 0 && c <= 1) << n;
  }
  EXPECT_NO_THROW(build("Viridis"));  // case-insensitive
  std::string msg = messageOf<UsageError>([] { build("virdis"); });
  EXPECT_NE(msg.find("viridis"), std::string::npos) << msg;  // lists what exists
  EXPECT_NE(msg.find("virdis"), std::string::npos) << msg;
}

TEST(ColorMap, EndColoursAndKnownSamples) {
  constexpr double q = 1.0 / 255;
  // Grayscale: u itself.
  expectRgb(build("grayscale"), 0, 0, 0, 0, 1e-7);
  expectRgb(build("grayscale"), 300, u(300), u(300), u(300), 1e-6);
  // matplotlib's first and last entries.
  expectRgb(build("viridis"), 0, 68 * q, 1 * q, 84 * q, 1e-6);
  expectRgb(build("viridis"), 1023, 253 * q, 231 * q, 37 * q, 1e-6);
  expectRgb(build("inferno"), 1023, 252 * q, 255 * q, 164 * q, 1e-6);
  expectRgb(build("magma"), 0, 0, 0, 4 * q, 1e-6);
  expectRgb(build("plasma"), 0, 13 * q, 8 * q, 135 * q, 1e-6);
  expectRgb(build("plasma"), 1023, 240 * q, 249 * q, 33 * q, 1e-6);
  // viridis at 0.5 is matplotlib's entry 128 = (33, 145, 140) (u = 0.50196 holds sample 128).
  expectRgb(build("viridis"), 514, 33 * q, 145 * q, 140 * q, 1.5 * q);
  // jet: dark blue to dark red, green at its centre plateau.
  expectRgb(build("jet"), 0, 0, 0, 0.5, 1e-6);
  expectRgb(build("jet"), 1023, 0.5, 0, 0, 1e-6);
  // Between 0.375 and 0.64 red is (u - 0.35) / 0.31 and blue (0.65 - u) / 0.31, green 1.
  expectRgb(build("jet"), 512, (u(512) - 0.35) / 0.31, 1, (0.65 - u(512)) / 0.31, 1e-5);
  // hot and black-body run black (or nearly) to white; black-body is red at 0.4.
  expectRgb(build("hot"), 1023, 1, 1, 1, 1e-6);
  expectRgb(build("black-body"), 0, 0, 0, 0, 1e-6);
  expectRgb(build("black-body"), 409, 0.9016, 0, 0, 3e-3);
  // rainbow: HSV blue -> red without wrap: cyan at 1/4, green at 1/2, yellow at 3/4.
  TransferFunction rb = build("rainbow");
  expectRgb(rb, 0, 0, 0, 1, 1e-6);
  expectRgb(rb, 256, 0, 1, 1, 5e-3);
  expectRgb(rb, 511, 0, 1, 0, 5e-3);
  expectRgb(rb, 767, 1, 1, 0, 5e-3);
  expectRgb(rb, 1023, 1, 0, 0, 1e-6);
}

TEST(ColorMap, CoolToWarmIsMorelandsDivergingMap) {
  // Moreland, "Diverging Color Maps for Scientific Visualization" (2009), table of the
  // cool-to-warm map in 8-bit sRGB: 0 -> (59,76,192), 0.25 -> (141,176,254),
  // 0.5 -> (221,221,221), 0.75 -> (244,154,123), 1 -> (180,4,38). ParaView's preset blends
  // its three points in Msh space, which reproduces the table to within rounding.
  constexpr double q = 1.0 / 255;
  TransferFunction tf = build("cool-to-warm");
  expectRgb(tf, 0, 59 * q, 76 * q, 192 * q, 1.5 * q);
  expectRgb(tf, 256, 141 * q, 176 * q, 254 * q, 2 * q);
  expectRgb(tf, 767, 244 * q, 154 * q, 123 * q, 2 * q);
  expectRgb(tf, 1023, 180 * q, 4 * q, 38 * q, 1.5 * q);
  // The white point: the table straddles u = 0.5 between entries 511 and 512.
  expectRgb(tf, 512, 221 * q, 221 * q, 221 * q, 2 * q);
  // The default colour map is this one.
  TransferFunction d = buildTransferFunction({});
  for (int i = 0; i < kN; ++i) ASSERT_EQ(d.table[size_t(i)], tf.table[size_t(i)]);
}

TEST(ColorMap, PerceptualMapsGetLighter) {
  // viridis, inferno, magma and plasma are built to rise monotonically in lightness; so must
  // their sampled tables (relative luminance of the linearised sRGB).
  auto lin = [](double c) { return c > 0.04045 ? std::pow((c + 0.055) / 1.055, 2.4) : c / 12.92; };
  for (const char* name : {"viridis", "inferno", "magma", "plasma", "grayscale", "black-body"}) {
    TransferFunction tf = build(name);
    double prev = -1;
    for (const auto& e : tf.table) {
      double y = 0.2126 * lin(e[0]) + 0.7152 * lin(e[1]) + 0.0722 * lin(e[2]);
      ASSERT_GE(y, prev - 1e-4) << name;
      prev = y;
    }
  }
}

// ---------------------------------------------------------------- ParaView JSON

TEST(ParaViewJson, PointsInDataUnitsAreRescaledOntoTheTable) {
  test::TempDir dir;
  // -1000..3000 (CT units): black, red at 1000 (= u 0.5), white at 3000.
  std::string f = dir.write("ct.json", R"([{"Name": "ct", "ColorSpace": "RGB",
      "RGBPoints": [-1000, 0, 0, 0,  1000, 1, 0, 0,  3000, 1, 1, 1], "NanColor": [1, 1, 0]}])");
  TransferFunction tf = build(f);
  expectRgb(tf, 0, 0, 0, 0, 1e-6);
  expectRgb(tf, 1023, 1, 1, 1, 1e-6);
  expectRgb(tf, 256, 2 * u(256), 0, 0, 1e-6);  // halfway to red at u = 0.25
  expectRgb(tf, 767, 1, 2 * u(767) - 1, 2 * u(767) - 1, 1e-6);
  // No "Points": the default opacity.
  EXPECT_NEAR(alpha(tf, 1023), 0.5, 1e-6);
}

TEST(ParaViewJson, DivergingPresetEqualsTheBuiltInMap) {
  test::TempDir dir;
  std::string f = dir.write("cw.json", R"({"ColorSpace": "Diverging", "Name": "Cool to Warm",
      "RGBPoints": [0, 0.23137254902, 0.298039215686, 0.752941176471,
                    0.5, 0.865, 0.865, 0.865, 1, 0.705882352941, 0.0156862745098, 0.149019607843]})");
  TransferFunction a = build(f), b = build("cool-to-warm");
  for (int i = 0; i < kN; ++i) ASSERT_EQ(a.table[size_t(i)], b.table[size_t(i)]) << i;
}

TEST(ParaViewJson, OpacityPointsWithMidpointAndSharpness) {
  test::TempDir dir;
  auto pv = [&](const std::string& points) {
    return dir.write("o.json",
                     R"({"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "Points": [)" + points + "]}");
  };
  // Linear (midpoint 0.5, sharpness 0) over 0..1023, rescaled: alpha = u.
  TransferFunction lin = build(pv("0, 0, 0.5, 0, 1023, 1, 0.5, 0"));
  EXPECT_NEAR(alpha(lin, 300), u(300), 1e-6);
  // Midpoint 256/1023: the curve reaches (y1 + y2) / 2 = 0.5 there; below it 0.5 s / mid (entry
  // 128 -> 0.25), above it 0.5 + 0.5 (s - mid) / (1 - mid).
  TransferFunction mid = build(pv("0, 0, " + at(256) + ", 0, 1, 1, 0.5, 0"));
  EXPECT_NEAR(alpha(mid, 256), 0.5, 1e-6);
  EXPECT_NEAR(alpha(mid, 128), 0.25, 1e-6);
  EXPECT_NEAR(alpha(mid, 640), 0.5 + 0.5 * 384.0 / 767, 1e-6);  // (640 - 256) / (1023 - 256)
  // Sharpness 1: a step at the midpoint.
  TransferFunction step = build(pv("0, 0, 0.5, 1, 1, 1, 0.5, 0"));
  EXPECT_EQ(alpha(step, 500), 0);
  EXPECT_EQ(alpha(step, 520), 1);
  // Sharpness 0.5 at s = 0.25: s' = 0.5 (2 s)^(1 + 5) = 1/128; Hermite with slope 0.5:
  // h2 + 0.5 (h3 + h4) = 3/128^2 + 0.5 (1/128 - 3/128^2) - tiny = 0.0039983 (entry 256 has
  // s = 0.25024, which moves it to 0.00402).
  TransferFunction sharp = build(pv("0, 0, 0.5, 0.5, 1, 1, 0.5, 0"));
  EXPECT_NEAR(alpha(sharp, 256), 0.0040, 2e-4);
  EXPECT_NEAR(alpha(sharp, 1023 - 256), 1 - 0.0040, 2e-4);  // symmetric about the midpoint
  // An explicit --opacity wins over the file's Points.
  TransferFunction over =
      buildTransferFunction({pv("0, 0, 0.5, 1, 1, 1, 0.5, 0"), "flat:0.25", ""});
  EXPECT_NEAR(alpha(over, 0), 0.25, 1e-6);
}

TEST(ParaViewJson, BadFilesAreRefusedClearly) {
  test::TempDir dir;
  const std::pair<const char*, const char*> cases[] = {
      {"broken.json", R"({"RGBPoints": [0, 0, 0, 0,)"},
      {"none.json", R"({"Name": "x", "IndexedColors": [1, 0, 0]})"},
      {"arity.json", R"({"RGBPoints": [0, 0, 0, 0, 1, 1, 1]})"},
      {"two.json", R"([{"RGBPoints": [0, 0, 0, 0]}, {"RGBPoints": [0, 0, 0, 0]}])"},
      {"text.json", R"({"RGBPoints": [0, "red", 0, 0]})"},
      {"order.json", R"({"RGBPoints": [1, 0, 0, 0, 0, 1, 1, 1]})"},
      {"colour.json", R"({"RGBPoints": [0, 0, 0, 0, 1, 255, 255, 255]})"},
      {"space.json", R"({"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "ColorSpace": "Step"})"},
      {"same.json", R"({"RGBPoints": [5, 0, 0, 0, 5, 1, 1, 1]})"},
      {"points.json", R"({"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "Points": [0, 0, 0.5]})"},
      {"number.json", "42"},
  };
  for (const auto& [name, text] : cases) {
    std::string path = dir.write(name, text);
    std::string msg = messageOf<InputError>([&] { build(path); });
    EXPECT_NE(msg.find(path), std::string::npos) << name << ": " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  EXPECT_NE(messageOf<InputError>([&] { build(dir.file("broken.json")); }).find("not valid JSON"),
            std::string::npos);
  EXPECT_THROW(build(dir.file("missing.json")), InputError);
}

}  // namespace
}  // namespace br

// View files: exactly VisIt's View3D keys, defaults for missing ones, clear refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <random>

#include "TempDir.h"
#include "core/Error.h"
#include "core/ViewFile.h"

namespace br {
namespace {

void expectSame(const View3D& a, const View3D& b) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.focus[i], b.focus[i]);
    EXPECT_EQ(a.viewNormal[i], b.viewNormal[i]);
    EXPECT_EQ(a.viewUp[i], b.viewUp[i]);
    EXPECT_EQ(a.axis3DScales[i], b.axis3DScales[i]);
  }
  EXPECT_EQ(a.viewAngle, b.viewAngle);
  EXPECT_EQ(a.parallelScale, b.parallelScale);
  EXPECT_EQ(a.nearPlane, b.nearPlane);
  EXPECT_EQ(a.farPlane, b.farPlane);
  EXPECT_EQ(a.imagePan[0], b.imagePan[0]);
  EXPECT_EQ(a.imagePan[1], b.imagePan[1]);
  EXPECT_EQ(a.imageZoom, b.imageZoom);
  EXPECT_EQ(a.perspective, b.perspective);
}

std::string inputError(const std::string& path) {
  try {
    readViewFile(path);
  } catch (const InputError& e) {
    std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_NE(m.find(path), std::string::npos) << m;
    return m;
  }
  ADD_FAILURE() << "no InputError for " << path;
  return "";
}

TEST(ViewFile, ReadsEveryKey) {
  test::TempDir dir;
  // A view as VisIt's CLI prints it, in JSON.
  std::string f = dir.write("v.json", R"({
    "viewNormal": [-0.454822, -0.852912, 0.256277], "focus": [0, 0, 0.00015],
    "viewUp": [0.110004, 0.231757, 0.966534], "viewAngle": 30, "parallelScale": 0.000259808,
    "nearPlane": -0.000519615, "farPlane": 0.000519615, "imagePan": [-0.0158611, 0.296352],
    "imageZoom": 1.21, "perspective": false, "axis3DScales": [1, 2, 0.5]})");
  View3D v = readViewFile(f);
  EXPECT_EQ(v.viewNormal.y, -0.852912);
  EXPECT_EQ(v.focus.z, 0.00015);
  EXPECT_EQ(v.viewUp.z, 0.966534);
  EXPECT_EQ(v.viewAngle, 30);
  EXPECT_EQ(v.parallelScale, 0.000259808);
  EXPECT_EQ(v.nearPlane, -0.000519615);
  EXPECT_EQ(v.farPlane, 0.000519615);
  EXPECT_EQ(v.imagePan[0], -0.0158611);
  EXPECT_EQ(v.imagePan[1], 0.296352);
  EXPECT_EQ(v.imageZoom, 1.21);
  EXPECT_FALSE(v.perspective);
  EXPECT_EQ(v.axis3DScales.y, 2);
}

TEST(ViewFile, MissingKeysKeepTheDefaults) {
  test::TempDir dir;
  std::string f = dir.write("v.json", R"({"viewNormal": [1, 0, 0], "imageZoom": 2})");
  View3D plain = readViewFile(f);
  View3D expect;
  expect.viewNormal = {1, 0, 0};
  expect.imageZoom = 2;
  expectSame(plain, expect);
  // With the app's default view (the one that fits the volume), the rest comes from there.
  View3D fit = defaultView({{0, 0, 0}, {10, 20, 30}});
  View3D v = readViewFile(f, fit);
  fit.viewNormal = {1, 0, 0};
  fit.imageZoom = 2;
  expectSame(v, fit);
  // An empty object is the defaults themselves.
  expectSame(readViewFile(dir.write("e.json", "{}")), View3D{});
}

TEST(ViewFile, RoundTripsExactly) {
  test::TempDir dir;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 20; ++i) {
    View3D v;
    v.focus = {u(rng) * 1e6, u(rng) * 1e-7, u(rng)};
    v.viewNormal = {u(rng), u(rng), 1 + u(rng) * 0.5};
    v.viewUp = {u(rng), 1.5, u(rng)};
    v.viewAngle = 50 + 40 * u(rng);
    v.parallelScale = 2 + u(rng);
    v.nearPlane = -3 + u(rng);
    v.farPlane = 3 + u(rng);
    v.imagePan[0] = u(rng) / 3;
    v.imagePan[1] = u(rng) / 7;
    v.imageZoom = 1.5 + u(rng);
    v.perspective = i % 2 == 0;
    v.axis3DScales = {1 + u(rng) * 0.5, 1, 2};
    std::string json = viewToJson(v);
    expectSame(readViewFile(dir.write("rt.json", json)), v);
  }
}

TEST(ViewFile, WritesExactlyTheElevenKeys) {
  auto j = nlohmann::json::parse(viewToJson(View3D{}));
  std::vector<std::string> keys;
  for (const auto& [k, val] : j.items()) keys.push_back(k);
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(keys, (std::vector<std::string>{"axis3DScales", "farPlane", "focus", "imagePan",
                                            "imageZoom", "nearPlane", "parallelScale",
                                            "perspective", "viewAngle", "viewNormal", "viewUp"}));
  EXPECT_TRUE(j["perspective"].is_boolean());
  EXPECT_EQ(j["imagePan"].size(), 2u);
}

TEST(ViewFile, RefusesUnknownKeysAndWrongTypes) {
  test::TempDir dir;
  EXPECT_NE(inputError(dir.write("a.json", R"({"focal": [0, 0, 0]})")).find("\"focal\""),
            std::string::npos);
  EXPECT_NE(inputError(dir.write("b.json", R"({"eyeAngle": 2})")).find("does not support"),
            std::string::npos);
  for (const char* bad :
       {R"({"viewAngle": "30"})", R"({"focus": [1, 2]})", R"({"focus": [1, 2, "3"]})",
        R"({"perspective": 1})", R"({"imagePan": [0, 0, 0]})", R"({"imageZoom": null})",
        R"({"viewUp": {"x": 0}})", R"({"axis3DScales": 1})"}) {
    std::string m = inputError(dir.write("t.json", bad));
    EXPECT_NE(m.find(" not "), std::string::npos) << bad << ": " << m;
  }
}

TEST(ViewFile, RefusesImpossibleViews) {
  test::TempDir dir;
  for (const char* bad :
       {R"({"viewNormal": [0, 0, 0]})", R"({"viewUp": [0, 0, 0]})", R"({"viewUp": [0, 0, -3]})",
        R"({"viewAngle": 0})", R"({"viewAngle": 180})", R"({"parallelScale": 0})",
        R"({"imageZoom": -1})", R"({"nearPlane": 1, "farPlane": 1})",
        R"({"axis3DScales": [1, 0, 1]})"}) {
    inputError(dir.write("i.json", bad));
  }
}

TEST(ViewFile, MalformedJsonIsOneLine) {
  test::TempDir dir;
  for (const char* bad : {"{ focus: }", "{\"focus\": [0, 0, 0],\n\n", "", "[1, 2, 3]", "null"}) {
    std::string m = inputError(dir.write("m.json", bad));
    EXPECT_FALSE(m.empty()) << bad;
  }
  EXPECT_NE(inputError(dir.write("m.json", "{ focus: }")).find("not valid JSON"),
            std::string::npos);
  EXPECT_NE(inputError(dir.file("missing.json")).find("cannot be read"), std::string::npos);
}

}  // namespace
}  // namespace br

// NetCDF files written by netCDF's own tools: ncgen (Debian's netcdf-bin) from CDL text for the
// classic, 64-bit offset, CDF-5 and netCDF-4 formats, and python3-netcdf4 (with numpy, and h5py
// to find a chunk to damage) for chunked, deflated and big-endian netCDF-4 variables.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "read/Info.h"
#include "read/Parse.h"
#include "read/TestUtil.h"

namespace br::test {
namespace {

const Vec3i kDims{5, 4, 3};  // x, y, z: the CDL dimensions z = 3, y = 4, x = 5
const std::string kSpatial = "dimensions:\n  z = 3 ; y = 4 ; x = 5 ;\n";

// Runs a shell command, returning its exit status and what it printed.
std::pair<int, std::string> run(const std::string& command) {
  std::string out;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return {-1, "popen failed"};
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  return {pclose(p), out};
}

// Writes the CDL text `body` (inside "netcdf t { ... }") to path with ncgen -k kind.
::testing::AssertionResult ncgen(const std::string& kind, const std::string& body,
                                 const std::string& path) {
  if (run("command -v ncgen").first != 0)
    return ::testing::AssertionFailure()
           << "ncgen is missing: install Debian's netcdf-bin, which writes these test files";
  writeText(path + ".cdl", "netcdf t {\n" + body + "}\n");
  const auto [rc, out] = run("ncgen -k '" + kind + "' -o '" + path + "' '" + path + ".cdl'");
  if (rc != 0) return ::testing::AssertionFailure() << "ncgen -k " << kind << " failed: " << out;
  return ::testing::AssertionSuccess();
}

// CDL data: numbers separated by commas, NaN written as "_" (the variable's fill value).
template <typename T>
std::string list(const std::vector<T>& v) {
  std::string s;
  char buf[40];
  for (T x : v) {
    if (std::isnan(double(x)))
      std::snprintf(buf, sizeof buf, "_");
    else
      std::snprintf(buf, sizeof buf, "%.17g", double(x));
    s += (s.empty() ? "" : ", ") + std::string(buf);
  }
  return s;
}

// Equal values, NaN matching NaN, within tol.
template <typename T, typename U>
::testing::AssertionResult same(const std::vector<T>& got, const std::vector<U>& want,
                                double tol = 0) {
  if (got.size() != want.size())
    return ::testing::AssertionFailure() << got.size() << " values, not " << want.size();
  for (size_t i = 0; i < got.size(); ++i) {
    const double g = double(got[i]), w = double(want[i]);
    if (std::isnan(w) ? !std::isnan(g) : !(std::fabs(g - w) <= tol))
      return ::testing::AssertionFailure() << "value " << i << " is " << g << ", not " << w;
  }
  return ::testing::AssertionSuccess();
}

// Whole and sub-box reads give `whole`.
template <typename T, typename U>
void expectBoxes(VolumeSource& s, const std::vector<U>& whole, double tol = 0,
                 std::vector<Box3i> boxes = {}) {
  const Vec3i d = s.info().dims;
  EXPECT_TRUE(same(readAll<T>(s), whole, tol)) << s.info().variable;
  for (const Box3i& b : awkwardBoxes(d)) boxes.push_back(b);
  for (const Box3i& b : boxes)
    EXPECT_TRUE(same(readPart<T>(s, b), cut(whole, d, b), tol))
        << s.info().variable << " box " << dimsText(b.lo) << " to " << dimsText(b.hi);
}

std::vector<float> withNaN(std::vector<float> v, const std::vector<size_t>& at) {
  for (size_t i : at) v[i] = std::nanf("");
  return v;
}

// --- Types and formats ---------------------------------------------------------------------

struct TypeCase {
  const char* cdl;
  const char* var;
  ScalarType type;
  bool classic;  // the classic formats have it
};
const TypeCase kTypes[] = {
    {"byte", "b", ScalarType::Int8, true},     {"ubyte", "ub", ScalarType::UInt8, false},
    {"short", "s", ScalarType::Int16, true},   {"ushort", "us", ScalarType::UInt16, false},
    {"int", "i", ScalarType::Int32, true},     {"uint", "ui", ScalarType::UInt32, false},
    {"float", "f", ScalarType::Float32, true}, {"double", "d", ScalarType::Float64, true},
};

double rampStart(ScalarType t) {
  return t == ScalarType::UInt8 || t == ScalarType::UInt16 || t == ScalarType::UInt32 ? 2.0 : -30.5;
}

template <typename T>
void checkType(const std::string& path, const TypeCase& c, const std::string& format) {
  auto s = openVolume(path, {c.var, 0});
  EXPECT_EQ(s->info().type, c.type) << path << " " << c.var;
  EXPECT_EQ(s->info().dims, kDims);
  EXPECT_EQ(s->info().centering, Centering::Nodal);
  EXPECT_EQ(s->info().variable, c.var);
  EXPECT_EQ(s->info().timeSteps, 1);
  EXPECT_EQ(s->formatName(), format);
  EXPECT_EQ(s->info().spacing.x, 1.0);
  EXPECT_EQ(s->info().origin.z, 0.0);
  expectBoxes<T>(*s, ramp<T>(kDims, rampStart(c.type)));
}

TEST(NetcdfFormats, EveryTypeOfEveryFormatReadsBack) {
  struct Kind {
    const char* kind;
    const char* format;
    bool extended;  // has the unsigned types
  };
  for (const Kind& k :
       {Kind{"classic", "netcdf classic", false},
        Kind{"64-bit offset", "netcdf 64-bit offset", false}, Kind{"cdf5", "netcdf cdf5", true},
        Kind{"nc4", "netcdf-4", true}, Kind{"nc7", "netcdf-4 classic model", false}}) {
    TempDir dir;
    std::string vars, data;
    std::vector<std::string> names;
    for (const TypeCase& c : kTypes) {
      if (!c.classic && !k.extended) continue;
      vars += std::string("  ") + c.cdl + " " + c.var + "(z, y, x) ;\n";
      auto values = ramp<double>(kDims, rampStart(c.type));
      if (!isFloating(c.type))
        for (double& v : values) v = std::trunc(v);  // as ramp<T> converts
      data += std::string("  ") + c.var + " = " + list(values) + " ;\n";
      names.push_back(c.var);
    }
    const std::string path = dir.file("types.nc");
    ASSERT_TRUE(ncgen(k.kind, kSpatial + "variables:\n" + vars + "data:\n" + data, path));
    auto first = openVolume(path);
    EXPECT_EQ(first->info().variable, "b");  // the first variable, by default
    EXPECT_EQ(first->info().variables, names);
    for (const TypeCase& c : kTypes) {
      if (!c.classic && !k.extended) continue;
      switch (c.type) {
        case ScalarType::Int8:
          checkType<int8_t>(path, c, k.format);
          break;
        case ScalarType::UInt8:
          checkType<uint8_t>(path, c, k.format);
          break;
        case ScalarType::Int16:
          checkType<int16_t>(path, c, k.format);
          break;
        case ScalarType::UInt16:
          checkType<uint16_t>(path, c, k.format);
          break;
        case ScalarType::Int32:
          checkType<int32_t>(path, c, k.format);
          break;
        case ScalarType::UInt32:
          checkType<uint32_t>(path, c, k.format);
          break;
        case ScalarType::Float32:
          checkType<float>(path, c, k.format);
          break;
        case ScalarType::Float64:
          checkType<double>(path, c, k.format);
          break;
      }
    }
  }
}

// --- Time --------------------------------------------------------------------------------

TEST(NetcdfTime, FourDimensionalVariablesReadTheChosenStep) {
  TempDir dir;
  std::string steps;
  for (int t = 0; t < 3; ++t)
    steps += (t ? ", " : "") + list(ramp<double>(kDims, 1000.0 * t - 500));
  const std::string path = dir.file("time.nc");
  // Two record variables (one padded to 4 bytes per record), a fixed dimension named t, and a
  // 4-D variable whose first dimension is not time.
  ASSERT_TRUE(ncgen("classic",
                    "dimensions:\n  time = UNLIMITED ; t = 2 ; level = 2 ; z = 3 ; y = 4 ; "
                    "x = 5 ;\n"
                    "variables:\n  double time(time) ;\n  short v(time, z, y, x) ;\n"
                    "  byte flag(time) ;\n  float w(t, z, y, x) ;\n  float p(level, z, y, x) ;\n"
                    "data:\n  time = 0.5, 1.5, 4 ;\n  flag = 1, 2, 3 ;\n  v = " +
                        steps + " ;\n  w = " + list(ramp<double>(kDims, 0)) + ", " +
                        list(ramp<double>(kDims, 100)) + " ;\n",
                    path));
  for (int t : {2, 0, 1}) {
    auto s = openVolume(path, {"", t});
    EXPECT_EQ(s->info().variable, "v");
    EXPECT_EQ(s->info().variables, (std::vector<std::string>{"v", "w"}));
    EXPECT_EQ(s->info().timeSteps, 3);
    EXPECT_EQ(s->info().timeStep, t);
    EXPECT_EQ(s->info().dims, kDims);
    EXPECT_EQ(s->timeValues(), (std::vector<double>{0.5, 1.5, 4}));
    expectBoxes<int16_t>(*s, ramp<int16_t>(kDims, 1000.0 * t - 500));
  }
  auto w = openVolume(path, {"w", 1});
  EXPECT_EQ(w->info().timeSteps, 2);
  EXPECT_TRUE(w->timeValues().empty());  // t has no coordinate variable
  expectBoxes<float>(*w, ramp<float>(kDims, 100));

  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(path, {"", 3});
      },
      {"3 time steps (0 to 2)", "time step 3"}));
  EXPECT_TRUE(throwsWith<UsageError>([&] { openVolume(path, {"w", -1}); }, {"time step -1"}));
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(path, {"p", 0});
      },
      {"'p'", "4 dimensions (level, z, y, x)", "4 whose first is time", "choose one of v, w"}));

  // One record variable is stored unpadded (27 bytes a record): the size check must agree.
  const std::string one = dir.file("one.nc");
  ASSERT_TRUE(ncgen("classic",
                    "dimensions:\n  time = UNLIMITED ; z = 3 ; y = 3 ; x = 3 ;\n"
                    "variables:\n  byte r(time, z, y, x) ;\ndata:\n  r = " +
                        list(ramp<double>({3, 3, 3}, 0)) + ", " +
                        list(ramp<double>({3, 3, 3}, -20)) + " ;\n",
                    one));
  EXPECT_TRUE(same(readAll<int8_t>(*openVolume(one, {"", 1})), ramp<int8_t>({3, 3, 3}, -20)));
}

// --- Variables -----------------------------------------------------------------------------

TEST(NetcdfVariables, ChoicesAreTheThreeAndFourDimensionalVariablesOfReadableTypes) {
  TempDir dir;
  const std::string path = dir.file("vars.nc");
  ASSERT_TRUE(ncgen("nc4",
                    kSpatial +
                        "variables:\n  float x(x) ;\n  float plane(y, x) ;\n"
                        "  int64 big(z, y, x) ;\n  char text(z, y, x) ;\n"
                        "  string words(z, y, x) ;\n  float a(z, y, x) ;\n  double b(z, y, x) ;\n"
                        "data:\n  x = 0, 1, 2, 3, 4 ;\n  a = " +
                        list(ramp<double>(kDims, 1)) + " ;\n  b = " + list(ramp<double>(kDims, 2)) +
                        " ;\n",
                    path));
  auto s = openVolume(path);
  EXPECT_EQ(s->info().variable, "a");
  EXPECT_EQ(s->info().variables, (std::vector<std::string>{"a", "b"}));
  expectBoxes<float>(*s, ramp<float>(kDims, 1));
  expectBoxes<double>(*openVolume(path, {"b", 0}), ramp<double>(kDims, 2));

  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(path, {"nope", 0});
      },
      {"has no variable 'nope'", "it has a, b."}));
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(path, {"plane", 0});
      },
      {"'plane'", "2 dimensions (y, x)", "3 dimensions (z, y, x)", "choose one of a, b"}));
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(path, {"x", 0});
      },
      {"'x'", "1 dimension (x)"}));
  EXPECT_TRUE(throwsWith<InputError>(
      [&] {
        openVolume(path, {"big", 0});
      },
      {"'big' holds int64 values", "float or double"}));
  EXPECT_TRUE(throwsWith<InputError>(
      [&] {
        openVolume(path, {"text", 0});
      },
      {"'text' holds char values"}));
  EXPECT_TRUE(throwsWith<InputError>(
      [&] {
        openVolume(path, {"words", 0});
      },
      {"'words' holds string values"}));

  const std::string none = dir.file("none.nc");
  ASSERT_TRUE(ncgen("nc4",
                    kSpatial + "variables:\n  float plane(y, x) ;\n  int64 big(z, y, x) ;\n"
                               "  float p(x, z, y, x) ;\n",
                    none));
  EXPECT_TRUE(throwsWith<InputError>(
      [&] { openVolume(none); },
      {"has no variable of 3 dimensions", "'plane' (float, 2 dimensions (y, x))",
       "'big' (int64, 3 dimensions (z, y, x))", "'p' (float, 4 dimensions (x, z, y, x))"}));
}

// --- Fill values, valid ranges and packing -------------------------------------------------

TEST(NetcdfFill, FillMissingAndInvalidValuesBecomeNaNAndPackingIsKept) {
  TempDir dir;
  const auto sStored = ramp<int16_t>(kDims, -30.5);
  std::vector<double> s(sStored.begin(), sStored.end());
  s[0] = -999, s[7] = -998, s[59] = -997;
  auto f = ramp<double>(kDims, 0.25);
  f[3] = f[40] = NAN;  // written as "_": netCDF's default fill
  auto g = ramp<double>(kDims, 0.25);
  g[10] = 1e20;
  std::vector<double> ub, uc;  // written as the signed bytes of the unsigned values
  auto ubValues = ramp<double>(kDims, 2);
  ubValues[5] = 255;
  for (double v : ubValues) ub.push_back(v > 127 ? v - 256 : v);
  for (double v : ramp<double>(kDims, 100)) uc.push_back(v > 127 ? v - 256 : v);
  const std::string path = dir.file("fill.nc");
  ASSERT_TRUE(
      ncgen("classic",
            kSpatial +
                "variables:\n"
                "  short s(z, y, x) ; s:_FillValue = -999s ; s:missing_value = -998s, -997s ;\n"
                "    s:scale_factor = 0.5f ; s:add_offset = 10.f ;\n"
                "  float f(z, y, x) ;\n"
                "  float g(z, y, x) ; g:missing_value = 1e20 ;\n"
                "  byte r(z, y, x) ; r:valid_range = -10b, 50b ;\n"
                "  short p(z, y, x) ; p:scale_factor = 2.f ; p:valid_max = 100.f ;\n"
                "  byte ub(z, y, x) ; ub:_Unsigned = \"true\" ; ub:_FillValue = -1b ;\n"
                "  byte uc(z, y, x) ; uc:_Unsigned = \"true\" ;\n"
                "data:\n  s = " +
                list(s) + " ;\n  f = " + list(f) + " ;\n  g = " + list(g) + " ;\n  r = " +
                list(ramp<int8_t>(kDims, -30.5)) + " ;\n  p = " + list(ramp<double>(kDims, 1)) +
                " ;\n  ub = " + list(ub) + " ;\n  uc = " + list(uc) + " ;\n",
            path));

  // Fills are compared with the stored values; the packing stays for the renderer to apply.
  auto sv = openVolume(path, {"s", 0});
  EXPECT_EQ(sv->info().type, ScalarType::Float32);
  EXPECT_DOUBLE_EQ(sv->info().valueScale, 0.5);
  EXPECT_DOUBLE_EQ(sv->info().valueOffset, 10.0);
  expectBoxes<float>(*sv, withNaN({sStored.begin(), sStored.end()}, {0, 7, 59}));

  auto fv = openVolume(path, {"f", 0});
  EXPECT_EQ(fv->info().type, ScalarType::Float32);
  EXPECT_DOUBLE_EQ(fv->info().valueScale, 1.0);
  expectBoxes<float>(*fv, withNaN(ramp<float>(kDims, 0.25), {3, 40}));
  // A double missing_value on a float variable matches the value rounded to float.
  expectBoxes<float>(*openVolume(path, {"g", 0}), withNaN(ramp<float>(kDims, 0.25), {10}));

  std::vector<float> r;
  for (int8_t v : ramp<int8_t>(kDims, -30.5)) r.push_back(v < -10 || v > 50 ? NAN : float(v));
  auto rv = openVolume(path, {"r", 0});
  EXPECT_EQ(rv->info().type, ScalarType::Float32);
  expectBoxes<float>(*rv, r);

  // valid_max of scale_factor's type is in unpacked units: stored values above 50 are invalid.
  std::vector<float> p;
  for (float v : ramp<float>(kDims, 1)) p.push_back(v > 50 ? NAN : v);
  auto pv = openVolume(path, {"p", 0});
  EXPECT_DOUBLE_EQ(pv->info().valueScale, 2.0);
  expectBoxes<float>(*pv, p);

  // _Unsigned: the bytes are unsigned, and the fill -1b is 255.
  std::vector<float> ubWant(ubValues.begin(), ubValues.end());
  expectBoxes<float>(*openVolume(path, {"ub", 0}), withNaN(ubWant, {5}));
  auto ucv = openVolume(path, {"uc", 0});
  EXPECT_EQ(ucv->info().type, ScalarType::UInt8);
  expectBoxes<uint8_t>(*ucv, ramp<uint8_t>(kDims, 100));
}

// --- Coordinates ---------------------------------------------------------------------------

TEST(NetcdfCoordinates, UniformGiveOriginAndSpacingAndDecreasingAreReversed) {
  TempDir dir;
  const std::string path = dir.file("coords.nc");
  ASSERT_TRUE(ncgen("classic",
                    kSpatial +
                        "variables:\n  double x(x) ;\n  float y(y) ;\n  float z(z) ;\n"
                        "  int v(z, y, x) ;\n"
                        "data:\n  x = 10, 12.5, 15, 17.5, 20 ;\n  y = 90, 60, 30, 0 ;\n"
                        "  z = 0.1, 0.2, 0.3 ;\n  v = " +
                        list(ramp<double>(kDims, 1)) + " ;\n",
                    path));
  auto s = openVolume(path);
  EXPECT_EQ(s->info().variables, (std::vector<std::string>{"v"}));
  EXPECT_EQ(s->info().type, ScalarType::Int32);  // reversing keeps the stored type
  EXPECT_DOUBLE_EQ(s->info().origin.x, 10.0);
  EXPECT_DOUBLE_EQ(s->info().spacing.x, 2.5);
  EXPECT_DOUBLE_EQ(s->info().origin.y, 0.0);  // y decreases, so brickray's y runs 0 to 90
  EXPECT_DOUBLE_EQ(s->info().spacing.y, 30.0);
  EXPECT_NEAR(s->info().origin.z, 0.1, 1e-7);  // float coordinates: uniform within rounding
  EXPECT_NEAR(s->info().spacing.z, 0.1, 1e-7);
  const auto file = ramp<int32_t>(kDims, 1);
  std::vector<int32_t> want;
  for (int64_t k = 0; k < 3; ++k)
    for (int64_t j = 0; j < 4; ++j)
      for (int64_t i = 0; i < 5; ++i) want.push_back(file[size_t((k * 4 + (3 - j)) * 5 + i)]);
  expectBoxes<int32_t>(*s, want);
}

// Position of u in piecewise-linear index units over the increasing coordinates c.
double position(const std::vector<double>& c, double u) {
  size_t i = 0;
  while (i + 2 < c.size() && c[i + 1] <= u) ++i;
  return double(i) + (u - c[i]) / (c[i + 1] - c[i]);
}

TEST(NetcdfCoordinates, NonUniformAreResampledOntoTheirFinestStep) {
  TempDir dir;
  const std::string path = dir.file("nonuniform.nc");
  auto w = ramp<double>(kDims, 1);
  w[2] = -1;  // file (x 2, y 0, z 0): the fill
  ASSERT_TRUE(ncgen("nc4",
                    kSpatial +
                        "variables:\n  double x(x) ;\n  float y(y) ;\n  short v(z, y, x) ;\n"
                        "  short w(z, y, x) ; w:_FillValue = -1s ;\n"
                        "data:\n  x = 0, 1, 3, 4, 10 ;\n  y = 40, 30, 5, 0 ;\n  v = " +
                        list(ramp<double>(kDims, 1)) + " ;\n  w = " + list(w) + " ;\n",
                    path));
  auto s = openVolume(path);
  EXPECT_EQ(s->info().type, ScalarType::Float32);
  // x 0, 1, 3, 4, 10: finest step 1, 11 points; y 0, 5, 30, 40 (reversed): step 5, 9 points.
  EXPECT_EQ(s->info().dims, (Vec3i{11, 9, 3}));
  EXPECT_DOUBLE_EQ(s->info().origin.x, 0.0);
  EXPECT_DOUBLE_EQ(s->info().spacing.x, 1.0);
  EXPECT_DOUBLE_EQ(s->info().origin.y, 0.0);
  EXPECT_DOUBLE_EQ(s->info().spacing.y, 5.0);
  EXPECT_DOUBLE_EQ(s->info().spacing.z, 1.0);
  const std::vector<std::string> notes = s->notes();
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0],
            "'x': non-uniform axis (5 levels) resampled to 11 uniform points at 1, each level on "
            "a lattice point");
  EXPECT_EQ(notes[1],
            "'y': non-uniform axis (4 levels) resampled to 9 uniform points at 5, each level on a "
            "lattice point");
  // The ramp is linear in file indices, so each lattice point holds the ramp at its position
  // among the coordinates (y: brickray index p is file index 3 - p).
  const std::vector<double> xs{0, 1, 3, 4, 10}, ys{0, 5, 30, 40};
  std::vector<double> want;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 11; ++i)
        want.push_back(1 + position(xs, i) + 7 * (3 - position(ys, 5.0 * j)) + 53 * k);
  expectBoxes<float>(*s, want, 1e-4);

  // The fill at x = 3, y = 40 spoils only the lattice points that interpolate from it: x = 2
  // (half way from x = 1) and x = 3 itself, at y = 35 (half way from y = 30) and y = 40 (brickray
  // j = 7 and 8) of z = 0.
  auto f = openVolume(path, {"w", 0});
  const auto all = readAll<float>(*f);
  for (size_t i = 0; i < all.size(); ++i)
    EXPECT_EQ(std::isnan(all[i]), i == 79 || i == 80 || i == 90 || i == 91) << i;
  for (const Box3i& b : awkwardBoxes(f->info().dims))
    EXPECT_TRUE(same(readPart<float>(*f, b), cut(all, f->info().dims, b)));
}

// An ocean's depth levels (CF positive = "down"): the depth axis points down (world z =
// -depth, the surface on top), and no level is lost: the seven levels of the top 100 m each
// keep their own value at their own lattice point.
TEST(NetcdfCoordinates, DepthPointsDownAndEveryLevelKeepsItsValue) {
  TempDir dir;
  const std::string path = dir.file("ocean.nc");
  const std::vector<double> depth{0, 10, 20, 30, 50, 75, 100, 150, 200, 300};
  std::string values;
  for (size_t k = 0; k < depth.size(); ++k)
    for (int p = 0; p < 6; ++p) values += (values.empty() ? "" : ", ") + std::to_string(k + 1);
  ASSERT_TRUE(ncgen("classic",
                    "dimensions:\n  depth = 10 ; lat = 2 ; lon = 3 ;\n"
                    "variables:\n  double depth(depth) ; depth:units = \"m\" ;\n"
                    "    depth:positive = \"down\" ;\n  float lat(lat) ;\n  float lon(lon) ;\n"
                    "  float t(depth, lat, lon) ;\n"
                    "data:\n  depth = 0, 10, 20, 30, 50, 75, 100, 150, 200, 300 ;\n"
                    "  lat = -10, 10 ;\n  lon = 0, 1, 2 ;\n  t = " +
                        values + " ;\n",
                    path));
  auto s = openVolume(path);
  // Multiples of 5 m: 61 lattice points from z = -300 (index 0) up to the surface z = 0 (60).
  EXPECT_EQ(s->info().dims, (Vec3i{3, 2, 61}));
  EXPECT_DOUBLE_EQ(s->info().origin.z, -300.0);
  EXPECT_DOUBLE_EQ(s->info().spacing.z, 5.0);
  EXPECT_DOUBLE_EQ(s->info().domain().hi.z, 0.0);
  const auto notes = s->notes();
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0],
            "'depth' has positive = \"down\": world coordinate = -depth, so it points down; "
            "'depth': non-uniform axis (10 levels) resampled to 61 uniform points at 5 m, each "
            "level on a lattice point");
  const auto all = readAll<float>(*s);
  for (size_t k = 0; k < depth.size(); ++k) {
    const size_t z = size_t(60 - depth[k] / 5);  // lattice index of depth[k]
    for (size_t p = 0; p < 6; ++p)
      EXPECT_EQ(all[z * 6 + p], float(k + 1)) << "level " << k << " at depth " << depth[k];
  }
  EXPECT_EQ(s->axisUnits()[2], "m");
}

// Levels that no step of 1/1 ... 1/8 of the finest one puts on the lattice (1 and 1 + sqrt 2):
// the lattice takes the finest step, so no two levels share a point.
TEST(NetcdfCoordinates, UnevenLevelsGetTheFinestStep) {
  TempDir dir;
  const std::string path = dir.file("uneven.nc");
  ASSERT_TRUE(ncgen("classic",
                    "dimensions:\n  z = 3 ; y = 2 ; x = 2 ;\nvariables:\n  double z(z) ;\n"
                    "  float v(z, y, x) ;\ndata:\n  z = 0, 1, 2.41421356237 ;\n"
                    "  v = 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3 ;\n",
                    path));
  auto s = openVolume(path);
  EXPECT_EQ(s->info().dims.z, 4);  // 3 steps of 0.80 < 1, and no fraction of it hits 1
  EXPECT_DOUBLE_EQ(s->info().spacing.z, 2.41421356237 / 3);
  ASSERT_EQ(s->notes().size(), 1u);
  EXPECT_NE(s->notes()[0].find("no two levels on one point"), std::string::npos) << s->notes()[0];
}

// The ocean climatology of Debian's ferret-datasets (World Ocean Atlas, Levitus 1982): lon and
// lat in degrees, 20 depth levels 0 ... 5000 m with positive = "down", land as the fill value.
TEST(NetcdfRealData, LevitusClimatologyDepthPointsDownAndInfoSuggestsAScale) {
  const std::string path = std::string(BRICKRAY_DATA_DIR) + "/levitus_climatology.cdf";
  auto s = openVolume(path);
  EXPECT_EQ(s->info().variable, "TEMP");
  // Depths are multiples of 5 m (75 m is one): 1001 lattice points, every level on one.
  EXPECT_EQ(s->info().dims, (Vec3i{360, 180, 1001}));
  EXPECT_DOUBLE_EQ(s->info().spacing.z, 5.0);
  EXPECT_DOUBLE_EQ(s->info().origin.z, -5000.0);
  EXPECT_DOUBLE_EQ(s->info().domain().hi.z, 0.0);
  EXPECT_EQ(s->axisUnits()[0], "degrees_east");
  EXPECT_EQ(s->axisUnits()[2], "METERS");
  // The surface (top lattice point) is warm in the tropics; the deep ocean is cold; land (the
  // fill value) is NaN. Lattice (lon 180.5 at x = 160, lat 0.5 at y = 90).
  float surface = 0, deep = 0;
  s->read({{160, 90, 1000}, {161, 91, 1001}}, &surface);
  s->read({{160, 90, 200}, {161, 91, 201}}, &deep);  // 4000 m
  EXPECT_GT(surface, 25.0f);
  EXPECT_LT(deep, 4.0f);
  std::vector<float> top(360 * 180);
  s->read({{0, 0, 1000}, {360, 180, 1001}}, top.data());
  int land = 0;
  for (float v : top) land += std::isnan(v) ? 1 : 0;
  EXPECT_GT(land, 360 * 180 / 5);  // about 30% of the surface is land
  EXPECT_LT(land, 360 * 180 / 2);

  // 359 x 179 degrees by 5000 m: info suggests shrinking z.
  const auto scale = suggestedScale(s->info().domain(), true);
  ASSERT_TRUE(scale);
  EXPECT_EQ(scale->x, 1);
  EXPECT_EQ(scale->y, 1);
  EXPECT_DOUBLE_EQ(scale->z, 0.02);
  std::ostringstream out;
  printInfo(path, {}, out);
  EXPECT_NE(out.str().find("suggested scale: --scale 1,1,0.02 (the domain is 359 x 179 x 5000, "
                           "its axes in degrees and lengths"),
            std::string::npos)
      << out.str();
}

TEST(NetcdfInfo, ScaleIsSuggestedForExtremeAspectRatiosOnly) {
  EXPECT_FALSE(suggestedScale({{0, 0, 0}, {256, 256, 200}}, false));
  EXPECT_FALSE(suggestedScale({{0, 0, 0}, {1000, 1000, 30}}, false));  // a slab, 1:33
  EXPECT_FALSE(suggestedScale({{0, 0, 0}, {1000, 1000, 0}}, false));   // a slice
  const auto thin = suggestedScale({{0, 0, 0}, {1000, 1000, 1}}, false);
  ASSERT_TRUE(thin);
  EXPECT_DOUBLE_EQ(thin->z, 100);  // 1000 / (10 * 1)
  EXPECT_EQ(thin->x, 1);
  const auto deep = suggestedScale({{0, 0, 0}, {10, 10, 5000}}, false);
  ASSERT_TRUE(deep);
  EXPECT_DOUBLE_EQ(deep->z, 0.0005);  // 10 / (4 * 5000)
  // Degrees against metres: a ratio of 28 is enough.
  EXPECT_FALSE(suggestedScale({{0, 0, 0}, {359, 179, 5000}}, false));
  EXPECT_TRUE(suggestedScale({{0, 0, 0}, {359, 179, 5000}}, true));
}

// --- Chunked, deflated and big-endian netCDF-4 (python3-netcdf4) ----------------------------

const char* kPythonScript = R"(
import sys
import h5py, netCDF4, numpy as np
out = sys.argv[1]
def ramp(shape, a):  # shape (z, y, x): a + x + 7y + 53z, truncated toward zero like C++
    k, j, i = np.indices(shape)
    return a + i + 7.0 * j + 53.0 * k
shape = (20, 30, 40)
ds = netCDF4.Dataset(out + '/big.nc', 'w', format='NETCDF4')
for n, s in zip('zyx', shape): ds.createDimension(n, s)
ds.createVariable('f', 'f4', ('z', 'y', 'x'), zlib=True, shuffle=True, chunksizes=(7, 8, 16))[:] = ramp(shape, 1)
ds.createVariable('s', '>i2', ('z', 'y', 'x'), zlib=True, chunksizes=(5, 30, 40), endian='big')[:] = np.trunc(ramp(shape, -1500.5)).astype('>i2')
ds.createVariable('u', '>u2', ('z', 'y', 'x'), contiguous=True, endian='big')[:] = ramp(shape, 2).astype('>u2')
ds.createVariable('d', 'f8', ('z', 'y', 'x'), zlib=True, complevel=9)[:] = ramp(shape, 0.125)
m = ramp(shape, 1).astype('f4'); m[3, 4, 5] = -5; m[19, 29, 39] = -5
v = ds.createVariable('m', 'f4', ('z', 'y', 'x'), zlib=True, fill_value=-5.0)
v.set_auto_mask(False); v[:] = m
ds.close()
ds = netCDF4.Dataset(out + '/time.nc', 'w', format='NETCDF4')
ds.createDimension('time', None)
for n, s in zip('zyx', (8, 10, 12)): ds.createDimension(n, s)
ds.createVariable('time', 'f8', ('time',))[:] = [10, 20, 30]
v = ds.createVariable('v', 'i4', ('time', 'z', 'y', 'x'), zlib=True, chunksizes=(1, 4, 5, 6))
for t in range(3): v[t] = ramp((8, 10, 12), 1000 * t)
ds.close()
ds = netCDF4.Dataset(out + '/huge.nc', 'w', format='NETCDF4')
for n in 'zyx': ds.createDimension(n, 2**31 - 1)
ds.createVariable('v', 'f4', ('z', 'y', 'x'), chunksizes=(1, 1, 16))
ds.close()
with h5py.File(out + '/big.nc', 'r') as f:
    open(out + '/chunk.txt', 'w').write(str(f['f'].id.get_chunk_info(0).byte_offset))
with h5py.File(out + '/filter.nc', 'w') as f:  # an optional filter no library here knows
    dcpl = h5py.h5p.create(h5py.h5p.DATASET_CREATE)
    dcpl.set_chunk((2, 2, 2))
    dcpl.set_filter(32123, h5py.h5z.FLAG_OPTIONAL, ())
    d = h5py.h5d.create(f.id, b'v', h5py.h5t.NATIVE_FLOAT, h5py.h5s.create_simple((3, 4, 5)), dcpl=dcpl)
    d.write(h5py.h5s.ALL, h5py.h5s.ALL, np.zeros((3, 4, 5), dtype='f4'))
)";

// The files of kPythonScript, written once for the whole suite.
struct PythonFiles {
  TempDir dir;
  std::string error;
  std::string file(const std::string& name) const { return dir.file(name); }
};
const PythonFiles& pythonFiles() {
  static PythonFiles files;
  static const bool written = [] {
    const std::string python =
        std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    if (run(python + " -c 'import netCDF4, numpy, h5py'").first != 0) {
      files.error = python +
                    " cannot import netCDF4, numpy and h5py: install Debian's python3-netcdf4, "
                    "python3-numpy and python3-h5py, which write these test files";
      return false;
    }
    writeText(files.file("write.py"), kPythonScript);
    const auto [rc, out] =
        run(python + " '" + files.file("write.py") + "' '" + files.file("") + "'");
    if (rc != 0) files.error = "the python script that writes the test files failed: " + out;
    return rc == 0;
  }();
  (void)written;
  return files;
}

TEST(NetcdfCompressed, ChunkedDeflatedAndBigEndianVariablesReadBack) {
  const PythonFiles& py = pythonFiles();
  ASSERT_TRUE(py.error.empty()) << py.error;
  const Vec3i d{40, 30, 20};
  // Boxes that cut across chunks of 16 x 8 x 7 and across the 5-layer chunks of s.
  const std::vector<Box3i> boxes = {{{15, 7, 6}, {17, 9, 8}},
                                    {{0, 0, 4}, {40, 30, 11}},
                                    {{33, 0, 0}, {40, 30, 20}},
                                    {{3, 29, 19}, {37, 30, 20}}};
  auto f = openVolume(py.file("big.nc"));
  EXPECT_EQ(f->formatName(), "netcdf-4 (deflate)");
  EXPECT_EQ(f->info().dims, d);
  EXPECT_EQ(f->info().variables, (std::vector<std::string>{"f", "s", "u", "d", "m"}));
  expectBoxes<float>(*f, ramp<float>(d, 1), 0, boxes);
  auto s = openVolume(py.file("big.nc"), {"s", 0});
  EXPECT_EQ(s->info().type, ScalarType::Int16);
  expectBoxes<int16_t>(*s, ramp<int16_t>(d, -1500.5), 0, boxes);
  auto u = openVolume(py.file("big.nc"), {"u", 0});
  EXPECT_EQ(u->formatName(), "netcdf-4");  // contiguous, not compressed
  expectBoxes<uint16_t>(*u, ramp<uint16_t>(d, 2), 0, boxes);
  expectBoxes<double>(*openVolume(py.file("big.nc"), {"d", 0}), ramp<double>(d, 0.125), 0, boxes);
  auto m = openVolume(py.file("big.nc"), {"m", 0});
  EXPECT_EQ(m->info().type, ScalarType::Float32);
  expectBoxes<float>(*m, withNaN(ramp<float>(d, 1), {(3 * 30 + 4) * 40 + 5, 20 * 30 * 40 - 1}), 0,
                     boxes);

  const Vec3i dt{12, 10, 8};
  for (int t : {1, 2, 0}) {
    auto v = openVolume(py.file("time.nc"), {"", t});
    EXPECT_EQ(v->info().timeSteps, 3);
    EXPECT_EQ(v->timeValues(), (std::vector<double>{10, 20, 30}));
    expectBoxes<int32_t>(*v, ramp<int32_t>(dt, 1000.0 * t));
  }
}

// --- Bad input -----------------------------------------------------------------------------

TEST(NetcdfBad, RefusesFilesThatAreNotNetcdfOrAreCutShort) {
  TempDir dir;
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("missing.nc")); },
                                     {"missing.nc", "No such file"}));
  std::filesystem::create_directory(dir.file("folder.nc"));
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("folder.nc")); },
                                     {"folder.nc", "not a regular file"}));
  writeText(dir.file("text.nc"), "hello, this is text\n");
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("text.nc")); },
                                     {"text.nc", "not a netCDF file", "Unknown file format"}));
  writeText(dir.file("empty.nc"), "");
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("empty.nc")); },
                                     {"empty.nc", "not a netCDF file"}));

  // Classic files, cut in the header, in the last (fixed) variable and in the last record.
  const std::string whole = dir.file("whole.nc"), records = dir.file("records.nc");
  ASSERT_TRUE(ncgen("classic",
                    kSpatial + "variables:\n  float a(z, y, x) ;\n  float b(z, y, x) ;\ndata:\n" +
                        "  a = " + list(ramp<double>(kDims)) +
                        " ;\n  b = " + list(ramp<double>(kDims)) + " ;\n",
                    whole));
  ASSERT_TRUE(ncgen("64-bit offset",
                    "dimensions:\n  time = UNLIMITED ; z = 3 ; y = 4 ; x = 5 ;\n"
                    "variables:\n  float v(time, z, y, x) ;\n  short s(time) ;\ndata:\n  v = " +
                        list(ramp<double>(kDims)) + ", " + list(ramp<double>(kDims)) +
                        " ;\n  s = 1, 2 ;\n",
                    records));
  auto cutTo = [&](const std::string& from, int64_t keep, const std::string& to) {
    std::filesystem::copy_file(from, to);
    std::filesystem::resize_file(to, uintmax_t(keep));
  };
  const auto wholeSize = int64_t(std::filesystem::file_size(whole));
  cutTo(whole, 40, dir.file("header.nc"));
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("header.nc")); },
                                     {"header.nc", "damaged or cut short"}));
  cutTo(whole, wholeSize - 8, dir.file("data.nc"));
  EXPECT_TRUE(throwsWith<InputError>(
      [&] { openVolume(dir.file("data.nc")); },
      {"data.nc", std::to_string(wholeSize - 8) + " bytes", "'b' ends at byte", "cut short"}));
  EXPECT_TRUE(throwsWith<InputError>(
      [&] {
        openVolume(dir.file("data.nc"), {"a", 0});
      },
      {"cut short"}));  // whichever variable is read
  cutTo(records, int64_t(std::filesystem::file_size(records)) - 30, dir.file("record.nc"));
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("record.nc")); },
                                     {"record.nc", "'v' ends at byte", "cut short"}));
  EXPECT_NO_THROW(openVolume(records, {"", 1}));

  // netCDF-4: HDF5 notices the cut at open.
  const PythonFiles& py = pythonFiles();
  ASSERT_TRUE(py.error.empty()) << py.error;
  cutTo(py.file("big.nc"), int64_t(std::filesystem::file_size(py.file("big.nc"))) / 2,
        dir.file("nc4.nc"));
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("nc4.nc")); },
                                     {"nc4.nc", "NetCDF: HDF error", "damaged or cut short"}));

  // A damaged compressed chunk is found only when read: read() throws InputError.
  const std::string damaged = dir.file("chunk.nc");
  std::filesystem::copy_file(py.file("big.nc"), damaged);
  {
    std::ifstream in(py.file("chunk.txt"));
    int64_t offset = -1;
    in >> offset;
    ASSERT_GT(offset, 0);
    std::fstream out(damaged, std::ios::in | std::ios::out | std::ios::binary);
    out.seekp(offset);
    const std::string junk(64, '\xff');
    out.write(junk.data(), std::streamsize(junk.size()));
  }
  auto s = openVolume(damaged);
  EXPECT_TRUE(throwsWith<InputError>(
      [&] {
        readPart<float>(*s, {{0, 0, 0}, {2, 2, 2}});
      },
      {"chunk.nc", "fails on the values of its variable 'f'", "HDF error"}));
  EXPECT_TRUE(same(readPart<float>(*s, {{20, 10, 10}, {22, 12, 12}}),
                   cut(ramp<float>({40, 30, 20}, 1), {40, 30, 20}, {{20, 10, 10}, {22, 12, 12}})));

  EXPECT_TRUE(throwsWith<InputError>(
      [&] { openVolume(py.file("filter.nc")); },
      {"filter.nc", "variable 'v' pass through HDF5 filter 32123", "cannot decode"}));
  EXPECT_TRUE(
      throwsWith<InputError>([&] { openVolume(py.file("huge.nc")); }, {"huge.nc", "too large"}));
}

TEST(NetcdfBad, RefusesEmptyDimensionsBadCoordinatesAndBadAttributes) {
  TempDir dir;
  // One file holds a variable for each refusal, chosen with --var.
  const std::string path = dir.file("bad.nc");
  const std::string v = list(ramp<double>(kDims));
  ASSERT_TRUE(ncgen("classic",
                    "dimensions:\n  time = UNLIMITED ; z = 3 ; y = 4 ; x = 5 ; x1 = 5 ; y2 = 4 ; "
                    "z3 = 3 ;\n"
                    "variables:\n  float steps(time, z, y, x) ;\n  float empty(time, y, x) ;\n"
                    "  float scale(z, y, x) ; scale:scale_factor = 1.f, 2.f ;\n"
                    "  float offset(z, y, x) ; offset:add_offset = NaN ;\n"
                    "  float x1(x1) ;\n  float order(z, y, x1) ;\n"
                    "  int y2(y2) ;\n  float equal(z, y2, x) ;\n"
                    "  double z3(z3) ;\n  float notfinite(z3, y, x) ;\n"
                    "data:\n  x1 = 0, 2, 1, 3, 4 ;\n  y2 = 5, 6, 6, 7 ;\n  z3 = 0, NaN, 2 ;\n"
                    "  scale = " +
                        v + " ;\n  offset = " + v + " ;\n  order = " + v + " ;\n  equal = " + v +
                        " ;\n  notfinite = " + v + " ;\n",
                    path));
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"steps", {"time dimension 'time' has 0 steps"}},
      {"empty", {"dimension 'time' has length 0"}},
      {"scale", {"scale_factor must be one finite number"}},
      {"offset", {"add_offset must be one finite number"}},
      {"order", {"coordinate variable 'x1' is not monotonic", "x1[1] = 2, x1[2] = 1"}},
      {"equal", {"coordinate variable 'y2' is not monotonic", "y2[1] = 6, y2[2] = 6"}},
      {"notfinite", {"coordinate variable 'z3' holds a value that is not finite"}},
  };
  for (const auto& [var, needles] : cases) {
    std::vector<std::string> all = needles;
    all.push_back("bad.nc");
    EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(path, {var, 0}); }, all)) << var;
  }

  ASSERT_TRUE(ncgen("classic", kSpatial + "\n// global attributes:\n  :title = \"none\" ;\n",
                    dir.file("novars.nc")));
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("novars.nc")); },
                                     {"novars.nc", "has no variables."}));
  ASSERT_TRUE(ncgen("nc4", kSpatial + "group: g {\nvariables:\n  float v(z, y, x) ;\n}\n",
                    dir.file("group.nc")));
  EXPECT_TRUE(
      throwsWith<InputError>([&] { openVolume(dir.file("group.nc")); },
                             {"group.nc", "has no variables", "root group", "its 1 group)"}));
}

}  // namespace
}  // namespace br::test

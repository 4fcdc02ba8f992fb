// `brickray info` and valueRange: slab streaming, NaN handling, value scaling and the text.
#include <cmath>
#include <map>
#include <sstream>

#include "read/Info.h"
#include "read/TestUtil.h"

namespace br::test {
namespace {

// Parses `key: value` lines, failing the test on any other line.
std::map<std::string, std::string> parseInfo(const std::string& text) {
  std::map<std::string, std::string> kv;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    size_t colon = line.find(": ");
    EXPECT_NE(colon, std::string::npos) << "not key: value: " << line;
    if (colon == std::string::npos) continue;
    EXPECT_EQ(kv.count(line.substr(0, colon)), 0u) << "duplicate key: " << line;
    kv[line.substr(0, colon)] = line.substr(colon + 2);
  }
  return kv;
}

std::map<std::string, std::string> info(const std::string& input, const OpenOptions& o = {}) {
  std::ostringstream out;
  printInfo(input, o, out);
  return parseInfo(out.str());
}

// Wraps a source and records the boxes read through it.
class RecordingSource final : public VolumeSource {
 public:
  explicit RecordingSource(std::unique_ptr<VolumeSource> s) : s_(std::move(s)) {}
  const VolumeInfo& info() const override { return s_->info(); }
  void read(const Box3i& box, void* dst) override {
    boxes.push_back(box);
    s_->read(box, dst);
  }
  std::vector<Box3i> boxes;

 private:
  std::unique_ptr<VolumeSource> s_;
};

TEST(Info, ValueRangeStreamsZSlabsThatCoverTheVolumeOnce) {
  TempDir dir;
  const Vec3i d{6, 5, 7};
  auto values = ramp<int16_t>(d, -40);
  values[100] = -300;
  values[170] = 900;
  writeValues(dir.file("v_6x5x7_int16.raw"), values);
  for (int64_t slabBytes : {int64_t(1), int64_t(6 * 5 * 2 * 3), int64_t(1) << 30}) {
    RecordingSource s(openVolume(dir.file("v_6x5x7_int16.raw")));
    auto [lo, hi] = valueRange(s, slabBytes);
    EXPECT_EQ(lo, -300);
    EXPECT_EQ(hi, 900);
    int64_t z = 0;
    for (const Box3i& b : s.boxes) {
      EXPECT_EQ(b.lo, (Vec3i{0, 0, z}));
      EXPECT_EQ(b.hi.x, d.x);
      EXPECT_EQ(b.hi.y, d.y);
      EXPECT_LE(b.count() * 2, std::max<int64_t>(slabBytes, 6 * 5 * 2));
      z = b.hi.z;
    }
    EXPECT_EQ(z, d.z);
  }
  EXPECT_EQ(RecordingSource(openVolume(dir.file("v_6x5x7_int16.raw"))).boxes.size(), 0u);
}

TEST(Info, NaNIsIgnoredAndAllNaNIsReported) {
  TempDir dir;
  std::vector<float> v(8, std::nanf(""));
  writeValues(dir.file("n_2x2x2_float32.raw"), v);
  auto s = openVolume(dir.file("n_2x2x2_float32.raw"));
  auto [lo, hi] = valueRange(*s);
  EXPECT_TRUE(std::isnan(lo) && std::isnan(hi));
  EXPECT_EQ(info(dir.file("n_2x2x2_float32.raw"))["range"], "none (all values are NaN)");
  v[3] = -2.5f;
  v[6] = 4.0f;
  writeValues(dir.file("m_2x2x2_float64.raw"), std::vector<double>(v.begin(), v.end()));
  EXPECT_EQ(info(dir.file("m_2x2x2_float64.raw"))["range"], "-2.5 4");
}

TEST(Info, RangeIsOfPhysicalValuesAndScaleIsShown) {
  TempDir dir;
  // Byte values 0..255 mapped onto 10..-10: a negative scale that swaps the ends.
  std::vector<uint8_t> v = {0, 51, 102, 255, 7, 7, 7, 7};
  writeValues(dir.file("b.bin"), v);
  writeText(dir.file("b.bov"),
            "DATA_FILE: b.bin\nDATA_SIZE: 2 2 2\nDATA_FORMAT: BYTE\nVARIABLE_MIN: 10\n"
            "VARIABLE_MAX: -10\nTIME: 3\nVARIABLE: t\nCENTERING: zonal\nBRICK_SIZE: 4 4 4\n");
  auto kv = info(dir.file("b.bov"));
  EXPECT_EQ(kv["range"], "-10 10");
  EXPECT_EQ(kv["value scale"], "-0.07843137255");
  EXPECT_EQ(kv["value offset"], "10");
  EXPECT_EQ(kv["time"], "3");
  EXPECT_EQ(kv["variables"], "t");
  EXPECT_EQ(kv["centering"], "zonal");
  EXPECT_EQ(kv["domain"], "0 0 0 to 4 4 4");
  EXPECT_EQ(kv["format"], "bov");
}

TEST(Info, PrintsEveryKeyForABuiltin) {
  auto kv = info("builtin:marschner-lobb:5x5x9");
  EXPECT_EQ(kv["input"], "builtin:marschner-lobb:5x5x9");
  EXPECT_EQ(kv["format"], "builtin marschner-lobb");
  EXPECT_EQ(kv["dims"], "5x5x9");
  EXPECT_EQ(kv["values"], "225");
  EXPECT_EQ(kv["type"], "float32");
  EXPECT_EQ(kv["centering"], "nodal");
  EXPECT_EQ(kv["origin"], "-1 -1 -1");
  EXPECT_EQ(kv["spacing"], "0.5 0.5 0.25");
  EXPECT_EQ(kv["domain"], "-1 -1 -1 to 1 1 1");
  EXPECT_EQ(kv["variable"], "value");
  EXPECT_EQ(kv["time steps"], "1");
  EXPECT_EQ(kv.count("value scale"), 0u);  // identity is not printed
  EXPECT_EQ(kv.count("time"), 0u);
  double lo = 0, hi = 0;
  std::istringstream(kv["range"]) >> lo >> hi;
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 1.0);
  EXPECT_NEAR(hi, 1.0, 1e-6);  // (0,0,-1) reaches the maximum
}

TEST(Info, ErrorsPropagate) {
  std::ostringstream out;
  EXPECT_TRUE(throwsWith<InputError>([&] { printInfo("/no/such/file.bov", {}, out); },
                                     {"/no/such/file.bov"}));
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        printInfo("builtin:noise", {"density", 0}, out);
      },
      {"no variable 'density'", "value"}));
  EXPECT_EQ(out.str(), "");
}

}  // namespace
}  // namespace br::test

namespace br::test {
namespace {

// info lists every variable with its range and every time step's time: a netCDF file written
// by ncgen with two 4-D variables over two time steps.
TEST(Info, ListsEveryVariableRangeAndTheTimes) {
  TempDir dir;
  writeText(dir.file("t.cdl"),
            "netcdf t {\ndimensions:\n  time = UNLIMITED ;\n  z = 2 ;\n  y = 2 ;\n  x = 2 ;\n"
            "variables:\n  double time(time) ;\n  float a(time, z, y, x) ;\n"
            "  short b(time, z, y, x) ;\n    b:scale_factor = 0.5f ;\n  float c(z, y, x) ;\n"
            "data:\n  time = 10, 20 ;\n  a = 1, 2, 3, 4, 5, 6, 7, 8, 0, 0, 0, 0, 0, 0, 0, 9 ;\n"
            "  b = -4, 0, 0, 0, 0, 0, 0, 6, 0, 0, 0, 0, 0, 0, 0, 100 ;\n"
            "  c = 0, 1, 2, 3, 4, 5, 6, 7 ;\n}\n");
  const std::string nc = dir.file("t.nc");
  ASSERT_EQ(std::system(("ncgen -k classic -o '" + nc + "' '" + dir.file("t.cdl") + "'").c_str()),
            0)
      << "ncgen (Debian's netcdf-bin) writes this test's file";
  auto kv = info(nc);
  EXPECT_EQ(kv["variables"], "a b c");
  EXPECT_EQ(kv["time steps"], "2");
  EXPECT_EQ(kv["times"], "10 20");
  EXPECT_EQ(kv["time"], "10");
  EXPECT_EQ(kv["range"], "1 8");
  EXPECT_EQ(kv["range of a"], "1 8");
  EXPECT_EQ(kv["range of b"], "-2 3");  // stored -4..6 times the scale factor 0.5
  EXPECT_EQ(kv["range of c"], "0 7");
  kv = info(nc, {"b", 1});
  EXPECT_EQ(kv["variable"], "b");
  EXPECT_EQ(kv["time"], "20");
  EXPECT_EQ(kv["range of a"], "0 9");
  EXPECT_EQ(kv["range of b"], "0 50");
  // c has one time step: its line says why it was not read at step 1, and info still works.
  EXPECT_EQ(kv["range of c"].rfind("not read: ", 0), 0u) << kv["range of c"];
  EXPECT_NE(kv["range of c"].find("time step 1"), std::string::npos) << kv["range of c"];
}

}  // namespace
}  // namespace br::test

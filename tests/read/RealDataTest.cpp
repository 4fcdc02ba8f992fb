// The real volumes that the fixture data.prepare makes from Debian packages (tests/data/prepare.py
// lists them): their metadata must match what the packages document, and reads of sub-boxes
// must agree with whole reads and across formats of the same data. A missing volume fails.
#include <map>
#include <sstream>

#include "read/Info.h"
#include "read/TestUtil.h"

namespace br::test {
namespace {

std::string dataFile(const std::string& name) {
  return std::string(BRICKRAY_DATA_DIR) + "/" + name;
}

std::map<std::string, std::string> info(const std::string& input, const OpenOptions& o = {}) {
  std::ostringstream out;
  printInfo(input, o, out);
  std::map<std::string, std::string> kv;
  std::istringstream in(out.str());
  std::string line;
  while (std::getline(in, line))
    kv[line.substr(0, line.find(": "))] = line.substr(line.find(": ") + 2);
  return kv;
}

Vec3 triple(const std::string& s) {
  Vec3 v;
  std::istringstream(s) >> v.x >> v.y >> v.z;
  return v;
}

void expectSpacing(const std::string& text, Vec3 want, double tol) {
  Vec3 got = triple(text);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(got[a], want[a], tol) << text;
}

TEST(RealData, Ch2MatchesItsPackage) {
  auto kv = info(dataFile("ch2.nii.gz"));
  EXPECT_EQ(kv["dims"], "181x217x181");
  EXPECT_EQ(kv["type"], "uint8");
  EXPECT_EQ(kv["format"], "nifti-1 (gzip)");
  expectSpacing(kv["spacing"], {1, 1, 1}, 1e-9);
  EXPECT_EQ(kv["origin"], "-90 -125 -71");  // its sform is axis-aligned
  EXPECT_EQ(kv["time steps"], "1");
  EXPECT_EQ(kv["range"], "0 254");  // computed independently with Python's gzip module
}

TEST(RealData, Example4dMatchesItsPackageAndHasTwoTimeSteps) {
  auto kv = info(dataFile("example4d.nii.gz"));
  EXPECT_EQ(kv["dims"], "128x96x24");
  EXPECT_EQ(kv["type"], "int16");
  expectSpacing(kv["spacing"], {2, 2, 2.2}, 1e-5);
  EXPECT_EQ(kv["time steps"], "2");
  EXPECT_EQ(kv["origin"], "0 0 0");  // its transforms are rotated
  // Per-step maxima computed independently with Python: the steps really differ.
  EXPECT_EQ(kv["range"], "0 1162");
  auto second = info(dataFile("example4d.nii.gz"), {"", 1});
  EXPECT_EQ(second["range"], "0 1140");
  // The header records pixdim[4] = 2000 with xyzt_units saying seconds (nibabel documents a TR
  // of 2 s, so the units field is wrong); info reports what the header records.
  EXPECT_EQ(second["time"], "2000");
  EXPECT_THROW(info(dataFile("example4d.nii.gz"), {"", 2}), UsageError);
}

TEST(RealData, CraniumBovAndRawMatchTheProjectAndEachOther) {
  auto kv = info(dataFile("cranium_ct.bov"));
  EXPECT_EQ(kv["dims"], "256x256x108");
  EXPECT_EQ(kv["type"], "int16");
  EXPECT_EQ(kv["centering"], "zonal");
  expectSpacing(kv["spacing"], {0.957, 0.957, 1.5}, 1e-3);
  EXPECT_EQ(kv["variable"], "hu");
  // Hounsfield units; computed independently with numpy (the project's main.plist claims a
  // scalar_range up to 3033, which no voxel reaches).
  EXPECT_EQ(kv["range"], "-1024 2986");
  auto raw = info(dataFile("cranium_ct_256x256x108_int16.raw"));
  EXPECT_EQ(raw["dims"], "256x256x108");
  EXPECT_EQ(raw["type"], "int16");
  EXPECT_EQ(raw["range"], "-1024 2986");

  auto bov = openVolume(dataFile("cranium_ct.bov"));
  auto rawSource = openVolume(dataFile("cranium_ct_256x256x108_int16.raw"));
  const Box3i b{{37, 100, 50}, {201, 131, 60}};
  auto part = readPart<int16_t>(*bov, b);
  EXPECT_EQ(part, readPart<int16_t>(*rawSource, b));
  EXPECT_EQ(part, cut(readAll<int16_t>(*bov), bov->info().dims, b));
}

TEST(RealData, NachrMatchesItsGrid) {
  auto kv = info(dataFile("nachr_water_density_46x46x78_float32.raw"));
  EXPECT_EQ(kv["dims"], "46x46x78");
  EXPECT_EQ(kv["type"], "float32");
  expectSpacing(kv["spacing"], {1, 1, 1}, 1e-9);
}

TEST(RealData, GzipSubBoxesMatchTheWholeVolume) {
  auto s = openVolume(dataFile("ch2.nii.gz"));
  const auto whole = readAll<uint8_t>(*s);
  for (const Box3i& b : {Box3i{{90, 100, 90}, {120, 101, 140}}, Box3i{{0, 0, 0}, {181, 217, 1}},
                         Box3i{{10, 20, 30}, {11, 200, 31}}})
    EXPECT_EQ(readPart<uint8_t>(*s, b), cut(whole, s->info().dims, b));
}

}  // namespace
}  // namespace br::test

// VisIt BOV headers: spacing for each centering, defaults, big-endian data, byte offsets,
// data files beside the header, and every header that must be refused.
#include <cstdio>

#include "read/TestUtil.h"

namespace br::test {
namespace {

// Writes `data.bin` and `h.bov` (the given header text) into dir and returns the header path.
template <typename T>
std::string writeBov(const TempDir& dir, const std::string& header, const std::vector<T>& values,
                     bool bigEndian = false, size_t prefix = 0) {
  std::vector<unsigned char> bytes(prefix, 0xAB);
  for (const T& v : values) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (bigEndian) std::reverse(b, b + sizeof(T));
    bytes.insert(bytes.end(), b, b + sizeof(T));
  }
  writeBytes(dir.file("data.bin"), bytes.data(), bytes.size());
  writeText(dir.file("h.bov"), header);
  return dir.file("h.bov");
}

const Vec3i kDims{5, 4, 3};

TEST(Bov, ZonalSpacingIsBrickSizeOverDims) {
  TempDir dir;
  const auto values = ramp<int16_t>(kDims, -50);
  auto path = writeBov(dir,
                       "# a comment\n\nTIME: 2.5\nDATA_FILE: data.bin\nDATA_SIZE: 5 4 3\n"
                       "DATA_FORMAT: SHORT\nVARIABLE: density\nDATA_ENDIAN: LITTLE\n"
                       "CENTERING: zonal\nBRICK_ORIGIN: 1 -2 3.5\nBRICK_SIZE: 10 2 6\n",
                       values);
  auto s = openVolume(path);
  const VolumeInfo& info = s->info();
  EXPECT_EQ(info.dims, kDims);
  EXPECT_EQ(info.type, ScalarType::Int16);
  EXPECT_EQ(info.centering, Centering::Zonal);
  EXPECT_DOUBLE_EQ(info.spacing.x, 2.0);
  EXPECT_DOUBLE_EQ(info.spacing.y, 0.5);
  EXPECT_DOUBLE_EQ(info.spacing.z, 2.0);
  EXPECT_DOUBLE_EQ(info.origin.y, -2.0);
  EXPECT_DOUBLE_EQ(info.domain().hi.x, 11.0);  // origin + BRICK_SIZE
  EXPECT_DOUBLE_EQ(info.domain().hi.z, 9.5);
  EXPECT_EQ(info.variable, "density");
  EXPECT_EQ(info.variables, std::vector<std::string>{"density"});
  EXPECT_EQ(s->timeValues(), std::vector<double>{2.5});
  EXPECT_EQ(s->formatName(), "bov");
  EXPECT_EQ(readAll<int16_t>(*s), values);
  for (const Box3i& b : awkwardBoxes(kDims))
    EXPECT_EQ(readPart<int16_t>(*s, b), cut(values, kDims, b));
  EXPECT_NO_THROW(openVolume(path, {"density", 0}));
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(path, {"pressure", 0});
      },
      {"no variable 'pressure'", "density"}));
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(path, {"", 1});
      },
      {"1 time step", "time step 1"}));
}

TEST(Bov, NodalSpacingIsBrickSizeOverDimsMinusOne) {
  TempDir dir;
  auto path = writeBov(dir,
                       "DATA_FILE: data.bin\nDATA_SIZE: 5 4 3\nDATA_FORMAT: FLOAT\n"
                       "CENTERING: NODAL\nBRICK_SIZE: 8 3 1\n",
                       ramp<float>(kDims));
  auto s = openVolume(path);
  EXPECT_EQ(s->info().centering, Centering::Nodal);
  EXPECT_DOUBLE_EQ(s->info().spacing.x, 2.0);
  EXPECT_DOUBLE_EQ(s->info().spacing.y, 1.0);
  EXPECT_DOUBLE_EQ(s->info().spacing.z, 0.5);
  EXPECT_DOUBLE_EQ(s->info().domain().hi.x, 8.0);
}

TEST(Bov, DefaultsFollowVisIt) {
  // No CENTERING, BRICK_ORIGIN, BRICK_SIZE, VARIABLE or DATA_ENDIAN: VisIt's avtBOVFileFormat
  // makes that nodal, at the origin, spanning a unit brick, variable "var", native order.
  TempDir dir;
  auto path = writeBov(dir, "DATA_FILE: data.bin\nDATA_SIZE: 5 4 3\nDATA_FORMAT: BYTE\n",
                       ramp<uint8_t>(kDims));
  auto s = openVolume(path);
  EXPECT_EQ(s->info().centering, Centering::Nodal);
  EXPECT_DOUBLE_EQ(s->info().spacing.x, 0.25);
  EXPECT_DOUBLE_EQ(s->info().spacing.z, 0.5);
  EXPECT_DOUBLE_EQ(s->info().origin.x, 0.0);
  EXPECT_EQ(s->info().variable, "var");
  EXPECT_TRUE(s->timeValues().empty());
  EXPECT_EQ(readAll<uint8_t>(*s), ramp<uint8_t>(kDims));
}

template <typename T>
void bigEndianRoundTrip(const std::string& format) {
  TempDir dir;
  const auto values = ramp<T>(kDims, std::is_signed_v<T> ? -20.25 : 3.0);
  auto path = writeBov(
      dir, "DATA_FILE: data.bin\nDATA_SIZE: 5 4 3\nDATA_FORMAT: " + format + "\nDATA_ENDIAN: BIG\n",
      values, true);
  auto s = openVolume(path);
  EXPECT_EQ(readAll<T>(*s), values) << format;
  for (const Box3i& b : awkwardBoxes(kDims))
    EXPECT_EQ(readPart<T>(*s, b), cut(values, kDims, b)) << format;
}

TEST(Bov, BigEndianDataIsSwappedOnRead) {
  bigEndianRoundTrip<int16_t>("SHORT");
  bigEndianRoundTrip<int32_t>("INT");
  bigEndianRoundTrip<float>("FLOAT");
  bigEndianRoundTrip<double>("DOUBLE");
  bigEndianRoundTrip<uint16_t>("UINT16");
  bigEndianRoundTrip<uint32_t>("uint32");
  bigEndianRoundTrip<int8_t>("INT8");
}

TEST(Bov, ByteOffsetSkipsAPrefix) {
  TempDir dir;
  const auto values = ramp<double>(kDims);
  auto path =
      writeBov(dir, "DATA_FILE: data.bin\nDATA_SIZE: 5 4 3\nDATA_FORMAT: DOUBLE\nBYTE_OFFSET: 4\n",
               values, false, 4);
  auto s = openVolume(path);
  EXPECT_EQ(readAll<double>(*s), values);
  EXPECT_EQ(readPart<double>(*s, {{1, 1, 1}, {3, 2, 3}}),
            cut(values, kDims, {{1, 1, 1}, {3, 2, 3}}));
}

TEST(Bov, DataFileIsFoundBesideTheHeaderOrByAbsolutePath) {
  TempDir dir;
  std::filesystem::create_directory(dir.file("sub"));
  writeValues(dir.file("sub/v.bin"), ramp<uint8_t>(kDims));
  writeText(dir.file("sub/rel.bov"), "DATA_FILE: v.bin\nDATA_SIZE: 5 4 3\nDATA_FORMAT: BYTE\n");
  writeText(dir.file("abs.bov"),
            "DATA_FILE: " + dir.file("sub/v.bin") + "\nDATA_SIZE: 5 4 3\nDATA_FORMAT: BYTE\n");
  EXPECT_EQ(readAll<uint8_t>(*openVolume(dir.file("sub/rel.bov"))), ramp<uint8_t>(kDims));
  EXPECT_EQ(readAll<uint8_t>(*openVolume(dir.file("abs.bov"))), ramp<uint8_t>(kDims));
}

TEST(Bov, ByteDataWithAVariableRangeIsScaledAsVisItDoes) {
  TempDir dir;
  auto path = writeBov(dir,
                       "DATA_FILE: data.bin\nDATA_SIZE: 5 4 3\nDATA_FORMAT: BYTE\n"
                       "VARIABLE_MIN: -1\nVARIABLE_MAX: 4.1\n",
                       ramp<uint8_t>(kDims));
  auto s = openVolume(path);
  EXPECT_EQ(s->info().type, ScalarType::UInt8);  // stored type is kept
  EXPECT_DOUBLE_EQ(s->info().valueScale, 5.1 / 255.0);
  EXPECT_DOUBLE_EQ(s->info().valueOffset, -1.0);
}

TEST(Bov, RefusesWhatItDoesNotSupportOrCannotUse) {
  const std::string ok = "DATA_FILE: data.bin\nDATA_SIZE: 5 4 3\nDATA_FORMAT: FLOAT\n";
  struct Bad {
    std::string header;
    std::vector<std::string> needles;
  };
  const std::vector<Bad> cases = {
      {ok + "DATA_COMPONENTS: 3\n", {"DATA_COMPONENTS is 3", "one scalar"}},
      {ok + "DATA_COMPONENTS: COMPLEX\n", {"DATA_COMPONENTS is COMPLEX"}},
      {ok + "DATA_BRICKLETS: 2 2 3\n", {"DATA_BRICKLETS is '2 2 3'", "divide", "5x4x3"}},
      {ok + "DATA_BRICKLETS: 5 2\n", {"DATA_BRICKLETS is '5 2'"}},
      {ok + "DATA_BRICKLETS: 5 2 3\n", {"pattern with one integer conversion"}},
      {"DATA_FILE: b%d_%d.bin\nDATA_SIZE: 5 4 3\nDATA_FORMAT: FLOAT\nDATA_BRICKLETS: 5 2 3\n",
       {"pattern with one integer conversion"}},
      {"DATA_FILE: b%s.bin\nDATA_SIZE: 5 4 3\nDATA_FORMAT: FLOAT\nDATA_BRICKLETS: 5 2 3\n",
       {"pattern with one integer conversion"}},
      {"DATA_FILE: b%d.bin\nDATA_SIZE: 5 4 3\nDATA_FORMAT: FLOAT\nDATA_BRICKLETS: 5 2 3\n",
       {"bricklet file", "b0.bin", "No such file"}},
      {ok + "DIVIDE_BRICK: maybe\n", {"DIVIDE_BRICK is 'maybe'"}},
      {"DATA_FILE: data.bin\nDATA_SIZE: 5 4 3\nDATA_FORMAT: COMPLEX\n",
       {"DATA_FORMAT 'COMPLEX'", "BYTE"}},
      {"DATA_FILE: data.bin\nDATA_SIZE: 5 4 3\n", {"no DATA_FORMAT"}},
      {"DATA_SIZE: 5 4 3\nDATA_FORMAT: FLOAT\n", {"no DATA_FILE"}},
      {"DATA_FILE:\nDATA_SIZE: 5 4 3\nDATA_FORMAT: FLOAT\n", {"no DATA_FILE"}},
      {"DATA_FILE: data.bin\nDATA_FORMAT: FLOAT\n", {"no DATA_SIZE"}},
      {"DATA_FILE: data.bin\nDATA_SIZE: 5 4\nDATA_FORMAT: FLOAT\n",
       {"DATA_SIZE is '5 4'", "three positive"}},
      {"DATA_FILE: data.bin\nDATA_SIZE: 5 0 3\nDATA_FORMAT: FLOAT\n", {"DATA_SIZE is '5 0 3'"}},
      {"DATA_FILE: data.bin\nDATA_SIZE: 5 four 3\nDATA_FORMAT: FLOAT\n",
       {"DATA_SIZE is '5 four 3'"}},
      {ok + "DATA_ENDIAN: MIDDLE\n", {"DATA_ENDIAN is 'MIDDLE'"}},
      {ok + "CENTERING: edge\n", {"CENTERING is 'edge'"}},
      {ok + "BRICK_SIZE: 1 0 1\n", {"BRICK_SIZE is '1 0 1'", "positive"}},
      {ok + "BRICK_ORIGIN: 0 0\n", {"BRICK_ORIGIN is '0 0'"}},
      {ok + "BYTE_OFFSET: -4\n", {"BYTE_OFFSET is '-4'"}},
      {ok + "TIME: soon\n", {"TIME is 'soon'"}},
      {ok + "DATA_SIZE: 5 4 3\n", {"DATA_SIZE twice"}},
      {ok + "just words\n", {"line 4", "KEY: value"}},
      {ok + "BYTE_OFFSET: 1\n", {"has 240 bytes", "BYTE_OFFSET 1", "need 241"}},
      {"DATA_FILE: data.bin\nDATA_SIZE: 5 4 4\nDATA_FORMAT: FLOAT\n",
       {"has 240 bytes", "need 320"}},
      {"DATA_FILE: data.bin\nDATA_SIZE: 4000000000 4000000000 4000000000\nDATA_FORMAT: FLOAT\n",
       {"too large"}},
      {"DATA_FILE: missing.bin\nDATA_SIZE: 5 4 3\nDATA_FORMAT: FLOAT\n",
       {"missing.bin", "No such file"}},
  };
  for (const Bad& b : cases) {
    TempDir dir;
    auto path = writeBov(dir, b.header, ramp<float>(kDims));
    auto needles = b.needles;
    needles.push_back("h.bov");
    EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(path); }, needles)) << b.header;
  }
}

// VisIt's bricklets: bricklet b (x fastest) in the file the DATA_FILE pattern names for b.
TEST(Bov, BrickletFilesAssembleIntoOneVolume) {
  TempDir dir;
  const Vec3i dims{6, 4, 6};  // bricklets of 3x2x2
  const auto whole = ramp<uint16_t>(dims, 3);
  int index = 0;
  for (int64_t bz = 0; bz < 3; ++bz)
    for (int64_t by = 0; by < 2; ++by)
      for (int64_t bx = 0; bx < 2; ++bx, ++index) {
        const Box3i b{{bx * 3, by * 2, bz * 2}, {bx * 3 + 3, by * 2 + 2, bz * 2 + 2}};
        auto part = cut(whole, dims, b);
        std::vector<unsigned char> bytes(4, 0);  // BYTE_OFFSET 4 in every file
        for (uint16_t v : part) bytes.push_back(uint8_t(v >> 8)), bytes.push_back(uint8_t(v));
        char name[32];
        std::snprintf(name, sizeof name, "part%03d.dat", index);
        writeBytes(dir.file(name), bytes.data(), bytes.size());
      }
  writeText(dir.file("b.bov"),
            "DATA_FILE: part%03d.dat\nDATA_SIZE: 6 4 6\nDATA_FORMAT: USHORT\n"
            "DATA_BRICKLETS: 3 2 2\nDATA_ENDIAN: BIG\nBYTE_OFFSET: 4\nTIME: 1.5\n");
  auto s = openVolume(dir.file("b.bov"));
  EXPECT_EQ(s->info().dims, dims);
  EXPECT_EQ(s->formatName(), "bov (bricklets)");
  EXPECT_EQ(readAll<uint16_t>(*s), whole);
  for (const Box3i& b : awkwardBoxes(dims))
    EXPECT_EQ(readPart<uint16_t>(*s, b), cut(whole, dims, b));
  // A box across every bricklet boundary, read with the slab reader as ranks do.
  const Box3i across{{2, 1, 1}, {5, 4, 5}};
  std::vector<uint16_t> got(size_t(across.count()));
  s->readBoxes({{across, got.data()}}, IoContext{});
  EXPECT_EQ(got, cut(whole, dims, across));

  // A short bricklet file is refused at open, naming it.
  writeBytes(dir.file("part005.dat"), "xx", 2);
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("b.bov")); },
                                     {"part005.dat", "has 2 bytes", "need 28"}));
}

// DIVIDE_BRICK: the bricklets only told VisIt how to split one file; the data is one array.
TEST(Bov, DivideBrickKeepsOneDataFile) {
  TempDir dir;
  const auto values = ramp<float>(kDims);
  auto path = writeBov(dir,
                       "DATA_FILE: data.bin\nDATA_SIZE: 5 4 3\nDATA_FORMAT: FLOAT\n"
                       "DATA_BRICKLETS: 5 2 1\nDIVIDE_BRICK: true\n",
                       values);
  auto s = openVolume(path);
  EXPECT_EQ(s->formatName(), "bov");
  EXPECT_EQ(readAll<float>(*s), values);
}

TEST(Bov, MissingHeaderIsAClearError) {
  TempDir dir;
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("none.bov")); },
                                     {"Cannot open", "none.bov", "No such file"}));
}

}  // namespace
}  // namespace br::test

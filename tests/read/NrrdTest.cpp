// NRRD files written by teem's own tool `unu` (Debian: teem-apps, installed as teem-unu):
// every type in both byte orders, raw and gzip, attached and detached, 4-D joins, LIST and
// numbered data files, skips and orientation; plus hand-written headers for what unu does not
// write, and every header the reader must refuse.
#include <stdio.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <iterator>

#include "read/ByteFile.h"
#include "read/TestUtil.h"

namespace br::test {
namespace {

const Vec3i kDims{5, 4, 3};

// The unu command: upstream name first, then Debian's.
const std::string& unuCommand() {
  static const std::string name = [] {
    for (std::string n : {"unu", "teem-unu"})
      if (std::system(("command -v " + n + " >/dev/null 2>&1").c_str()) == 0) return n;
    return std::string();
  }();
  return name;
}

// Runs `unu COMMAND` for each command in `dir` (so that detached headers name their data files
// relatively), in one shell.
::testing::AssertionResult unu(const TempDir& dir, const std::vector<std::string>& commands) {
  if (unuCommand().empty())
    return ::testing::AssertionFailure()
           << "teem's unu is not installed (apt-get install teem-apps); the NRRD tests write "
              "their files with it";
  std::string cmd = "cd '" + dir.file("") + "'";
  for (const std::string& c : commands) cmd += " && " + unuCommand() + " " + c + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return ::testing::AssertionFailure() << "cannot run " << cmd;
  std::string out;
  char buf[256];
  while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  if (pclose(p) != 0) return ::testing::AssertionFailure() << cmd << " failed: " << out;
  return ::testing::AssertionSuccess();
}
::testing::AssertionResult unu(const TempDir& dir, const std::string& command) {
  return unu(dir, std::vector<std::string>{command});
}

const char* hostEndian() {
  return hostIsLittleEndian() ? "little" : "big";
}

template <typename T>
std::vector<unsigned char> bytesOf(const std::vector<T>& v, bool swap = false) {
  std::vector<unsigned char> b(v.size() * sizeof(T));
  std::memcpy(b.data(), v.data(), b.size());
  if (swap)
    for (size_t i = 0; i < b.size(); i += sizeof(T)) std::reverse(&b[i], &b[i] + sizeof(T));
  return b;
}

void writeGzip(const std::string& path, const std::vector<unsigned char>& bytes,
               const std::string& prefix = "") {
  writeText(path, prefix);
  gzFile gz = gzopen(path.c_str(), "ab");
  ASSERT_NE(gz, nullptr);
  ASSERT_EQ(gzwrite(gz, bytes.data(), unsigned(bytes.size())), int(bytes.size()));
  gzclose(gz);
}

template <typename T>
void expectValues(const std::string& path, const std::vector<T>& values, const Vec3i& dims,
                  int step = 0) {
  auto s = openVolume(path, {"", step});
  EXPECT_EQ(s->info().dims, dims) << path;
  EXPECT_EQ(readAll<T>(*s), values) << path;
  for (const Box3i& b : awkwardBoxes(dims)) EXPECT_EQ(readPart<T>(*s, b), cut(values, dims, b));
}

template <typename T>
void roundTrip(const char* unuType, ScalarType type) {
  TempDir dir;
  const auto values = ramp<T>(kDims, std::is_signed_v<T> ? -30.5 : 2.0);
  writeValues(dir.file("in.raw"), values);
  // Each encoding in each byte order, and each encoding attached and detached.
  const std::vector<std::string> names = {"raw-little.nrrd", "raw-big.nhdr", "gzip-little.nhdr",
                                          "gzip-big.nrrd"};
  std::vector<std::string> commands = {std::string("make -i in.raw -t ") + unuType +
                                       " -s 5 4 3 -en " + hostEndian() + " -o base.nrrd"};
  for (const std::string& name : names) {
    const size_t dash = name.find('-'), dot = name.find('.');
    commands.push_back("save -f nrrd -e " + name.substr(0, dash) + " -en " +
                       name.substr(dash + 1, dot - dash - 1) + " -i base.nrrd -o " + name);
  }
  ASSERT_TRUE(unu(dir, commands));
  for (const std::string& name : names) {
    const std::string encoding = name.substr(0, name.find('-'));
    auto s = openVolume(dir.file(name));
    EXPECT_EQ(s->info().type, type) << name;
    EXPECT_EQ(s->info().centering, Centering::Nodal);  // no centers: nodal
    EXPECT_EQ(s->info().timeSteps, 1);
    EXPECT_EQ(s->info().variables, std::vector<std::string>{"value"});
    EXPECT_EQ(s->formatName(), encoding == "raw" ? "nrrd" : "nrrd (gzip)");
    EXPECT_TRUE(s->timeValues().empty());
    expectValues(dir.file(name), values, kDims);
  }
}

TEST(NrrdUnu, RoundTripsEveryTypeInBothByteOrdersRawAndGzipAttachedAndDetached) {
  roundTrip<uint8_t>("uint8", ScalarType::UInt8);
  roundTrip<int8_t>("int8", ScalarType::Int8);
  roundTrip<uint16_t>("uint16", ScalarType::UInt16);
  roundTrip<int16_t>("int16", ScalarType::Int16);
  roundTrip<uint32_t>("uint32", ScalarType::UInt32);
  roundTrip<int32_t>("int32", ScalarType::Int32);
  roundTrip<float>("float", ScalarType::Float32);
  roundTrip<double>("double", ScalarType::Float64);
}

TEST(NrrdUnu, GzipBoxesReadInAnyOrder) {
  // Backward reads rewind the stream, which starts after the attached header.
  TempDir dir;
  const Vec3i d{40, 30, 20};
  const auto values = ramp<float>(d);
  writeValues(dir.file("in.raw"), values);
  ASSERT_TRUE(unu(dir, {std::string("make -i in.raw -t float -s 40 30 20 -en ") + hostEndian() +
                            " -o base.nrrd",
                        "save -f nrrd -e gzip -en big -i base.nrrd -o v.nrrd"}));
  auto s = openVolume(dir.file("v.nrrd"));
  for (const Box3i& b : {Box3i{{30, 20, 15}, {40, 30, 20}}, Box3i{{0, 0, 0}, {5, 5, 5}},
                         Box3i{{10, 3, 7}, {31, 4, 19}}, Box3i{{0, 0, 19}, {40, 30, 20}},
                         Box3i{{0, 10, 2}, {40, 12, 3}}})
    EXPECT_EQ(readPart<float>(*s, b), cut(values, d, b));
}

TEST(NrrdUnu, SpacingsAxisMinsAndCentersPlaceTheGrid) {
  TempDir dir;
  writeValues(dir.file("in.raw"), ramp<float>(kDims));
  const std::string make = std::string("make -i in.raw -t float -s 5 4 3 -en ") + hostEndian();
  auto info = [&](const std::string& name) { return openVolume(dir.file(name))->info(); };

  // Spacings win over axis mins and maxs; a cell axis min is the corner of the domain.
  ASSERT_TRUE(unu(dir, {make + " -sp 0.5 1 2 -cn cell cell cell -o a.nrrd",
                        "axinfo -i a.nrrd -a 0 -mm -1 1 -o b.nrrd"}));
  VolumeInfo b = info("b.nrrd");
  EXPECT_EQ(b.centering, Centering::Zonal);
  EXPECT_DOUBLE_EQ(b.spacing.x, 0.5);
  EXPECT_DOUBLE_EQ(b.spacing.z, 2.0);
  EXPECT_DOUBLE_EQ(b.origin.x, -1.0);
  EXPECT_DOUBLE_EQ(b.origin.y, 0.0);

  // Without spacings: (max - min) / (n - 1) for nodes (also when centering is unknown), / n for
  // cells; axes without any of it get spacing 1 at 0.
  ASSERT_TRUE(unu(dir, {make + " -o c.nrrd", "axinfo -i c.nrrd -a 0 -mm -1 1 -o node.nrrd",
                        "axinfo -i c.nrrd -a 0 -mm -1 1 -c cell -o cell.nrrd"}));
  VolumeInfo node = info("node.nrrd"), cell = info("cell.nrrd");
  EXPECT_EQ(node.centering, Centering::Nodal);
  EXPECT_DOUBLE_EQ(node.spacing.x, 0.5);
  EXPECT_DOUBLE_EQ(node.origin.x, -1.0);
  EXPECT_DOUBLE_EQ(node.spacing.y, 1.0);
  EXPECT_EQ(cell.centering, Centering::Zonal);  // ??? on the other axes follows the known one
  EXPECT_DOUBLE_EQ(cell.spacing.x, 0.4);
  EXPECT_DOUBLE_EQ(cell.origin.x, -1.0);
  EXPECT_DOUBLE_EQ(cell.domain().hi.x, 1.0);

  // Space directions and origin: the origin is the centre of the first sample.
  const std::string space = " -spc LPS -orig '(1,2,3)' -dirs '(0.5,0,0) (0,1,0) (0,0,2)'";
  ASSERT_TRUE(
      unu(dir, {make + space + " -o s.nhdr", make + space + " -cn cell cell cell -o z.nhdr"}));
  VolumeInfo s = info("s.nhdr"), z = info("z.nhdr");
  EXPECT_EQ(s.centering, Centering::Nodal);
  EXPECT_DOUBLE_EQ(s.spacing.x, 0.5);
  EXPECT_DOUBLE_EQ(s.spacing.z, 2.0);
  EXPECT_DOUBLE_EQ(s.origin.x, 1.0);
  EXPECT_DOUBLE_EQ(s.origin.z, 3.0);
  EXPECT_EQ(z.centering, Centering::Zonal);
  EXPECT_DOUBLE_EQ(z.origin.x, 0.75);
  EXPECT_DOUBLE_EQ(z.origin.y, 1.5);
  EXPECT_DOUBLE_EQ(z.origin.z, 2.0);

  // A flipped axis: index order, spacing |d|, origin 0 (as for NIfTI).
  ASSERT_TRUE(
      unu(dir, make + " -spc RAS -orig '(1,2,3)' -dirs '(-0.5,0,0) (0,1,0) (0,0,2)' -o f.nhdr"));
  VolumeInfo f = info("f.nhdr");
  EXPECT_DOUBLE_EQ(f.spacing.x, 0.5);
  EXPECT_DOUBLE_EQ(f.origin.y, 0.0);
  expectValues(dir.file("f.nhdr"), ramp<float>(kDims), kDims);
}

TEST(NrrdUnu, FourDimensionalJoinsReadTheChosenTimeStep) {
  TempDir dir;
  std::string inputs;
  std::vector<std::string> commands;
  for (int t = 0; t < 3; ++t) {
    const std::string raw = "s" + std::to_string(t) + ".raw",
                      nrrd = "s" + std::to_string(t) + ".nrrd";
    writeValues(dir.file(raw), ramp<int16_t>(kDims, 1000.0 * t));
    commands.push_back("make -i " + raw + " -t short -s 5 4 3 -sp 0.5 1 2 -en " + hostEndian() +
                       " -o " + nrrd);
    inputs += " " + nrrd;
  }
  commands.push_back("join -i" + inputs + " -a 3 -incr -sp 0.25 -o t.nrrd");
  commands.push_back("save -f nrrd -e gzip -en big -i t.nrrd -o tz.nhdr");
  commands.push_back("join -i" + inputs + " -a 3 -incr -mm 10 20 -o tm0.nrrd");
  commands.push_back("axinfo -i tm0.nrrd -a 3 -k time -o tm.nrrd");
  ASSERT_TRUE(unu(dir, commands));
  for (std::string name : {"t.nrrd", "tz.nhdr", "tm.nrrd"}) {
    for (int t : {2, 0, 1}) {
      auto s = openVolume(dir.file(name), {"", t});
      EXPECT_EQ(s->info().timeSteps, 3);
      EXPECT_EQ(s->info().timeStep, t);
      EXPECT_DOUBLE_EQ(s->info().spacing.z, 2.0);
      EXPECT_EQ(s->timeValues(), name == "tm.nrrd" ? (std::vector<double>{10, 15, 20})
                                                   : (std::vector<double>{0, 0.25, 0.5}));
      expectValues(dir.file(name), ramp<int16_t>(kDims, 1000.0 * t), kDims, t);
    }
    EXPECT_TRUE(throwsWith<UsageError>(
        [&] {
          openVolume(dir.file(name), {"", 3});
        },
        {"3 time steps (0 to 2)", "time step 3"}));
  }
  // 4-D space: the time axis' direction and origin give the times.
  ASSERT_TRUE(unu(dir, std::string("make -h -i all.raw -t short -s 5 4 3 3 -en ") + hostEndian() +
                           " -spc RAST -orig '(1,2,3,10)' -dirs '(1,0,0,0) (0,1,0,0) (0,0,1,0) "
                           "(0,0,0,2.5)' -o space.nhdr"));
  std::vector<int16_t> all;
  for (int t = 0; t < 3; ++t) {
    auto step = ramp<int16_t>(kDims, 1000.0 * t);
    all.insert(all.end(), step.begin(), step.end());
  }
  writeValues(dir.file("all.raw"), all);
  auto s = openVolume(dir.file("space.nhdr"), {"", 1});
  EXPECT_EQ(s->timeValues(), (std::vector<double>{10, 12.5, 15}));
  EXPECT_DOUBLE_EQ(s->info().origin.z, 3.0);
  EXPECT_EQ(readAll<int16_t>(*s), ramp<int16_t>(kDims, 1000.0));
}

TEST(NrrdUnu, DetachedListsAndNumberedDataFiles) {
  TempDir dir;
  const std::string en = std::string(" -en ") + hostEndian();
  std::vector<int16_t> steps[3];
  for (int t = 0; t < 3; ++t) {
    steps[t] = ramp<int16_t>(kDims, 1000.0 * t);
    writeValues(dir.file("s" + std::to_string(t) + ".raw"), steps[t]);
    writeGzip(dir.file("g" + std::to_string(t) + ".raw.gz"), bytesOf(steps[t]));
  }
  // One time step per file: LIST, a numbered series, and pieces of the full dimension.
  ASSERT_TRUE(
      unu(dir, {"make -h -i s0.raw s1.raw s2.raw -t short -s 5 4 3 3 -k space space "
                "space time" +
                    en + " -o list.nhdr",
                "make -h -i s%d.raw 0 2 1 -t short -s 5 4 3 3" + en + " -o fmt.nhdr",
                "make -h -i s%d.raw 0 2 1 -fd 4 -t short -s 5 4 3 3" + en + " -o fd4.nhdr",
                "make -h -i g%d.raw.gz 0 2 1 -e gzip -t short -s 5 4 3 3" + en + " -o gz.nhdr"}));
  for (std::string name : {"list.nhdr", "fmt.nhdr", "fd4.nhdr", "gz.nhdr"})
    for (int t : {1, 2, 0}) expectValues(dir.file(name), steps[t], kDims, t);

  // One x-y slice per file (a 3-D series): boxes span several files.
  const Vec3i d{5, 4, 12};
  const auto values = ramp<float>(d);
  for (int z = 0; z < 12; ++z) {
    char name[32];
    std::snprintf(name, sizeof name, "z%03d.raw", 2 * z + 1);
    writeValues(dir.file(name),
                std::vector<float>(values.begin() + 20 * z, values.begin() + 20 * (z + 1)));
  }
  ASSERT_TRUE(unu(dir, "make -h -i z%03d.raw 1 23 2 -t float -s 5 4 12" + en + " -o z.nhdr"));
  expectValues(dir.file("z.nhdr"), values, d);
}

TEST(NrrdUnu, LineAndByteSkipsFindTheValues) {
  TempDir dir;
  const auto values = ramp<int16_t>(kDims, -100);
  const auto big = bytesOf(values, hostIsLittleEndian());  // big-endian bytes
  auto withPrefix = [&](const std::string& prefix, const std::vector<unsigned char>& data,
                        const std::string& suffix = "") {
    return prefix + std::string(data.begin(), data.end()) + suffix;
  };
  const std::string make = "make -h -t short -s 5 4 3 -en big";
  struct Case {
    std::string file, contents, options;
  } cases[] = {
      {"b.bin", withPrefix(std::string(17, '\x7f'), big), "-bs 17"},
      {"l.bin", withPrefix("line one\nline two\r\n", big), "-ls 2"},
      {"lb.bin", withPrefix("text\n\x01\x02\x03", big), "-ls 1 -bs 3"},
      {"e.bin", withPrefix(std::string(100, '\n'), big), "-bs -1"},
      {"le.bin", withPrefix("a\nb\n" + std::string(9, 'x'), big), "-ls 2 -bs -1"},
  };
  std::vector<std::string> commands;
  for (const Case& c : cases) {
    writeText(dir.file(c.file), c.contents);
    commands.push_back(make + " -i " + c.file + " " + c.options + " -o " + c.file + ".nhdr");
  }
  ASSERT_TRUE(unu(dir, commands));
  for (const Case& c : cases) expectValues(dir.file(c.file + ".nhdr"), values, kDims);
  // gzip: lines are skipped before the stream, bytes inside it.
  std::vector<unsigned char> gzBytes(10 + big.size(), 0xEE);
  std::copy(big.begin(), big.end(), gzBytes.begin() + 10);
  writeGzip(dir.file("g.gz"), gzBytes, "skip me\n");
  ASSERT_TRUE(unu(dir, make + " -e gzip -i g.gz -ls 1 -bs 10 -o g.nhdr"));
  expectValues(dir.file("g.nhdr"), values, kDims);

  // Attached data after hand-written skips; byte skip -N-1 leaves N bytes after the values.
  writeText(dir.file("a.nrrd"), withPrefix("NRRD0004\ntype: short\ndimension: 3\nsizes: 5 4 3\n"
                                           "endian: big\nencoding: raw\nline skip: 1\n"
                                           "byte skip: 6\n\nskipped line\n123456",
                                           big));
  expectValues(dir.file("a.nrrd"), values, kDims);
  writeText(dir.file("t.bin"), withPrefix("", big, "1234"));
  writeText(dir.file("t.nhdr"),
            "NRRD0004\ntype: short\ndimension: 3\nsizes: 5 4 3\nendian: big\nencoding: raw\n"
            "byte skip: -5\ndata file: t.bin\n");
  expectValues(dir.file("t.nhdr"), values, kDims);
}

TEST(NrrdHeader, HandWrittenHeadersUseEveryAliasTheFormatAllows) {
  TempDir dir;
  const auto values = ramp<uint16_t>(kDims, 7);
  writeBytes(dir.file("v.raw"), bytesOf(values, hostIsLittleEndian()).data(), 120);
  // CRLF lines, comments, key/values, content, field aliases, space without directions.
  writeText(dir.file("a.nhdr"),
            "NRRD0005\r\n# made by hand\r\ncontent: density: of something\r\n"
            "Type: unsigned short int\r\nDIMENSION: 3\r\nsizes: 5 4 3\r\n"
            "centers: cell ??? none\r\naxismins: 1 2 3\r\nspacings: 2 nan 1\r\n"
            "space: left-posterior-superior\r\nkinds: domain space ???\r\nmeasurement frame: "
            "(1,0,0) (0,1,0) (0,0,1)\r\nlabels: \"x\" \"y\" \"z\"\r\nendian: BIG\r\n"
            "encoding: raw\r\nnumber: 60\r\nold min: 0\r\nmodality:=CT: head\r\n"
            "datafile: v.raw\r\n");
  auto s = openVolume(dir.file("a.nhdr"));
  EXPECT_EQ(s->info().type, ScalarType::UInt16);
  EXPECT_EQ(s->info().centering, Centering::Zonal);
  EXPECT_DOUBLE_EQ(s->info().spacing.x, 2.0);
  EXPECT_DOUBLE_EQ(s->info().spacing.y, 1.0);
  EXPECT_DOUBLE_EQ(s->info().origin.x, 1.0);
  EXPECT_DOUBLE_EQ(s->info().origin.z, 3.0);
  EXPECT_EQ(s->info().variable, "value");
  expectValues(dir.file("a.nhdr"), values, kDims);

  // The data file by absolute path; every spelling of each type; NRRD00.01.
  const std::pair<const char*, ScalarType> names[] = {
      {"signed char", ScalarType::Int8}, {"int8_t", ScalarType::Int8},
      {"uchar", ScalarType::UInt8},      {"unsigned  char", ScalarType::UInt8},
      {"short int", ScalarType::Int16},  {"int16", ScalarType::Int16},
      {"ushort", ScalarType::UInt16},    {"uint16_t", ScalarType::UInt16},
      {"signed int", ScalarType::Int32}, {"int32_t", ScalarType::Int32},
      {"uint", ScalarType::UInt32},      {"unsigned int", ScalarType::UInt32},
      {"float", ScalarType::Float32},    {"double", ScalarType::Float64}};
  writeBytes(dir.file("big.raw"), std::vector<unsigned char>(480, 1).data(), 480);
  for (const auto& [name, type] : names) {
    writeText(dir.file("t.nhdr"), std::string("NRRD00.01\ntype: ") + name +
                                      "\ndimension: 3\nsizes: 5 4 3\nencoding: raw\nendian: "
                                      "little\ndata file: " +
                                      dir.file("big.raw") + "\n");
    EXPECT_EQ(openVolume(dir.file("t.nhdr"))->info().type, type) << name;
  }

  // A leading single-component axis of a 4-D file is dropped; a list as the slowest axis is time.
  writeText(dir.file("stub.nhdr"),
            "NRRD0004\ntype: ushort\ndimension: 4\nsizes: 1 5 4 3\nkinds: stub space space space\n"
            "endian: big\nencoding: raw\ndata file: v.raw\n");
  auto stub = openVolume(dir.file("stub.nhdr"));
  EXPECT_EQ(stub->info().timeSteps, 1);
  expectValues(dir.file("stub.nhdr"), values, kDims);
  writeText(dir.file("list.nhdr"),
            "NRRD0004\ntype: ushort\ndimension: 4\nsizes: 5 4 1 3\nkinds: space space space list\n"
            "endian: big\nencoding: raw\ndata file: v.raw\n");
  EXPECT_EQ(openVolume(dir.file("list.nhdr"))->info().timeSteps, 3);
}

// A detached header over v.raw (5x4x3 int16, 120 bytes) with `from` replaced by `to`.
struct Bad {
  std::string from, to;
  std::vector<std::string> needles;
};

TEST(NrrdRefuses, BadHeaders) {
  TempDir dir;
  writeValues(dir.file("v.raw"), ramp<int16_t>(kDims));
  const std::string base =
      "NRRD0004\ntype: short\ndimension: 3\nsizes: 5 4 3\nendian: little\nencoding: raw\n"
      "data file: v.raw\n";
  const std::string space = "space: RAS\nspace directions: ";
  const Bad cases[] = {
      {"NRRD0004", "NRRX0004", {"NRRD magic"}},
      {"NRRD0004", "NRRD0006", {"NRRD0006", "NRRD0001 to NRRD0005"}},
      {"type: short\n", "", {"no 'type' field"}},
      {"dimension: 3\n", "", {"no 'dimension' field"}},
      {"sizes: 5 4 3\n", "", {"no 'sizes' field"}},
      {"encoding: raw\n", "", {"no 'encoding' field"}},
      {"endian: little\n", "", {"no 'endian' field", "2-byte values"}},
      {"short", "long long", {"64-bit integer", "unu convert"}},
      {"short", "uint64_t", {"64-bit integer"}},
      {"short", "block", {"block"}},
      {"short", "char", {"type 'char' is not a NRRD type"}},
      {"dimension: 3\nsizes: 5 4 3", "dimension: 2\nsizes: 5 4", {"dimension 2", "3-D"}},
      {"dimension: 3\nsizes: 5 4 3", "dimension: 5\nsizes: 5 4 3 1 1", {"dimension 5"}},
      {"dimension: 3", "dimension: three", {"'three' is not a positive integer"}},
      {"sizes: 5 4 3", "sizes: 5 4", {"sizes '5 4' has 2 entries", "3 axes"}},
      {"sizes: 5 4 3", "sizes: 5 0 3", {"positive integers"}},
      {"sizes: 5 4 3", "sizes: 1099511627776 1099511627776 5", {"too large"}},
      {"raw", "ascii", {"ascii", "unu save -f nrrd -e raw"}},
      {"raw", "hex", {"hex"}},
      {"raw", "bzip2", {"bzip2", "-e gzip"}},
      {"raw", "zrl", {"'zrl' is not raw or gzip"}},
      {"little", "middle", {"endian 'middle'"}},
      {"encoding: raw", "encoding: raw\ncolour: red", {"line 7", "unknown field 'colour'"}},
      {"encoding: raw", "encoding: raw\ngarbage", {"line 7", "is not 'field: value'"}},
      {"encoding: raw", "encoding: raw\ntype: float", {"'type' twice"}},
      {"encoding: raw", std::string("encoding: raw\n\x01\x02\0\x03", 18), {"binary data"}},
      {"sizes: 5 4 3", "sizes: 3 4 3\nkinds: 3-vector space space", {"3 components"}},
      {"dimension: 3\nsizes: 5 4 3",
       "dimension: 4\nsizes: 3 5 4 1\nkinds: RGB-color space space space",
       {"3 components per value", "unu slice"}},
      {"dimension: 3\nsizes: 5 4 3",
       "dimension: 4\nsizes: 2 5 4 1\n" + space + "none (1,0,0) (0,1,0) (0,0,1)",
       {"2 components"}},
      {"dimension: 3\nsizes: 5 4 3",
       "dimension: 4\nsizes: 5 4 1 3\nkinds: space space space 3-vector",
       {"axis 3 has kind 3-vector"}},
      {"sizes: 5 4 3", "sizes: 5 4 3\nkinds: space list space", {"axis 1 has kind list"}},
      {"sizes: 5 4 3",
       "sizes: 5 4 3\n" + space + "(0.7,0.7,0) (-0.7,0.7,0) (0,0,1)",
       {"(0.7,0.7,0) of axis 0 is not along world axis 0", "axis-aligned"}},
      {"sizes: 5 4 3",
       "sizes: 5 4 3\n" + space + "(0,1,0) (1,0,0) (0,0,1)",
       {"is not along world axis 0"}},
      {"sizes: 5 4 3",
       "sizes: 5 4 3\n" + space + "(1,0,0) (0,0,0) (0,0,1)",
       {"of axis 1 is not along world axis 1"}},
      {"sizes: 5 4 3",
       "sizes: 5 4 3\nspace directions: (1,0,0) (0,1,0) (0,0,1)",
       {"no 'space' or 'space dimension'"}},
      {"sizes: 5 4 3", "sizes: 5 4 3\n" + space + "(1,0) (0,1) (0,0)", {"vector of 2 numbers"}},
      {"sizes: 5 4 3", "sizes: 5 4 3\n" + space + "(1,0,0) (0,1,0)", {"2 vectors", "3 are"}},
      {"sizes: 5 4 3", "sizes: 5 4 3\n" + space + "(1,nan,0) (0,1,0) (0,0,1)", {"mixes nan"}},
      {"sizes: 5 4 3", "sizes: 5 4 3\n" + space + "(1,a,0) (0,1,0) (0,0,1)", {"'a'"}},
      {"sizes: 5 4 3", "sizes: 5 4 3\n" + space + "1,0,0 (0,1,0) (0,0,1)", {"not a list"}},
      {"sizes: 5 4 3", "sizes: 5 4 3\nspace: up-down", {"space 'up-down' is not a NRRD space"}},
      {"sizes: 5 4 3", "sizes: 5 4 3\nspace: RAS\nspace dimension: 3", {"both 'space'"}},
      {"sizes: 5 4 3", "sizes: 5 4 3\nspace dimension: 0", {"space dimension '0'"}},
      {"sizes: 5 4 3",
       "sizes: 5 4 3\n" + space + "(1,0,0) (0,1,0) (0,0,1)\nspacings: 1 1 1",
       {"space direction and also a spacing"}},
      {"sizes: 5 4 3", "sizes: 5 4 3\nspacings: 1 0 1", {"axis 1 has spacing 0"}},
      {"sizes: 5 4 3",
       "sizes: 5 4 3\naxis mins: 2 0 0\naxis maxs: 2 1 1",
       {"axis 0 has spacing 0"}},
      {"sizes: 5 4 3", "sizes: 5 4 3\nspacings: 1 x 1", {"spacings '1 x 1' are not numbers"}},
      {"sizes: 5 4 3", "sizes: 5 4 3\ncenters: cell node cell", {"mix cell and node"}},
      {"sizes: 5 4 3", "sizes: 5 4 3\ncenters: middle cell cell", {"not cell, node or ???"}},
      {"data file: v.raw", "data file: -", {"standard input"}},
      {"data file: v.raw", "data file: ", {"names no file"}},
      {"data file: v.raw", "data file: w.raw", {"w.raw' cannot be opened"}},
      {"data file: v.raw\n", "", {"without a 'data file' field"}},
      {"data file: v.raw", "data file: LIST 2 3\nv.raw", {"more than one number"}},
      {"data file: v.raw", "data file: LIST", {"followed by no file names"}},
      {"data file: v.raw",
       "data file: LIST 1\nv.raw",
       {"names 1 data files", "1-D pieces need 12"}},
      {"data file: v.raw", "data file: v%d.raw 0 2", {"template min max step"}},
      {"data file: v.raw", "data file: v%d.raw 2 0 1", {"never arrives"}},
      {"data file: v.raw", "data file: v%d.raw 0 2 1 7", {"data file dimension 7"}},
      {"data file: v.raw", "data file: v%d.raw 0 x 1", {"max 'x'"}},
      {"data file: v.raw", "data file: v%d.raw 0 2000000 1", {"more than 2^20"}},
      {"data file: v.raw", "data file: v%d.raw 0 1 1 3", {"2 data files do not split axis 2"}},
      {"dimension: 3\nsizes: 5 4 3",
       "dimension: 4\nsizes: 5 4 3 3000000000",
       {"more than 2^31 time steps"}},
      {"encoding: raw", "encoding: raw\nline skip: -1", {"line skip '-1'"}},
      {"encoding: raw", "encoding: raw\nbyte skip: x", {"byte skip 'x'"}},
      {"encoding: raw", "encoding: raw\nbyte skip: 30", {"has 120 bytes", "byte skip of 30"}},
      {"encoding: raw", "encoding: raw\nbyte skip: -2", {"too few", "1 bytes after them"}},
      {"encoding: raw", "encoding: raw\nline skip: 300", {"line skip passes over"}},
      {"raw", "gzip", {"no gzip data at byte 0"}},
      {"raw", "gzip\nbyte skip: -1", {"negative", "raw data only"}},
  };
  for (const Bad& c : cases) {
    std::string text = base;
    const size_t at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    text.replace(at, c.from.size(), c.to);
    writeText(dir.file("h.nhdr"), text);
    EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("h.nhdr")); }, c.needles)) << text;
  }
}

TEST(NrrdRefuses, ShortDataAndBadChoices) {
  TempDir dir;
  const auto values = ramp<float>(kDims);
  writeValues(dir.file("in.raw"), values);
  ASSERT_TRUE(
      unu(dir,
          {std::string("make -i in.raw -t float -s 5 4 3 -en ") + hostEndian() + " -o v.nrrd",
           "save -f nrrd -e gzip -i v.nrrd -o g.nrrd", "save -f nrrd -e raw -i v.nrrd -o d.nhdr"}));

  // A short attached or detached file is refused on open; a cut gzip stream when read.
  auto cutFile = [&](const std::string& name, int64_t drop) {
    std::ifstream in(dir.file(name), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    writeText(dir.file("cut-" + name), bytes.substr(0, bytes.size() - size_t(drop)));
  };
  cutFile("v.nrrd", 4);
  cutFile("d.raw", 1);
  std::ifstream hdr(dir.file("d.nhdr"));
  std::string detached((std::istreambuf_iterator<char>(hdr)), {});
  detached.replace(detached.find("./d.raw"), 7, "cut-d.raw");
  writeText(dir.file("cut-d.nhdr"), detached);
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("cut-v.nrrd")); },
                                     {"cut-v.nrrd", "need 240", "60 float32 values"}));
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("cut-d.nhdr")); },
                                     {"cut-d.raw' has 239 bytes", "need 240"}));
  cutFile("g.nrrd", 30);
  auto g = openVolume(dir.file("cut-g.nrrd"));
  EXPECT_TRUE(throwsWith<InputError>([&] { readAll<float>(*g); }, {"Cannot read", "cut-g.nrrd"}));

  // --var and --time must name what the file has.
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(dir.file("v.nrrd"), {"", 1});
      },
      {"1 time step (0)", "time step 1"}));
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(dir.file("v.nrrd"), {"density", 0});
      },
      {"no variable 'density'", "value"}));
  EXPECT_NO_THROW(openVolume(dir.file("v.nrrd"), {"value", 0}));
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("missing.nrrd")); },
                                     {"Cannot open", "missing.nrrd"}));
}

}  // namespace
}  // namespace br::test

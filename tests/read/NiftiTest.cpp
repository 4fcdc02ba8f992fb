// NIfTI-1 .nii and .nii.gz files written here byte by byte at the offsets the standard gives
// (not through nifti1.h, so the reader's use of the struct is checked independently).
#include <zlib.h>

#include <algorithm>
#include <cmath>

#include "read/TestUtil.h"

namespace br::test {
namespace {

struct Nifti {
  std::vector<int16_t> dim = {3, 5, 4, 3, 1, 1, 1, 1};
  int16_t datatype = 4, bitpix = 16;  // int16
  std::vector<float> pixdim = {1, 1, 1, 1, 0, 0, 0, 0};
  float voxOffset = 352, slope = 0, inter = 0;
  int16_t qform = 0, sform = 0;
  std::vector<float> quat = {0, 0, 0, 0, 0, 0};  // b, c, d, qoffset x, y, z
  std::vector<float> srow = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  char xyztUnits = 0;
  int32_t sizeofHdr = 348;
  std::string magic = std::string("n+1\0", 4);
  bool bigEndian = false;

  // Header, padding up to vox_offset, then `data` (already in the file's byte order).
  std::vector<unsigned char> bytes(const std::vector<unsigned char>& data) const {
    std::vector<unsigned char> b(std::max<size_t>(348, size_t(voxOffset)), 0);
    auto put = [&](size_t at, auto v) {
      unsigned char raw[sizeof v];
      std::memcpy(raw, &v, sizeof v);
      if (bigEndian) std::reverse(raw, raw + sizeof v);
      std::memcpy(&b[at], raw, sizeof v);
    };
    put(0, sizeofHdr);
    for (int i = 0; i < 8; ++i) put(40 + 2 * i, dim[i]);
    put(70, datatype);
    put(72, bitpix);
    for (int i = 0; i < 8; ++i) put(76 + 4 * i, pixdim[i]);
    put(108, voxOffset);
    put(112, slope);
    put(116, inter);
    b[123] = static_cast<unsigned char>(xyztUnits);
    put(252, qform);
    put(254, sform);
    for (int i = 0; i < 6; ++i) put(256 + 4 * i, quat[i]);
    for (int i = 0; i < 12; ++i) put(280 + 4 * i, srow[i]);
    std::memcpy(&b[344], magic.data(), 4);
    b.insert(b.end(), data.begin(), data.end());
    return b;
  }
};

template <typename T>
std::vector<unsigned char> payload(const std::vector<T>& v, bool bigEndian) {
  std::vector<unsigned char> out(v.size() * sizeof(T));
  std::memcpy(out.data(), v.data(), out.size());
  if (bigEndian)
    for (size_t i = 0; i < out.size(); i += sizeof(T)) std::reverse(&out[i], &out[i] + sizeof(T));
  return out;
}

void writeFile(const std::string& path, const std::vector<unsigned char>& bytes) {
  if (path.ends_with(".gz")) {
    gzFile gz = gzopen(path.c_str(), "wb");
    ASSERT_NE(gz, nullptr);
    ASSERT_EQ(gzwrite(gz, bytes.data(), unsigned(bytes.size())), int(bytes.size()));
    gzclose(gz);
  } else {
    writeBytes(path, bytes.data(), bytes.size());
  }
}

const Vec3i kDims{5, 4, 3};

template <typename T>
void roundTrip(int16_t datatype, ScalarType type, bool bigEndian) {
  for (std::string ext : {".nii", ".nii.gz"}) {
    TempDir dir;
    Nifti n;
    n.datatype = datatype;
    n.bitpix = int16_t(8 * sizeof(T));
    n.bigEndian = bigEndian;
    const auto values = ramp<T>(kDims, std::is_signed_v<T> ? -30.5 : 2.0);
    const std::string path = dir.file("v" + ext);
    writeFile(path, n.bytes(payload(values, bigEndian)));
    auto s = openVolume(path);
    EXPECT_EQ(s->info().dims, kDims);
    EXPECT_EQ(s->info().type, type);
    EXPECT_EQ(s->info().centering, Centering::Nodal);
    EXPECT_EQ(s->formatName(), ext == ".nii" ? "nifti-1" : "nifti-1 (gzip)");
    EXPECT_EQ(readAll<T>(*s), values) << ext;
    for (const Box3i& b : awkwardBoxes(kDims))
      EXPECT_EQ(readPart<T>(*s, b), cut(values, kDims, b)) << ext;
  }
}

TEST(Nifti, RoundTripsEveryTypeInBothByteOrdersPlainAndGzip) {
  for (bool big : {false, true}) {
    roundTrip<uint8_t>(2, ScalarType::UInt8, big);
    roundTrip<int8_t>(256, ScalarType::Int8, big);
    roundTrip<int16_t>(4, ScalarType::Int16, big);
    roundTrip<uint16_t>(512, ScalarType::UInt16, big);
    roundTrip<int32_t>(8, ScalarType::Int32, big);
    roundTrip<uint32_t>(768, ScalarType::UInt32, big);
    roundTrip<float>(16, ScalarType::Float32, big);
    roundTrip<double>(64, ScalarType::Float64, big);
  }
}

TEST(Nifti, FourDimensionalFilesReadTheChosenTimeStep) {
  for (std::string ext : {".nii", ".nii.gz"}) {
    TempDir dir;
    Nifti n;
    n.dim = {4, 5, 4, 3, 3, 1, 1, 1};
    n.pixdim = {1, 1, 1, 1, 2000, 0, 0, 0};
    n.xyztUnits = 2 | 16;  // mm, ms
    n.voxOffset = 400;
    std::vector<int16_t> all;
    for (int t = 0; t < 3; ++t) {
      auto step = ramp<int16_t>(kDims, 1000.0 * t);
      all.insert(all.end(), step.begin(), step.end());
    }
    const std::string path = dir.file("t" + ext);
    writeFile(path, n.bytes(payload(all, false)));
    for (int t : {2, 0, 1}) {
      auto s = openVolume(path, {"", t});
      EXPECT_EQ(s->info().timeSteps, 3);
      EXPECT_EQ(s->info().timeStep, t);
      EXPECT_EQ(s->timeValues(), (std::vector<double>{0, 2, 4}));
      EXPECT_EQ(readAll<int16_t>(*s), ramp<int16_t>(kDims, 1000.0 * t)) << ext << t;
      const Box3i b{{1, 1, 1}, {4, 3, 3}};
      EXPECT_EQ(readPart<int16_t>(*s, b), cut(ramp<int16_t>(kDims, 1000.0 * t), kDims, b));
    }
    EXPECT_TRUE(throwsWith<UsageError>(
        [&] {
          openVolume(path, {"", 3});
        },
        {"3 time steps (0 to 2)", "time step 3"}));
    EXPECT_TRUE(throwsWith<UsageError>([&] { openVolume(path, {"", -1}); }, {"time step -1"}));
  }
}

TEST(Nifti, GzipBoxesReadInAnyOrder) {
  // Backward reads rewind the stream; the values must not depend on the order of reads.
  TempDir dir;
  const Vec3i d{40, 30, 20};
  const auto values = ramp<float>(d);
  Nifti n;
  n.dim = {3, 40, 30, 20, 1, 1, 1, 1};
  n.datatype = 16;
  n.bitpix = 32;
  writeFile(dir.file("v.nii.gz"), n.bytes(payload(values, false)));
  auto s = openVolume(dir.file("v.nii.gz"));
  for (const Box3i& b : {Box3i{{30, 20, 15}, {40, 30, 20}}, Box3i{{0, 0, 0}, {5, 5, 5}},
                         Box3i{{10, 3, 7}, {31, 4, 19}}, Box3i{{0, 0, 19}, {40, 30, 20}},
                         Box3i{{0, 10, 2}, {40, 12, 3}}})
    EXPECT_EQ(readPart<float>(*s, b), cut(values, d, b));
}

TEST(Nifti, SpacingScaleAndOriginComeFromTheHeader) {
  TempDir dir;
  Nifti n;
  n.pixdim = {1, -2.5f, 0, 3, 0, 0, 0, 0};  // negative: absolute value; zero: not recorded
  n.slope = 2;
  n.inter = -5;
  n.sform = 1;
  n.srow = {2.5f, 0, 0, -10, 0, 1, 0, 20, 0, 0, 3, 30};
  writeFile(dir.file("a.nii"), n.bytes(payload(ramp<int16_t>(kDims), false)));
  auto s = openVolume(dir.file("a.nii"));
  EXPECT_DOUBLE_EQ(s->info().spacing.x, 2.5);
  EXPECT_DOUBLE_EQ(s->info().spacing.y, 1.0);
  EXPECT_DOUBLE_EQ(s->info().spacing.z, 3.0);
  EXPECT_EQ(s->info().type, ScalarType::Int16);  // the file's type is kept
  EXPECT_DOUBLE_EQ(s->info().valueScale, 2.0);
  EXPECT_DOUBLE_EQ(s->info().valueOffset, -5.0);
  EXPECT_DOUBLE_EQ(s->info().origin.x, -10.0);
  EXPECT_DOUBLE_EQ(s->info().origin.z, 30.0);

  // An identity qform gives its offset; a rotated one is ignored (origin 0).
  Nifti q;
  q.qform = 1;
  q.quat = {0, 0, 0, 7, 8, 9};
  writeFile(dir.file("q.nii"), q.bytes(payload(ramp<int16_t>(kDims), false)));
  EXPECT_DOUBLE_EQ(openVolume(dir.file("q.nii"))->info().origin.y, 8.0);
  q.quat = {0, 0.7071f, 0, 7, 8, 9};
  q.slope = std::nanf("");  // not finite: no scaling
  writeFile(dir.file("r.nii"), q.bytes(payload(ramp<int16_t>(kDims), false)));
  auto r = openVolume(dir.file("r.nii"));
  EXPECT_DOUBLE_EQ(r->info().origin.y, 0.0);
  EXPECT_DOUBLE_EQ(r->info().valueScale, 1.0);
  EXPECT_DOUBLE_EQ(r->info().valueOffset, 0.0);
}

TEST(Nifti, RefusesBadHeaders) {
  struct Bad {
    std::string what;
    void (*change)(Nifti&);
    std::vector<std::string> needles;
  };
  const std::vector<Bad> cases = {
      {"sizeof_hdr", [](Nifti& n) { n.sizeofHdr = 100; }, {"sizeof_hdr is", "not 348"}},
      {"nifti-2", [](Nifti& n) { n.sizeofHdr = 540; }, {"NIfTI-2"}},
      {"pair", [](Nifti& n) { n.magic = std::string("ni1\0", 4); }, {".hdr/.img"}},
      {"magic", [](Nifti& n) { n.magic = "abcd"; }, {"magic"}},
      {"rank 2", [](Nifti& n) { n.dim[0] = 2; }, {"2 dimensions", "3-D and 4-D"}},
      {"rank 5", [](Nifti& n) { n.dim[0] = 5; }, {"5 dimensions"}},
      {"zero dim", [](Nifti& n) { n.dim[2] = 0; }, {"dim[2] is 0"}},
      {"negative dim", [](Nifti& n) { n.dim[3] = -3; }, {"dim[3] is -3"}},
      {"zero time", [](Nifti& n) { n.dim = {4, 5, 4, 3, 0, 1, 1, 1}; }, {"dim[4] is 0"}},
      {"complex",
       [](Nifti& n) {
         n.datatype = 32;
         n.bitpix = 64;
       },
       {"datatype 32 (complex64)"}},
      {"rgb",
       [](Nifti& n) {
         n.datatype = 128;
         n.bitpix = 24;
       },
       {"datatype 128 (RGB24)"}},
      {"int64",
       [](Nifti& n) {
         n.datatype = 1024;
         n.bitpix = 64;
       },
       {"datatype 1024 (int64)"}},
      {"unknown", [](Nifti& n) { n.datatype = 9999; }, {"datatype 9999 (unknown)"}},
      {"bitpix", [](Nifti& n) { n.bitpix = 8; }, {"bitpix is 8", "16 bits"}},
      {"vox_offset",
       [](Nifti& n) { n.voxOffset = 100; },
       {"vox_offset", "inside the 348-byte header"}},
      {"short data", [](Nifti& n) { n.dim[3] = 4; }, {"has 472 bytes", "need 512"}},
  };
  for (const Bad& b : cases) {
    for (bool big : {false, true}) {
      TempDir dir;
      Nifti n;
      n.bigEndian = big;
      b.change(n);
      writeFile(dir.file("bad.nii"), n.bytes(payload(ramp<int16_t>(kDims), big)));
      auto needles = b.needles;
      needles.push_back("bad.nii");
      EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("bad.nii")); }, needles))
          << b.what << (big ? " (big-endian)" : "");
    }
  }
}

TEST(Nifti, RefusesTruncatedFiles) {
  TempDir dir;
  const auto full = Nifti().bytes(payload(ramp<int16_t>(kDims), false));
  // Shorter than the header, plain and compressed.
  writeFile(dir.file("h.nii"), {full.begin(), full.begin() + 200});
  EXPECT_TRUE(
      throwsWith<InputError>([&] { openVolume(dir.file("h.nii")); }, {"has 200 bytes", "348"}));
  writeFile(dir.file("h.nii.gz"), {full.begin(), full.begin() + 200});
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("h.nii.gz")); },
                                     {"200 bytes after decompression"}));
  // A gzip stream whose data stops early opens (its length is unknown) but fails when read.
  writeFile(dir.file("d.nii.gz"), {full.begin(), full.end() - 10});
  auto s = openVolume(dir.file("d.nii.gz"));
  EXPECT_TRUE(
      throwsWith<InputError>([&] { readAll<int16_t>(*s); }, {"d.nii.gz", "data ends", "472"}));
  // The compressed bytes themselves cut short, then damaged.
  writeFile(dir.file("c.nii.gz"), full);
  const auto size = std::filesystem::file_size(dir.file("c.nii.gz"));
  std::filesystem::resize_file(dir.file("c.nii.gz"), size - 20);
  auto c = openVolume(dir.file("c.nii.gz"));
  EXPECT_THROW(readAll<int16_t>(*c), InputError);
  std::vector<unsigned char> gz(size);
  writeFile(dir.file("x.nii.gz"), full);
  std::ifstream(dir.file("x.nii.gz"), std::ios::binary)
      .read(reinterpret_cast<char*>(gz.data()), std::streamsize(size));
  for (size_t i = size / 2; i < size / 2 + 16; ++i) gz[i] ^= 0x5a;
  writeBytes(dir.file("x.nii.gz"), gz.data(), gz.size());
  EXPECT_TRUE(throwsWith<InputError>(
      [&] {
        auto x = openVolume(dir.file("x.nii.gz"));
        readAll<int16_t>(*x);
      },
      {"x.nii.gz"}));
}

TEST(Nifti, MissingFileIsAClearError) {
  TempDir dir;
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("none.nii.gz")); },
                                     {"Cannot open", "none.nii.gz", "No such file"}));
}

}  // namespace
}  // namespace br::test

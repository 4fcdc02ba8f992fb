// Raw volumes named name_XxYxZ_type.raw: round trips of every type, sub-boxes, and the
// refusal of names without dims or type and of files whose size does not match the name.
#include "read/TestUtil.h"

#include "../core/Unprivileged.h"

namespace br::test {
namespace {

template <typename T>
void roundTrip(const std::string& typeName, ScalarType type) {
  TempDir dir;
  const Vec3i d{6, 5, 4};
  const auto values = ramp<T>(d, std::is_signed_v<T> ? -100.0 : 1.0);
  const std::string path = dir.file("test_6x5x4_" + typeName + ".raw");
  writeValues(path, values);
  auto s = openVolume(path);
  EXPECT_EQ(s->info().dims, d);
  EXPECT_EQ(s->info().type, type);
  EXPECT_EQ(s->info().centering, Centering::Nodal);
  EXPECT_EQ(s->formatName(), "raw");
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(s->info().origin[a], 0.0);
    EXPECT_EQ(s->info().spacing[a], 1.0);
  }
  EXPECT_EQ(readAll<T>(*s), values) << typeName;
  for (const Box3i& b : awkwardBoxes(d))
    EXPECT_EQ(readPart<T>(*s, b), cut(values, d, b)) << typeName;
}

TEST(Raw, RoundTripsEveryType) {
  roundTrip<uint8_t>("uint8", ScalarType::UInt8);
  roundTrip<int8_t>("int8", ScalarType::Int8);
  roundTrip<uint16_t>("uint16", ScalarType::UInt16);
  roundTrip<int16_t>("int16", ScalarType::Int16);
  roundTrip<uint32_t>("uint32", ScalarType::UInt32);
  roundTrip<int32_t>("int32", ScalarType::Int32);
  roundTrip<float>("float32", ScalarType::Float32);
  roundTrip<double>("float64", ScalarType::Float64);
}

TEST(Raw, NameMayHaveUnderscoresOrNoPrefix) {
  TempDir dir;
  writeValues(dir.file("my_big_data_2x3x4_uint8.raw"), ramp<uint8_t>({2, 3, 4}));
  writeValues(dir.file("2x3x4_uint8.raw"), ramp<uint8_t>({2, 3, 4}));
  EXPECT_EQ(openVolume(dir.file("my_big_data_2x3x4_uint8.raw"))->info().dims, (Vec3i{2, 3, 4}));
  EXPECT_EQ(openVolume(dir.file("2x3x4_uint8.raw"))->info().dims, (Vec3i{2, 3, 4}));
}

TEST(Raw, BoxOutsideTheVolumeIsABug) {
  TempDir dir;
  writeValues(dir.file("a_2x2x2_uint8.raw"), ramp<uint8_t>({2, 2, 2}));
  auto s = openVolume(dir.file("a_2x2x2_uint8.raw"));
  std::vector<uint8_t> buf(64);
  EXPECT_THROW(s->read({{0, 0, 0}, {3, 2, 2}}, buf.data()), InternalError);
  EXPECT_THROW(s->read({{-1, 0, 0}, {1, 1, 1}}, buf.data()), InternalError);
}

TEST(Raw, RefusesNamesWithoutDimsOrType) {
  TempDir dir;
  struct Bad {
    const char* name;
    const char* why;
  };
  for (Bad b :
       {Bad{"plain.raw", "does not give its dimensions"},
        Bad{"data_uint8.raw", "gives 'data' where its dimensions"},
        Bad{"data_4x4_uint8.raw", "gives '4x4' where its dimensions"},
        Bad{"data_4x0x4_uint8.raw", "gives '4x0x4'"}, Bad{"data_4x4x4.raw", "no value type"},
        Bad{"data_4x4x4_complex.raw", "unknown value type 'complex'"}}) {
    const std::string path = dir.file(b.name);
    writeValues(path, std::vector<uint8_t>(64));
    EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(path); }, {b.name, b.why})) << b.name;
  }
}

TEST(Raw, RefusesASizeThatDoesNotMatchTheName) {
  TempDir dir;
  const std::string shortPath = dir.file("v_4x4x4_uint16.raw");
  writeValues(shortPath, std::vector<uint16_t>(63));
  EXPECT_TRUE(
      throwsWith<InputError>([&] { openVolume(shortPath); },
                             {"v_4x4x4_uint16.raw", "has 126 bytes", "need exactly 128 bytes"}));
  const std::string longPath = dir.file("v_4x4x4_uint8.raw");
  writeValues(longPath, std::vector<uint8_t>(65));
  EXPECT_TRUE(
      throwsWith<InputError>([&] { openVolume(longPath); }, {"has 65 bytes", "exactly 64"}));
}

TEST(Raw, HugeDimsAreCountedIn64BitsOrRefused) {
  TempDir dir;
  // 2048 * 2048 * 1025 * 2 bytes = 8598323200: the message must not show a wrapped size.
  const std::string big = dir.file("big_2048x2048x1025_int16.raw");
  writeValues(big, std::vector<int16_t>(8));
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(big); }, {"has 16 bytes", "8598323200"}));
  // A byte count beyond 64 bits is refused, not wrapped.
  const std::string absurd = dir.file("x_4000000000x4000000000x4000000000_float64.raw");
  writeValues(absurd, std::vector<uint8_t>(8));
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(absurd); }, {"does not fit in 64 bits"}));
}

TEST(Raw, MissingFileAndFolderAreClearErrors) {
  TempDir dir;
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("none_2x2x2_uint8.raw")); },
                                     {"Cannot open", "none_2x2x2_uint8.raw", "No such file"}));
  std::filesystem::create_directory(dir.file("folder_2x2x2_uint8.raw"));
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("folder_2x2x2_uint8.raw")); },
                                     {"folder_2x2x2_uint8.raw", "not a regular file"}));
}

TEST(Raw, UnreadableFileIsAClearError) {
  // Tried as an unprivileged user: root (CI) reads files whatever their permissions.
  TempDir dir;
  const std::string path = dir.file("locked_2x2x2_uint8.raw");
  writeValues(path, std::vector<uint8_t>(8));
  std::filesystem::permissions(path, std::filesystem::perms::none);
  EXPECT_TRUE(asUnprivilegedUser([&] {
    auto r =
        throwsWith<InputError>([&] { openVolume(path); }, {"Cannot open", "Permission denied"});
    if (!r) std::fprintf(stderr, "%s\n", r.message());
    return bool(r);
  }));
}

}  // namespace
}  // namespace br::test

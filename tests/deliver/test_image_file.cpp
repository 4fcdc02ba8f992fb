// Delivery: PNG/JPEG writing with the background applied once, 8-bit rounding, refusal to
// replace folders and other programs' files, atomic replacement, and PNG reading.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include <tbb/task_arena.h>

// clang-format off
#include <png.h>
#include <jpeglib.h>
// clang-format on

#include "../core/TempDir.h"
#include "../core/Unprivileged.h"
#include "core/Error.h"
#include "deliver/ImageFile.h"

namespace br {
namespace {

namespace fs = std::filesystem;

void set(Image& img, int x, int y, float r, float g, float b, float a) {
  float* p = img.pixel(x, y);
  p[0] = r, p[1] = g, p[2] = b, p[3] = a;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// 8-bit value of channel k at (x, y) of a PNG brickray wrote.
int png8(const Image& img, int x, int y, int k) {
  return int(std::lround(img.pixel(x, y)[k] * 255));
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

// Everything in the folder except `keep`: a failed or finished write must leave no temp file.
std::vector<std::string> others(const test::TempDir& dir, const std::string& keep) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir.path()))
    if (e.path().filename() != keep) v.push_back(e.path().filename().string());
  return v;
}

TEST(ImageFile, PngRoundTripKeepsEightBitValues) {
  test::TempDir dir;
  Image img(5, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) set(img, x, y, x * 50 / 255.f, y * 100 / 255.f, 7 / 255.f, 1);
  std::string f = dir.file("a.png");
  writeImage(img, {0, 0, 0}, f, false);
  Image back = readPng(f);
  ASSERT_EQ(back.width, 5);
  ASSERT_EQ(back.height, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) {
      EXPECT_EQ(png8(back, x, y, 0), x * 50);
      EXPECT_EQ(png8(back, x, y, 1), y * 100);
      EXPECT_EQ(png8(back, x, y, 2), 7);
      EXPECT_EQ(back.pixel(x, y)[3], 1);  // written opaque
    }
  EXPECT_TRUE(writtenByBrickray(f));
  EXPECT_TRUE(others(dir, "a.png").empty());
}

// brickray serve's stills: the in-memory PNG (strips deflated in parallel and concatenated) must
// decode to exactly the RGB it was given, at sizes around the 64-row strips and for data that
// does (gradients) and does not (noise) compress, and its bytes must not depend on the threads.
TEST(ImageFile, PngBytesDecodeToTheirRgbExactly) {
  test::TempDir dir;
  std::mt19937 rng(7);
  const int sizes[][2] = {{1, 1}, {2, 1}, {5, 63}, {17, 64}, {33, 65}, {130, 129}, {301, 200}};
  for (const auto& wh : sizes) {
    const int w = wh[0], h = wh[1];
    for (int noise = 0; noise < 2; ++noise) {
      std::vector<unsigned char> rgb(size_t(w) * size_t(h) * 3);
      for (size_t i = 0; i < rgb.size(); ++i)
        rgb[i] = static_cast<unsigned char>(noise ? rng() : (i / 3 % size_t(w)) * 3 + i % 3 * 40);
      const std::vector<unsigned char> png = pngBytes(rgb, w, h);
      std::vector<unsigned char> one;
      tbb::task_arena(1).execute([&] { one = pngBytes(rgb, w, h); });
      EXPECT_EQ(png, one) << w << "x" << h;
      const std::string f = dir.file("m.png");
      std::ofstream(f, std::ios::binary)
          .write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
      ImageLevels back = readPngLevels(f);
      ASSERT_EQ(back.width, w);
      ASSERT_EQ(back.height, h);
      size_t wrong = 0;
      for (size_t p = 0; p < size_t(w) * size_t(h); ++p)
        for (size_t k = 0; k < 3; ++k) wrong += back.rgba[p * 4 + k] != rgb[p * 3 + k];
      EXPECT_EQ(wrong, 0u) << w << "x" << h << (noise ? " noise" : " gradient");
      EXPECT_TRUE(writtenByBrickray(f));
    }
  }
}

TEST(ImageFile, BackgroundIsAppliedOnceToPremultipliedColour) {
  // out = C + (1 - A) bg with C premultiplied:
  //  transparent (C = 0, A = 0) on bg (1, 0.5, 0.2)      -> (255, 128, 51)  [127.5 rounds up]
  //  half-covered grey (C = 0.25, A = 0.5) on bg (1,.5,.2) -> (0.75, 0.5, 0.35) -> (191, 128, 89)
  //  opaque (C = (0.2, 0.4, 0.6), A = 1)                 -> (51, 102, 153), bg ignored.
  // Applying it twice (or to straight colour) would give other numbers in the middle pixel.
  test::TempDir dir;
  Image img(3, 1);
  set(img, 1, 0, 0.25f, 0.25f, 0.25f, 0.5f);
  set(img, 2, 0, 0.2f, 0.4f, 0.6f, 1);
  std::string f = dir.file("bg.png");
  writeImage(img, {1, 0.5f, 0.2f}, f, false);
  Image back = readPng(f);
  const int expect[3][3] = {{255, 128, 51}, {191, 128, 89}, {51, 102, 153}};
  for (int x = 0; x < 3; ++x)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(png8(back, x, 0, k), expect[x][k]) << x << "," << k;
}

TEST(ImageFile, RoundsAndClamps) {
  // 0.49/255 -> 0, 0.51/255 -> 1, above 1 -> 255, negative and NaN -> 0.
  test::TempDir dir;
  Image img(2, 1);
  set(img, 0, 0, 0.49f / 255, 0.51f / 255, 1.7f, 1);
  set(img, 1, 0, -0.3f, std::nanf(""), 254.5f / 255 + 1e-4f, 1);
  std::string f = dir.file("r.png");
  writeImage(img, {0, 0, 0}, f, false);
  Image back = readPng(f);
  EXPECT_EQ(png8(back, 0, 0, 0), 0);
  EXPECT_EQ(png8(back, 0, 0, 1), 1);
  EXPECT_EQ(png8(back, 0, 0, 2), 255);
  EXPECT_EQ(png8(back, 1, 0, 0), 0);
  EXPECT_EQ(png8(back, 1, 0, 1), 0);
  EXPECT_EQ(png8(back, 1, 0, 2), 255);
}

// The 8-bit levels round half away from zero, as std::lround(v * 255) does, at every level's
// edges: the values around each (k + 1/2) / 255 a few float steps either side, into a buffer
// that already holds a larger picture (serve reuses one).
TEST(ImageFile, FinalRgbRoundsAsLroundAtEveryHalfLevel) {
  std::vector<float> values;
  for (int k = 0; k < 256; ++k) {
    float v = (float(k) + 0.5f) / 255.0f;
    for (int i = 0; i < 4; ++i) v = std::nextafter(v, 0.0f);
    for (int i = 0; i < 9; ++i, v = std::nextafter(v, 2.0f)) values.push_back(v);
    values.push_back(float(k) / 255.0f);
  }
  Image img(int(values.size()), 1);
  for (size_t i = 0; i < values.size(); ++i) set(img, int(i), 0, values[i], values[i], 0, 1);
  std::vector<unsigned char> rgb(values.size() * 3 + 999, 7);
  finalRgb(img, {0, 0, 0}, rgb);
  ASSERT_EQ(rgb.size(), values.size() * 3);
  size_t wrong = 0;
  for (size_t i = 0; i < values.size(); ++i) {
    const long want = values[i] >= 1 ? 255 : std::lround(values[i] * 255.0f);
    wrong += rgb[i * 3] != want || rgb[i * 3 + 1] != want || rgb[i * 3 + 2] != 0;
  }
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(rgb, finalRgb(img, {0, 0, 0}));
}

struct JpegErr {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
};

// Decodes a JPEG with libjpeg into (w, h, RGB bytes); false on failure.
bool decodeJpeg(FILE* f, int& w, int& h, std::vector<unsigned char>& out) {
  jpeg_decompress_struct cinfo;
  JpegErr err;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = [](j_common_ptr c) {
    std::longjmp(reinterpret_cast<JpegErr*>(c->err)->jump, 1);
  };
  if (setjmp(err.jump)) {
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  jpeg_create_decompress(&cinfo);
  jpeg_stdio_src(&cinfo, f);
  jpeg_read_header(&cinfo, TRUE);
  cinfo.out_color_space = JCS_RGB;
  jpeg_start_decompress(&cinfo);
  w = int(cinfo.output_width);
  h = int(cinfo.output_height);
  out.resize(size_t(w) * size_t(h) * 3);
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = out.data() + size_t(cinfo.output_scanline) * size_t(w) * 3;
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return true;
}

std::vector<unsigned char> decodeJpeg(const std::string& path, int& w, int& h) {
  std::vector<unsigned char> out;
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return out;
  if (!decodeJpeg(f, w, h, out)) out.clear();
  std::fclose(f);
  return out;
}

TEST(ImageFile, WritesJpegWithItsMark) {
  test::TempDir dir;
  Image img(16, 8);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 16; ++x) set(img, x, y, 0.1f, 0.25f, 0.5f, 0.5f);  // on white: .6 .75 1
  for (const char* name : {"a.jpg", "b.JPEG"}) {
    std::string f = dir.file(name);
    writeImage(img, {1, 1, 1}, f, false);
    std::string bytes = slurp(f);
    ASSERT_GE(bytes.size(), 4u);
    EXPECT_EQ((unsigned char)bytes[0], 0xFF);
    EXPECT_EQ((unsigned char)bytes[1], 0xD8);
    EXPECT_NE(bytes.find("brickray"), std::string::npos);
    EXPECT_TRUE(writtenByBrickray(f));
    int w = 0, h = 0;
    std::vector<unsigned char> rgb = decodeJpeg(f, w, h);
    ASSERT_EQ(w, 16);
    ASSERT_EQ(h, 8);
    // A flat colour survives JPEG at quality 95 within a few levels: (153, 191, 255).
    EXPECT_NEAR(rgb[0], 153, 3);
    EXPECT_NEAR(rgb[1], 191, 3);
    EXPECT_NEAR(rgb[2], 255, 3);
  }
}

TEST(ImageFile, RefusesOtherExtensions) {
  test::TempDir dir;
  Image img(1, 1);
  for (const char* name : {"a.bmp", "a", "a.png.txt", "a.tif"}) {
    std::string msg = messageOf<UsageError>([&] {
      writeImage(img, {0, 0, 0}, dir.file(name), false);
    });
    EXPECT_NE(msg.find(".png"), std::string::npos) << msg;
  }
  EXPECT_TRUE(others(dir, "").empty());
}

TEST(ImageFile, NeverReplacesAFolder) {
  test::TempDir dir;
  fs::create_directory(dir.file("shot.png"));
  Image img(1, 1);
  for (bool force : {false, true}) {
    std::string msg = messageOf<OutputError>([&] {
      writeImage(img, {0, 0, 0}, dir.file("shot.png"), force);
    });
    EXPECT_NE(msg.find("folder"), std::string::npos) << msg;
  }
  EXPECT_TRUE(fs::is_directory(dir.file("shot.png")));
  EXPECT_EQ(others(dir, "shot.png").size(), 0u);
}

TEST(ImageFile, KeepsOtherProgramsFilesUnlessForced) {
  test::TempDir dir;
  Image img(2, 2);
  set(img, 0, 0, 1, 0, 0, 1);
  // A text file, and a PNG whose Software tag names another program.
  std::string txt = dir.write("notes.png", "my notes");
  std::string foreign = dir.file("gimp.png");
  writeImage(img, {0, 0, 0}, foreign, false);
  std::string bytes = slurp(foreign);
  bytes.replace(bytes.find("brickray"), 8, "otherapp");
  std::ofstream(foreign, std::ios::binary) << bytes;
  EXPECT_FALSE(writtenByBrickray(foreign));
  for (const std::string& f : {txt, foreign}) {
    std::string before = slurp(f);
    std::string msg = messageOf<OutputError>([&] { writeImage(img, {0, 0, 0}, f, false); });
    EXPECT_NE(msg.find("not written by brickray"), std::string::npos) << msg;
    EXPECT_NE(msg.find("--force"), std::string::npos) << msg;
    EXPECT_EQ(slurp(f), before);
    writeImage(img, {0, 0, 0}, f, true);  // forced: replaced by a valid brickray PNG
    EXPECT_EQ(png8(readPng(f), 0, 0, 0), 255);
    EXPECT_TRUE(writtenByBrickray(f));
  }
  // A JPEG-named file that is not a JPEG is refused the same way.
  std::string j = dir.write("x.jpg", std::string("\xFF\xD8\xFF\xFE\x00\x07other", 10));
  EXPECT_THROW(writeImage(img, {0, 0, 0}, j, false), OutputError);
  EXPECT_EQ(others(dir, "").size(), 3u);  // no temp files left
}

TEST(ImageFile, ReplacesItsOwnFilesAndKeepsTheirMode) {
  test::TempDir dir;
  Image img(3, 3);
  std::string f = dir.file("frame.png");
  writeImage(img, {0, 0, 0}, f, false);
  fs::permissions(f, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  set(img, 1, 1, 0, 1, 0, 1);
  writeImage(img, {0, 0, 0}, f, false);  // brickray's own file: no --force needed
  EXPECT_EQ(png8(readPng(f), 1, 1, 1), 255);
  EXPECT_EQ(fs::status(f).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  // Its own JPEGs are recognised by their COM marker.
  std::string j = dir.file("frame.jpg");
  writeImage(img, {0, 0, 0}, j, false);
  writeImage(img, {0, 0, 0}, j, false);
  EXPECT_EQ(others(dir, "").size(), 2u);
}

TEST(ImageFile, UnwritablePlacesGiveOutputErrors) {
  test::TempDir dir;
  Image img(1, 1);
  std::string msg = messageOf<OutputError>([&] {
    writeImage(img, {0, 0, 0}, dir.file("missing/sub/a.png"), false);
  });
  EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
  std::string file = dir.write("plain", "x");
  msg = messageOf<OutputError>([&] { writeImage(img, {0, 0, 0}, file + "/a.png", false); });
  EXPECT_NE(msg.find("not a folder"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos);
  // /proc refuses new files even to root.
  EXPECT_THROW(writeImage(img, {0, 0, 0}, "/proc/brickray-test.png", false), OutputError);
  // A folder without write permission, tried as a user the bits apply to (root ignores them).
  fs::create_directory(dir.file("ro"));
  fs::permissions(dir.file("ro"), fs::perms::owner_read | fs::perms::owner_exec |
                                      fs::perms::group_read | fs::perms::group_exec |
                                      fs::perms::others_read | fs::perms::others_exec);
  EXPECT_TRUE(test::asUnprivilegedUser([&] {
    std::string m = messageOf<OutputError>([&] {
      writeImage(img, {0, 0, 0}, dir.file("ro/a.png"), false);
    });
    if (m.find("not writable") == std::string::npos)
      std::fprintf(stderr, "message: %s\n", m.c_str());
    return m.find("not writable") != std::string::npos;
  }));
  fs::permissions(dir.file("ro"), fs::perms::owner_all);
  EXPECT_TRUE(fs::is_empty(dir.file("ro")));
}

// Replacing a file keeps its permission bits only: a setuid/setgid/sticky bit of the old file
// must not pass to an image brickray wrote.
TEST(ImageFile, ReplacingKeepsPermissionBitsOnly) {
  test::TempDir dir;
  Image img(2, 2);
  std::string f = dir.file("a.png");
  writeImage(img, {0, 0, 0}, f, false);
  ASSERT_EQ(::chmod(f.c_str(), 06751 | S_ISVTX), 0);
  writeImage(img, {0, 0, 0}, f, false);
  struct stat st;
  ASSERT_EQ(::stat(f.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0751u);
}

// A new file's mode is 0666 less the umask, like any new file.
TEST(ImageFile, NewFilesHonourTheUmask) {
  test::TempDir dir;
  Image img(2, 2);
  for (mode_t mask : {mode_t(022), mode_t(027), mode_t(077)}) {
    mode_t old = ::umask(mask);
    std::string f = dir.file(std::to_string(mask) + ".jpg");
    writeImage(img, {0, 0, 0}, f, false);
    ::umask(old);
    struct stat st;
    ASSERT_EQ(::stat(f.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0666u & ~mask) << "umask " << std::oct << mask;
  }
}

TEST(ImageFile, ReadPngConvertsEveryFlavourToPremultipliedRgba) {
  test::TempDir dir;
  // Straight RGBA (200, 100, 0, 128) reads back premultiplied by 128/255; grey 8-bit expands.
  auto writeSimple = [&](const std::string& name, png_uint_32 format,
                         const std::vector<unsigned char>& px, int w) {
    png_image pi;
    std::memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    pi.width = png_uint_32(w);
    pi.height = 1;
    pi.format = format;
    std::string f = dir.file(name);
    EXPECT_TRUE(png_image_write_to_file(&pi, f.c_str(), 0, px.data(), 0, nullptr));
    return f;
  };
  Image rgba = readPng(writeSimple("rgba.png", PNG_FORMAT_RGBA, {200, 100, 0, 128}, 1));
  EXPECT_NEAR(rgba.pixel(0, 0)[0], 200 / 255.f * 128 / 255.f, 1e-6);
  EXPECT_NEAR(rgba.pixel(0, 0)[1], 100 / 255.f * 128 / 255.f, 1e-6);
  EXPECT_NEAR(rgba.pixel(0, 0)[3], 128 / 255.f, 1e-6);
  Image grey = readPng(writeSimple("grey.png", PNG_FORMAT_GRAY, {0, 51, 255}, 3));
  EXPECT_EQ(grey.width, 3);
  EXPECT_NEAR(grey.pixel(1, 0)[0], 0.2f, 1e-6);
  EXPECT_NEAR(grey.pixel(1, 0)[2], 0.2f, 1e-6);
  EXPECT_EQ(grey.pixel(2, 0)[3], 1);
  // Not a PNG, or no file: InputError naming the file.
  std::string junk = dir.write("junk.png", "GIF89a....");
  EXPECT_NE(messageOf<InputError>([&] { readPng(junk); }).find(junk), std::string::npos);
  EXPECT_THROW(readPng(dir.file("none.png")), InputError);
}

}  // namespace
}  // namespace br

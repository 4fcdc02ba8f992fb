// brickray serve's JPEGs in parts: each part a JPEG of its rows, the parts one after another,
// and the picture they make together the one JPEG of the whole would be (the parts' 8x8 blocks and
// 2x2 chroma cells lie where the whole picture's do); converted and encoded a part at a time, the
// same bytes as converted first.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>
#include <turbojpeg.h>

#include <cstdlib>
#include <random>

#include <mutex>
#include <set>

#include "core/Image.h"
#include "deliver/ImageFile.h"
#include "deliver/JpegEncoder.h"

namespace br {
namespace {

std::vector<unsigned char> decode(const unsigned char* data, size_t n, int& w, int& h) {
  tjhandle d = tjInitDecompress();
  int sub = 0, space = 0;
  EXPECT_EQ(tjDecompressHeader3(d, data, static_cast<unsigned long>(n), &w, &h, &sub, &space), 0);
  std::vector<unsigned char> rgb(size_t(w) * size_t(h) * 3);
  EXPECT_EQ(tjDecompress2(d, data, static_cast<unsigned long>(n), rgb.data(), w, 0, h, TJPF_RGB,
                          TJFLAG_ACCURATEDCT),
            0);
  tjDestroy(d);
  return rgb;
}

// A smooth picture with an edge, as a rendering is (noise would make every comparison loose).
std::vector<unsigned char> picture(int w, int h) {
  std::vector<unsigned char> rgb(size_t(w) * size_t(h) * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < 3; ++k)
        rgb[(size_t(y) * size_t(w) + size_t(x)) * 3 + size_t(k)] = static_cast<unsigned char>(
            x * 120 / w + y * 40 / h + k * 30 + (x > w / 3 && y > h / 2 ? 60 : 0));
  return rgb;
}

TEST(JpegEncoder, PartsStackToTheWholePicture) {
  const int sizes[][2] = {{64, 16}, {100, 47}, {301, 200}, {1024, 933}, {37, 15}};
  for (const auto& wh : sizes) {
    const int w = wh[0], h = wh[1];
    const std::vector<unsigned char> rgb = picture(w, h);
    JpegEncoder enc;
    int ww = 0, hh = 0;
    const std::vector<unsigned char> whole = [&] {
      const std::vector<unsigned char>& b = enc.encode(rgb, w, h, 95);
      return decode(b.data(), b.size(), ww, hh);
    }();
    ASSERT_EQ(ww, w);
    ASSERT_EQ(hh, h);
    for (int asked : {1, 2, 4, 7, 100}) {
      std::vector<JpegPart> parts;
      const std::vector<unsigned char> bytes = enc.encode(rgb, w, h, 95, asked, &parts);
      ASSERT_FALSE(parts.empty());
      EXPECT_LE(int(parts.size()), std::max(1, asked));
      size_t at = 0;
      int y = 0;
      std::vector<unsigned char> stacked;
      for (size_t k = 0; k < parts.size(); ++k) {
        if (k + 1 < parts.size()) {
          EXPECT_EQ(parts[k].rows % 16, 0) << w << "x" << h;
        }
        int pw = 0, ph = 0;
        const std::vector<unsigned char> p = decode(bytes.data() + at, parts[k].bytes, pw, ph);
        EXPECT_EQ(pw, w);
        EXPECT_EQ(ph, parts[k].rows);
        stacked.insert(stacked.end(), p.begin(), p.end());
        at += parts[k].bytes, y += parts[k].rows;
      }
      EXPECT_EQ(at, bytes.size());
      ASSERT_EQ(y, h);
      // Against the one JPEG of the whole: the same blocks, so the same values except where the
      // decoder's smooth chroma upsampling reads across a part's edge (the row on each side):
      // measured at most 0.025 levels on average over these sizes, 0.1 allowed; parts cut at any
      // other row move whole blocks' quantisation. Against the source: JPEG at 95 on a smooth
      // picture is within 0.8-2.4 levels on average here, 3 allowed.
      double diffWhole = 0, diffSource = 0;
      for (size_t i = 0; i < rgb.size(); ++i) {
        diffWhole += std::abs(int(stacked[i]) - int(whole[i]));
        diffSource += std::abs(int(stacked[i]) - int(rgb[i]));
      }
      const double n = double(rgb.size());
      EXPECT_LT(diffWhole / n, parts.size() == 1 ? 1e-9 : 0.1) << w << "x" << h << " " << asked;
      EXPECT_LT(diffSource / n, 3.0) << w << "x" << h << " " << asked;
    }
  }
}

TEST(JpegEncoder, PartsDoNotDependOnTheThreads) {
  const std::vector<unsigned char> rgb = picture(640, 480);
  JpegEncoder a, b;
  std::vector<JpegPart> pa, pb;
  const std::vector<unsigned char> many = a.encode(rgb, 640, 480, 90, 4, &pa);
  std::vector<unsigned char> one;
  tbb::task_arena(1).execute([&] { one = b.encode(rgb, 640, 480, 90, 4, &pb); });
  EXPECT_EQ(many, one);
  ASSERT_EQ(pa.size(), 4u);
  EXPECT_EQ(pa[0].rows, 128);
  EXPECT_EQ(pa[3].rows, 96);
}

// brickray serve's frames: each part's rows converted from the float image (finalRgbRows) by the
// task that then encodes them. Exact: the same RGB as finalRgb and the same JPEG bytes as
// converting the whole picture first, each row filled exactly once, with 2 threads and with 1.
TEST(JpegEncoder, FilledPartByPartIsTheConvertedPicture) {
  const int w = 301, h = 933;
  Image img(w, h);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (float& v : img.rgba) v = u(rng);
  const std::array<float, 3> bg{0.1f, 0.2f, 0.3f};
  const std::vector<unsigned char> rgb = finalRgb(img, bg);
  JpegEncoder first, filled;
  std::vector<JpegPart> pa, pb;
  const std::vector<unsigned char> want = first.encode(rgb, w, h, 90, 4, &pa);
  for (int threads : {2, 1}) {
    std::vector<unsigned char> out(rgb.size(), 0);
    std::mutex m;
    std::multiset<int> rows;
    const std::vector<unsigned char> got = tbb::task_arena(threads).execute([&] {
      return filled.encode(out, w, h, 90, 4, &pb, [&](int y, int n) {
        finalRgbRows(img, bg, out, y, n);
        std::lock_guard<std::mutex> lock(m);
        for (int r = y; r < y + n; ++r) rows.insert(r);
      });
    });
    EXPECT_EQ(got, want) << threads;
    EXPECT_EQ(out, rgb) << threads;
    ASSERT_EQ(rows.size(), size_t(h));
    EXPECT_EQ(std::set<int>(rows.begin(), rows.end()).size(), size_t(h));  // each row once
    ASSERT_EQ(pb.size(), pa.size());
    for (size_t k = 0; k < pa.size(); ++k)
      EXPECT_TRUE(pa[k].rows == pb[k].rows && pa[k].bytes == pb[k].bytes);
  }
}

}  // namespace
}  // namespace br

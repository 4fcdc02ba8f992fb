// PNG via libpng, JPEG via libjpeg(-turbo), written through an OutputFile (temporary + rename).
// libpng and libjpeg report errors by longjmp: the encoder functions below hold only plain C
// locals between setjmp and the library calls, so a jump never skips a C++ destructor.
#include "deliver/ImageFile.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

// clang-format off
#include <png.h>
#include <zlib.h>
#include <jpeglib.h>
// clang-format on

#include "core/Error.h"
#include "core/FileCheck.h"
#include "deliver/OutputFile.h"

namespace br {
namespace {

constexpr char kMark[] = "brickray";  // PNG tEXt Software value, JPEG COM text
constexpr int kJpegQuality = 95;

enum class Format { Png, Jpeg };

Format formatOf(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".png") return Format::Png;
  if (ext == ".jpg" || ext == ".jpeg") return Format::Jpeg;
  throw UsageError("cannot write \"" + path +
                   "\": the image file name must end in .png, .jpg or "
                   ".jpeg.");
}

// ------------------------------------------------------------------ brickray's mark

bool pngHasMark(std::ifstream& in) {
  // Chunks up to the first IDAT: brickray writes its tEXt chunk before the image data.
  for (;;) {
    unsigned char head[8];
    if (!in.read(reinterpret_cast<char*>(head), 8)) return false;
    uint32_t len =
        (uint32_t(head[0]) << 24) | (uint32_t(head[1]) << 16) | (uint32_t(head[2]) << 8) | head[3];
    std::string type(reinterpret_cast<char*>(head + 4), 4);
    if (type == "IDAT" || type == "IEND" || len > (1u << 20)) return false;
    std::string data(len, '\0');
    if (!in.read(data.data(), len) || !in.ignore(4)) return false;  // data, CRC
    if (type == "tEXt" && data.compare(0, 9, std::string("Software\0", 9)) == 0 &&
        data.compare(9, std::string::npos, kMark) == 0)
      return true;
  }
}

bool jpegHasMark(std::ifstream& in) {
  // Marker segments up to the start of scan; a COM segment holding exactly brickray's mark.
  for (;;) {
    int c = in.get();
    if (c != 0xFF) return false;
    while ((c = in.get()) == 0xFF) {
    }
    if (c == EOF || c == 0xDA || c == 0xD9) return false;
    if (c == 0x01 || (c >= 0xD0 && c <= 0xD7)) continue;  // markers without a length
    int hi = in.get(), lo = in.get();
    if (hi == EOF || lo == EOF || ((hi << 8) | lo) < 2) return false;
    std::string data(size_t((hi << 8) | lo) - 2, '\0');
    if (!in.read(data.data(), std::streamsize(data.size()))) return false;
    if (c == 0xFE && data == kMark) return true;
  }
}

}  // namespace

bool writtenByBrickray(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char sig[8] = {};
  if (!in.read(reinterpret_cast<char*>(sig), 2)) return false;
  if (sig[0] == 0xFF && sig[1] == 0xD8) return jpegHasMark(in);
  if (!in.read(reinterpret_cast<char*>(sig + 2), 6) || png_sig_cmp(sig, 0, 8) != 0) return false;
  return pngHasMark(in);
}

namespace {

// ------------------------------------------------------------------ encoders

struct PngError {
  char message[256] = "unknown libpng error";
};
void pngOnError(png_structp png, png_const_charp msg) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(e->message, sizeof e->message, "%s", msg);
  png_longjmp(png, 1);
}
void pngOnWarning(png_structp, png_const_charp) {}

// Appends libpng's output to a std::vector<unsigned char> reserved large enough beforehand.
void pngToMemory(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}
void pngFlush(png_structp) {}

// Returns false with err filled on failure. Plain C locals only (see the file comment). Writes
// to f, or to `memory` (at zlib's fastest level: the stills of brickray serve) when f is null.
// With f null, `memory` receives the file and idat/idatBytes is its zlib stream of the filtered
// rows, compressed beforehand (deflatedRows): libpng writes the chunks around it, and `rows` is
// not read.
bool encodePng(FILE* f, std::vector<unsigned char>* memory, png_bytep* rows, int w, int h,
               const unsigned char* idat, size_t idatBytes, PngError& err) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, pngOnError, pngOnWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  if (f) {
    png_init_io(png, f);
  } else {
    png_set_write_fn(png, memory, pngToMemory, pngFlush);
  }
  png_set_IHDR(png, info, png_uint_32(w), png_uint_32(h), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_text text;
  std::memset(&text, 0, sizeof text);
  text.compression = PNG_TEXT_COMPRESSION_NONE;
  text.key = const_cast<char*>("Software");
  text.text = const_cast<char*>(kMark);
  png_set_text(png, info, &text, 1);
  png_write_info(png, info);
  if (f) {
    png_write_image(png, rows);
    png_write_end(png, nullptr);
  } else {  // the image data as one IDAT chunk, then the end (png_write_end wants its own rows)
    png_write_chunk(png, reinterpret_cast<png_const_bytep>("IDAT"), idat, idatBytes);
    png_write_chunk(png, reinterpret_cast<png_const_bytep>("IEND"), nullptr, 0);
  }
  png_destroy_write_struct(&png, &info);
  return true;
}

// A PNG's zlib stream of rgb's rows, each with the Sub filter (no per-row filter search), made
// as pigz makes gzip files: strips of rows deflated independently and in parallel (level 1,
// zlib's run-length strategy, so no match reaches back past a strip), each but the last ended
// by a sync flush so that the raw streams concatenate, the Adler-32s combined. The strips do not
// depend on the thread count: the bytes are the same on every machine.
std::vector<unsigned char> deflatedRows(const unsigned char* rgb, int w, int h) {
  constexpr int kStripRows = 64;
  const size_t rowBytes = size_t(w) * 3 + 1;
  const int strips = (h + kStripRows - 1) / kStripRows;
  const size_t n = static_cast<size_t>(strips);
  std::vector<std::vector<unsigned char>> parts(n);
  std::vector<uLong> adlers(n);
  std::vector<int> failed(n, 0);
  tbb::parallel_for(0, strips, [&](int k) {
    const int y0 = k * kStripRows, y1 = std::min(h, y0 + kStripRows);
    std::vector<unsigned char> filtered(rowBytes * size_t(y1 - y0));
    for (int y = y0; y < y1; ++y) {
      const unsigned char* in = rgb + size_t(y) * size_t(w) * 3;
      unsigned char* out = filtered.data() + size_t(y - y0) * rowBytes;
      out[0] = PNG_FILTER_VALUE_SUB;
      for (size_t i = 0; i < size_t(w) * 3; ++i)
        out[1 + i] = static_cast<unsigned char>(in[i] - (i >= 3 ? in[i - 3] : 0));
    }
    z_stream z{};
    if (deflateInit2(&z, 1, Z_DEFLATED, -15, 8, Z_RLE) != Z_OK) {
      failed[size_t(k)] = 1;
      return;
    }
    std::vector<unsigned char>& part = parts[size_t(k)];
    part.resize(deflateBound(&z, uLong(filtered.size())) + 64);
    z.next_in = filtered.data(), z.avail_in = uInt(filtered.size());
    z.next_out = part.data(), z.avail_out = uInt(part.size());
    const bool last = k == strips - 1;
    const int rc = deflate(&z, last ? Z_FINISH : Z_SYNC_FLUSH);
    if ((last ? rc != Z_STREAM_END : rc != Z_OK) || z.avail_in != 0 || z.avail_out == 0)
      failed[size_t(k)] = 1;
    part.resize(part.size() - z.avail_out);
    deflateEnd(&z);
    adlers[size_t(k)] = adler32(adler32(0, nullptr, 0), filtered.data(), uInt(filtered.size()));
  });
  if (std::find(failed.begin(), failed.end(), 1) != failed.end())
    throw OutputError("the PNG could not be encoded: zlib's deflate failed");
  std::vector<unsigned char> z{0x78, 0x01};  // deflate, 32 KiB window, fastest level, no dictionary
  uLong adler = adler32(0, nullptr, 0);
  for (int k = 0; k < strips; ++k) {
    z.insert(z.end(), parts[size_t(k)].begin(), parts[size_t(k)].end());
    const int rows = std::min(h, (k + 1) * kStripRows) - k * kStripRows;
    adler = adler32_combine(adler, adlers[size_t(k)], z_off_t(rowBytes * size_t(rows)));
  }
  for (int b = 3; b >= 0; --b) z.push_back(static_cast<unsigned char>(adler >> (8 * b)));
  return z;
}

struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};
void jpegOnError(j_common_ptr cinfo) {
  auto* e = reinterpret_cast<JpegError*>(cinfo->err);
  cinfo->err->format_message(cinfo, e->message);
  std::longjmp(e->jump, 1);
}
void jpegOnMessage(j_common_ptr) {}

bool encodeJpeg(FILE* f, const unsigned char* rgb, int w, int h, JpegError& err) {
  jpeg_compress_struct cinfo;
  std::memset(&cinfo, 0, sizeof cinfo);
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = jpegOnError;
  err.mgr.output_message = jpegOnMessage;
  if (setjmp(err.jump)) {
    jpeg_destroy_compress(&cinfo);
    return false;
  }
  jpeg_create_compress(&cinfo);
  jpeg_stdio_dest(&cinfo, f);
  cinfo.image_width = JDIMENSION(w);
  cinfo.image_height = JDIMENSION(h);
  cinfo.input_components = 3;
  cinfo.in_color_space = JCS_RGB;
  jpeg_set_defaults(&cinfo);
  jpeg_set_quality(&cinfo, kJpegQuality, TRUE);
  jpeg_start_compress(&cinfo, TRUE);
  jpeg_write_marker(&cinfo, JPEG_COM, reinterpret_cast<const JOCTET*>(kMark),
                    unsigned(std::strlen(kMark)));
  while (cinfo.next_scanline < cinfo.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(rgb + size_t(cinfo.next_scanline) * size_t(w) * 3);
    jpeg_write_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_compress(&cinfo);
  jpeg_destroy_compress(&cinfo);
  return true;
}

// ------------------------------------------------------------------ 8-bit levels

// Rounds half away from zero as std::lround(v * 255.0f) does, without its library call (which
// kept the loop below from being vectorised: 6-17 ms for a 1024x933 frame on one thread): for
// 0 <= x < 255, x + 0.5 in double is exact, so truncating it is lround's result.
inline unsigned char to8(float v) {
  if (!(v > 0)) return 0;  // also NaN
  if (v >= 1) return 255;
  return static_cast<unsigned char>(static_cast<int>(double(v * 255.0f) + 0.5));
}

}  // namespace

std::vector<unsigned char> finalRgb(const Image& img, const std::array<float, 3>& background) {
  std::vector<unsigned char> rgb;
  finalRgb(img, background, rgb);
  return rgb;
}

namespace {

// Pixels [p0, p1) of the final RGB, as finalRgb converts them.
void finalPixels(const Image& img, const std::array<float, 3>& background, unsigned char* rgb,
                 size_t p0, size_t p1) {
  for (size_t p = p0; p != p1; ++p) {
    const float* c = img.rgba.data() + p * 4;
    float a = std::isfinite(c[3]) ? std::clamp(c[3], 0.0f, 1.0f) : 1.0f;
    for (int k = 0; k < 3; ++k)
      rgb[p * 3 + size_t(k)] = to8(c[k] + (1 - a) * background[size_t(k)]);
  }
}

}  // namespace

void finalRgb(const Image& img, const std::array<float, 3>& background,
              std::vector<unsigned char>& rgb) {
  // The background is applied here and nowhere else: partial and composited images stay
  // premultiplied and transparent where nothing was hit.
  rgb.resize(size_t(img.width) * size_t(img.height) * 3);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, size_t(img.width) * size_t(img.height), 1 << 16),
                    [&](const tbb::blocked_range<size_t>& r) {
                      finalPixels(img, background, rgb.data(), r.begin(), r.end());
                    });
}

void finalRgbRows(const Image& img, const std::array<float, 3>& background,
                  std::vector<unsigned char>& rgb, int y0, int rows) {
  BR_CHECK_EQ(rgb.size(), size_t(img.width) * size_t(img.height) * 3);
  BR_CHECK(y0 >= 0 && rows >= 0 && y0 + rows <= img.height);
  const size_t w = size_t(img.width);
  finalPixels(img, background, rgb.data(), size_t(y0) * w, size_t(y0 + rows) * w);
}

std::vector<unsigned char> pngBytes(const std::vector<unsigned char>& rgb, int width, int height) {
  BR_CHECK_EQ(rgb.size(), size_t(width) * size_t(height) * 3);
  const std::vector<unsigned char> idat = deflatedRows(rgb.data(), width, height);
  std::vector<unsigned char> out;
  out.reserve(idat.size() + 4096);  // the chunks around it: never reallocated inside libpng
  PngError err;
  if (!encodePng(nullptr, &out, nullptr, width, height, idat.data(), idat.size(), err))
    throw OutputError(std::string("the PNG could not be encoded: ") + err.message);
  return out;
}

void checkImagePath(const std::string& path, bool force) {
  formatOf(path);
  requireWritableOutput(path, "the image", force, writtenByBrickray);
}

void writeImage(const Image& img, const std::array<float, 3>& background, const std::string& path,
                bool force) {
  Format format = formatOf(path);
  BR_CHECK(img.width > 0 && img.height > 0);
  BR_CHECK_EQ(img.rgba.size(), size_t(img.width) * size_t(img.height) * 4);

  checkImagePath(path, force);

  std::vector<unsigned char> rgb = finalRgb(img, background);
  OutputFile tmp(path, "the image");
  if (format == Format::Png) {
    std::vector<png_bytep> rows(size_t(img.height));
    for (int y = 0; y < img.height; ++y) rows[size_t(y)] = rgb.data() + size_t(y) * img.width * 3;
    PngError err;
    if (!encodePng(tmp.file(), nullptr, rows.data(), img.width, img.height, nullptr, 0, err))
      tmp.fail(err.message);
  } else {
    JpegError err;
    std::snprintf(err.message, sizeof err.message, "unknown libjpeg error");
    if (!encodeJpeg(tmp.file(), rgb.data(), img.width, img.height, err)) tmp.fail(err.message);
  }
  tmp.commit();
}

ImageLevels readPngLevels(const std::string& path) {
  // libpng's simplified API converts every PNG flavour to 8-bit straight RGBA.
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError("cannot read PNG \"" + path + "\": " + std::strerror(errno) + ".");
    unsigned char sig[8] = {};
    if (!in.read(reinterpret_cast<char*>(sig), 8) || png_sig_cmp(sig, 0, 8) != 0)
      throw InputError("\"" + path + "\" is not a PNG file.");
  }
  png_image pi;
  std::memset(&pi, 0, sizeof pi);
  pi.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&pi, path.c_str()))
    throw InputError("cannot read PNG \"" + path + "\": " + pi.message + ".");
  pi.format = PNG_FORMAT_RGBA;
  ImageLevels img;
  img.width = int(pi.width), img.height = int(pi.height);
  img.rgba.resize(PNG_IMAGE_SIZE(pi));
  if (!png_image_finish_read(&pi, nullptr, img.rgba.data(), 0, nullptr)) {
    std::string msg = pi.message;
    png_image_free(&pi);
    throw InputError("cannot read PNG \"" + path + "\": " + msg + ".");
  }
  return img;
}

Image readPng(const std::string& path) {
  ImageLevels levels = readPngLevels(path);
  Image img(levels.width, levels.height);
  const std::vector<uint8_t>& buf = levels.rgba;
  for (size_t i = 0; i < buf.size(); i += 4) {
    float a = buf[i + 3] / 255.0f;
    for (int k = 0; k < 3; ++k) img.rgba[i + size_t(k)] = buf[i + size_t(k)] / 255.0f * a;
    img.rgba[i + 3] = a;
  }
  return img;
}

}  // namespace br

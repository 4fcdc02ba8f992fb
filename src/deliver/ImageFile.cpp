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
bool encodePng(FILE* f, std::vector<unsigned char>* memory, png_bytep* rows, int w, int h,
               PngError& err) {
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
    // Speed over size: the Sub filter alone (no per-row filter search) and zlib's run-length
    // strategy at level 1 encode a 1024x933 still several times faster than the defaults.
    png_set_write_fn(png, memory, pngToMemory, pngFlush);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_level(png, 1);
    png_set_compression_strategy(png, Z_RLE);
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
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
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

unsigned char to8(float v) {
  if (!(v > 0)) return 0;  // also NaN
  if (v >= 1) return 255;
  return static_cast<unsigned char>(std::lround(v * 255.0f));
}

}  // namespace

std::vector<unsigned char> finalRgb(const Image& img, const std::array<float, 3>& background) {
  // The background is applied here and nowhere else: partial and composited images stay
  // premultiplied and transparent where nothing was hit.
  std::vector<unsigned char> rgb(size_t(img.width) * size_t(img.height) * 3);
  for (size_t p = 0; p < size_t(img.width) * size_t(img.height); ++p) {
    const float* c = img.rgba.data() + p * 4;
    float a = std::isfinite(c[3]) ? std::clamp(c[3], 0.0f, 1.0f) : 1.0f;
    for (int k = 0; k < 3; ++k)
      rgb[p * 3 + size_t(k)] = to8(c[k] + (1 - a) * background[size_t(k)]);
  }
  return rgb;
}

std::vector<unsigned char> pngBytes(const std::vector<unsigned char>& rgb, int width, int height) {
  BR_CHECK_EQ(rgb.size(), size_t(width) * size_t(height) * 3);
  std::vector<png_bytep> rows(static_cast<size_t>(height));
  for (int y = 0; y < height; ++y)
    rows[size_t(y)] = const_cast<png_bytep>(rgb.data()) + size_t(y) * width * 3;
  std::vector<unsigned char> out;
  // Never reallocated inside libpng: an RGB PNG at level 1 stays below raw + filter bytes + zlib's
  // block overhead (5 bytes per 16 KiB block) + the chunks.
  out.reserve(rgb.size() + size_t(height) + rgb.size() / 1024 + 4096);
  PngError err;
  if (!encodePng(nullptr, &out, rows.data(), width, height, err))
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
    if (!encodePng(tmp.file(), nullptr, rows.data(), img.width, img.height, err))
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

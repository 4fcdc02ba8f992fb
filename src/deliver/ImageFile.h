// Writing the final image to PNG or JPEG (and reading PNGs back for tests and image comparison).
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/Image.h"

namespace br {

// Applies the background once (out = C + (1 - A) * bg, C premultiplied), rounds to 8 bits and
// writes an opaque RGB PNG or JPEG chosen by the extension (.png, .jpg, .jpeg, any case; else
// UsageError). The file is written to a temporary file in the same folder and renamed into
// place, so a failed write never leaves a partial file. An existing file is replaced only when
// `force` is set or brickray wrote it (PNG tEXt Software=brickray, JPEG COM "brickray"); a
// folder is never replaced. Failures throw OutputError.
void writeImage(const Image& img, const std::array<float, 3>& background, const std::string& path,
                bool force);

// The final image's 8-bit opaque RGB, row 0 on top: the background applied once (out = C + (1 -
// A) * bg) and rounded, exactly as writeImage writes it.
std::vector<unsigned char> finalRgb(const Image& img, const std::array<float, 3>& background);
// The same into `rgb`, whose memory is reused when it is large enough (brickray serve converts
// every frame into one buffer: a fresh 2.8 MB buffer a frame is 700 pages to fault in).
void finalRgb(const Image& img, const std::array<float, 3>& background,
              std::vector<unsigned char>& rgb);
// Rows [y0, y0 + rows) of the same into `rgb`, already sized for the whole picture, on the
// calling thread (brickray serve converts each JPEG part's rows just before encoding them).
void finalRgbRows(const Image& img, const std::array<float, 3>& background,
                  std::vector<unsigned char>& rgb, int y0, int rows);
// That RGB as a PNG file's bytes in memory (brickray serve's stills). OutputError on failure.
std::vector<unsigned char> pngBytes(const std::vector<unsigned char>& rgb, int width, int height);

// The checks writeImage makes before writing (extension, folder, foreign file), for callers
// that want to fail before spending a render on an image that cannot be written.
void checkImagePath(const std::string& path, bool force);

// A PNG's own 8-bit levels: straight (not premultiplied) RGBA, 4 bytes a pixel, row 0 on top.
struct ImageLevels {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;
};
// Reads any PNG as its 8-bit RGBA levels (alpha 255 where the file has none). InputError on
// failure.
ImageLevels readPngLevels(const std::string& path);
// The same as premultiplied float RGBA.
Image readPng(const std::string& path);

// True when `path` is a PNG or JPEG that carries brickray's mark.
bool writtenByBrickray(const std::string& path);

}  // namespace br

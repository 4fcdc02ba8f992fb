// Frames of brickray serve as JPEG, through libjpeg-turbo's TurboJPEG API (its SIMD colour
// conversion and DCT: a 1024x933 frame encodes in a few milliseconds), optionally as several
// JPEGs of consecutive rows encoded in parallel, which a browser also decodes in parallel.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace br {

// One JPEG of a picture encoded in parts: `rows` consecutive rows, `bytes` long.
struct JpegPart {
  int rows = 0;
  size_t bytes = 0;
};

// One encoder per calling thread (it owns a TurboJPEG handle per part, and a handle is not
// thread-safe); it keeps its buffers between frames. OutputError on failure.
class JpegEncoder {
 public:
  JpegEncoder() = default;
  ~JpegEncoder();
  JpegEncoder(const JpegEncoder&) = delete;
  JpegEncoder& operator=(const JpegEncoder&) = delete;
  // Encodes 8-bit RGB (row 0 on top) at `quality` (1..100, 4:2:0 chroma) as `parts` JPEGs of
  // consecutive rows, one after another in the returned bytes (valid until the next call), the
  // parts in parallel on the caller's oneTBB arena. Every part but the last has a multiple of 16
  // rows, so that the 8x8 blocks and the 2x2 chroma cells lie where one JPEG of the whole
  // picture has them; parts beyond what that allows are dropped. `layout`, if given, receives
  // each part's rows and bytes. `fill`, if given, first writes each part's rows of `rgb` (sized
  // width x height x 3 by the caller): fill(y, rows) on the thread that then encodes those rows,
  // so that a picture is converted and encoded in one pass, a part at a time, while it is in the
  // core's cache (several parts' fills may run at once).
  const std::vector<unsigned char>& encode(const std::vector<unsigned char>& rgb, int width,
                                           int height, int quality, int parts = 1,
                                           std::vector<JpegPart>* layout = nullptr,
                                           const std::function<void(int y, int rows)>& fill = {});

 private:
  std::vector<void*> handles_;  // tjhandle, one per part
  std::vector<std::vector<unsigned char>> partOut_;
  std::vector<unsigned char> out_;
};

}  // namespace br

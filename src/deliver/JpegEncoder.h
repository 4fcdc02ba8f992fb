// Interactive frames of brickray serve as JPEG, through libjpeg-turbo's TurboJPEG API (its SIMD
// colour conversion and DCT: a 1024x933 frame encodes in a few milliseconds).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace br {

// One encoder per thread (a TurboJPEG handle is not thread-safe); it keeps its output buffer
// between frames. OutputError on failure.
class JpegEncoder {
 public:
  JpegEncoder();
  ~JpegEncoder();
  JpegEncoder(const JpegEncoder&) = delete;
  JpegEncoder& operator=(const JpegEncoder&) = delete;
  // Encodes 8-bit RGB (row 0 on top) at `quality` (1..100, 4:2:0 chroma); the bytes stay valid
  // until the next call.
  const std::vector<unsigned char>& encode(const std::vector<unsigned char>& rgb, int width,
                                           int height, int quality);

 private:
  void* handle_ = nullptr;  // tjhandle
  std::vector<unsigned char> out_;
};

}  // namespace br

// TurboJPEG compression into a buffer sized once per image size (TJFLAG_NOREALLOC).
#include "deliver/JpegEncoder.h"

#include <turbojpeg.h>

#include <string>

#include "core/Error.h"

namespace br {

JpegEncoder::JpegEncoder() : handle_(tjInitCompress()) {
  if (!handle_) throw OutputError("TurboJPEG could not start a JPEG encoder.");
}

JpegEncoder::~JpegEncoder() {
  tjDestroy(static_cast<tjhandle>(handle_));
}

const std::vector<unsigned char>& JpegEncoder::encode(const std::vector<unsigned char>& rgb,
                                                      int width, int height, int quality) {
  BR_CHECK_EQ(rgb.size(), size_t(width) * size_t(height) * 3);
  // tjBufSize is the worst case for this size and subsampling, so the library never reallocates.
  out_.resize(tjBufSize(width, height, TJSAMP_420));
  unsigned char* dst = out_.data();
  unsigned long size = out_.size();
  if (tjCompress2(static_cast<tjhandle>(handle_), rgb.data(), width, 0, height, TJPF_RGB, &dst,
                  &size, TJSAMP_420, quality, TJFLAG_NOREALLOC | TJFLAG_FASTDCT) != 0)
    throw OutputError(std::string("the JPEG could not be encoded: ") +
                      tjGetErrorStr2(static_cast<tjhandle>(handle_)));
  out_.resize(size);
  return out_;
}

}  // namespace br

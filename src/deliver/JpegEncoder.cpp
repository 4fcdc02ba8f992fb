// TurboJPEG compression into buffers sized once per part size (TJFLAG_NOREALLOC), the parts on
// oneTBB's threads, each with its own handle (and, given a fill, its rows written first by the
// task that encodes them).
#include "deliver/JpegEncoder.h"

#include <tbb/parallel_for.h>
#include <turbojpeg.h>

#include <algorithm>
#include <cstring>
#include <string>

#include "core/Error.h"

namespace br {

JpegEncoder::~JpegEncoder() {
  for (void* h : handles_) tjDestroy(static_cast<tjhandle>(h));
}

const std::vector<unsigned char>& JpegEncoder::encode(
    const std::vector<unsigned char>& rgb, int width, int height, int quality, int parts,
    std::vector<JpegPart>* layout, const std::function<void(int y, int rows)>& fill) {
  BR_CHECK_EQ(rgb.size(), size_t(width) * size_t(height) * 3);
  // Rows per part: a multiple of 16 (the 4:2:0 MCU), the last part takes the rest.
  parts = std::clamp(parts, 1, std::max(1, height / 16));
  const int rowsPer = parts == 1 ? height : ((height + parts - 1) / parts + 15) / 16 * 16;
  parts = (height + rowsPer - 1) / rowsPer;
  while (handles_.size() < size_t(parts)) {
    void* h = tjInitCompress();
    if (!h) throw OutputError("TurboJPEG could not start a JPEG encoder.");
    handles_.push_back(h);
  }
  partOut_.resize(std::max(partOut_.size(), size_t(parts)));
  std::vector<int> failed(size_t(parts), 0);
  tbb::parallel_for(0, parts, [&](int k) {
    const int y0 = k * rowsPer, rows = std::min(height, y0 + rowsPer) - y0;
    if (fill) fill(y0, rows);
    std::vector<unsigned char>& out = partOut_[size_t(k)];
    // tjBufSize is the worst case for this size and subsampling: the library never reallocates.
    out.resize(tjBufSize(width, rows, TJSAMP_420));
    unsigned char* dst = out.data();
    unsigned long size = out.size();
    if (tjCompress2(static_cast<tjhandle>(handles_[size_t(k)]),
                    rgb.data() + size_t(y0) * size_t(width) * 3, width, 0, rows, TJPF_RGB, &dst,
                    &size, TJSAMP_420, quality, TJFLAG_NOREALLOC | TJFLAG_FASTDCT) != 0) {
      failed[size_t(k)] = 1;
      return;
    }
    out.resize(size);
  });
  for (int k = 0; k < parts; ++k)
    if (failed[size_t(k)])
      throw OutputError(std::string("the JPEG could not be encoded: ") +
                        tjGetErrorStr2(static_cast<tjhandle>(handles_[size_t(k)])));
  out_.clear();
  if (layout) layout->clear();
  for (int k = 0; k < parts; ++k) {
    const std::vector<unsigned char>& p = partOut_[size_t(k)];
    out_.insert(out_.end(), p.begin(), p.end());
    if (layout) layout->push_back({std::min(height, (k + 1) * rowsPer) - k * rowsPer, p.size()});
  }
  return out_;
}

}  // namespace br

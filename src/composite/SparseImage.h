// Sparse images on the wire: a rectangular region of a partial image as run-length
// (inactive count, active count, active pixels...) runs, as IceT's sparse images, so that
// inactive pixels (all four channels exactly 0) are never sent.
#pragma once
#include <cstdint>

#include "core/Communicator.h"
#include "core/Image.h"

namespace br {

// Frame layout (native byte order: every rank of one job runs on one architecture):
//   u32 magic 'BRSI' | u16 version | u16 kind | i32 x0, y0, x1, y1 | u64 payload length | payload
// Payload of kind kSparseRgba32f: runs covering the region's pixels in row-major order, each
//   u32 inactive | u32 active | active x 4 float32 (premultiplied RGBA)
// Runs continue across the region's rows, so a solid block costs one run per row, not per pixel.
constexpr uint32_t kSparseMagic = 0x49535242u;  // "BRSI" read as little-endian bytes
constexpr uint16_t kSparseVersion = 1;
constexpr uint16_t kSparseRgba32f = 1;
constexpr size_t kSparseHeaderBytes = 32;
constexpr size_t kSparseRunBytes = 8;
constexpr size_t kSparsePixelBytes = 16;

// A dense premultiplied RGBA buffer covering `rect`, rect.width() pixels a row; not owned.
struct PixelView {
  float* rgba = nullptr;
  Rect rect;
};
inline PixelView viewOf(PartialImage& p) {
  return {p.rgba.data(), p.rect};
}
inline PixelView viewOf(Image& im) {
  return {im.rgba.data(), {0, 0, im.width, im.height}};
}

inline bool isActive(const float* p) {
  return p[0] != 0.0f || p[1] != 0.0f || p[2] != 0.0f || p[3] != 0.0f;
}

// Encodes `src` over `region` (image coordinates). Pixels of the region outside src.rect count
// as inactive, so the region may overhang the partial image. The frame is sized exactly:
// kSparseHeaderBytes + kSparseRunBytes * runs + kSparsePixelBytes * active pixels. The frame is
// built in `reuse`'s memory where it is large enough.
struct SparseFrameInfo {
  Rect region;
  int64_t runs = 0;
  int64_t activePixels = 0;
};
// With `info`, it receives the frame's region, runs and active pixels.
Bytes encodeSparse(const PartialImage& src, const Rect& region, Bytes reuse = {},
                   SparseFrameInfo* info = nullptr);
// The same, built in the buffer `comm.spare(n)` gives once the frame's size n is known. (The
// largest spare, taken for a small frame, left a later large one to grow a fresh buffer: about
// one a frame in a P = 2 direct-send run.)
Bytes encodeSparse(const PartialImage& src, const Rect& region, Communicator& comm,
                   SparseFrameInfo* info = nullptr);

// Checks every field of a frame (magic, version, kind, region, payload length, that the runs
// cover the region exactly and the pixels fill the payload exactly); throws InternalError if not.
SparseFrameInfo inspectSparse(const Bytes& frame);

// Blends the frame's active pixels into dst: in front of what dst holds (inFront) or behind it.
// The frame's region must equal `expected` and lie inside dst.rect; a bad frame throws
// InternalError (having possibly blended the pixels before the fault). Returns the frame's
// region, runs and active pixels.
SparseFrameInfo blendSparse(const Bytes& frame, const Rect& expected, PixelView dst, bool inFront);

// The frame as a dense partial image over its region (inactive pixels transparent).
PartialImage decodeSparse(const Bytes& frame);

// Copies src's pixels over `r` (inside both src.rect and dst.rect) into dst.
void copyPixels(const PartialImage& src, PixelView dst, const Rect& r);

}  // namespace br

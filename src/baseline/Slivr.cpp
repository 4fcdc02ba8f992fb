// --renderer slivr: VisIt's RayCasting:SLIVR. One single-threaded rank per core; each brick is
// ray-cast into an image of its own (its screen rectangle, early termination per brick), and
// the images are composited by parallel direct send: rank r owns an equal strip of rows, every
// rank sends it the part of each brick image that falls in the strip, and r blends the pieces
// in visibility order before the strips are gathered on rank 0. Dense pieces, no encoding.
#include <algorithm>
#include <cstring>

#include "baseline/Baseline.h"
#include "baseline/BrickSampler.h"
#include "baseline/Strips.h"
#include "core/Clock.h"
#include "core/Error.h"

namespace br {
namespace baseline {
namespace {

constexpr int kPieceTag = 7103;
constexpr uint32_t kWireVersion = 1;

// Blends a ray's samples front to back into its pixel of the brick's image.
struct Caster {
  PartialImage& out;
  float tEnd;  // the ray stops once its transmittance is at most this (1 - ert; 0: never)
  float R = 0, G = 0, B = 0, T = 1;
  void begin(int, int) { R = G = B = 0, T = 1; }
  bool sample(float, const float c[4]) {
    R += T * c[0];
    G += T * c[1];
    B += T * c[2];
    T *= 1.0f - c[3];
    return T > tEnd;
  }
  void end(int px, int py) {
    float* o = out.pixel(px, py);
    o[0] = R, o[1] = G, o[2] = B, o[3] = 1.0f - T;
  }
};

// A piece on the wire: brick id and rectangle (5 int32), then its RGBA floats row by row. A
// message is {version, piece count} and its pieces.
struct PieceHeader {
  int32_t brick, x0, y0, x1, y1;
};

class Slivr final : public BaselineRenderer {
 public:
  std::string exchangeName() const override { return "direct-send"; }
  BaselineReport render(const BaselineFrame& f, Communicator& comm, Image& image) override;

 private:
  std::vector<float> directSend(const BaselineFrame& f, Communicator& comm, const Strips& s);

  std::vector<PartialImage> images_;  // one per brick of this rank, kept between frames
};

BaselineReport Slivr::render(const BaselineFrame& f, Communicator& comm, Image& image) {
  BaselineReport rep;
  const Camera& cam = *f.camera;
  const double ert = f.settings->ert;
  auto t = Clock::now();
  images_.resize(f.bricks->size());
  for (size_t i = 0; i < images_.size(); ++i) {
    const Brick& b = (*f.bricks)[i];
    BrickSampler s(b, *f.info, cam, *f.sampling, *f.settings);
    images_[i].brick = b.id;
    images_[i].reset(s.rect);
    Caster c{images_[i], ert >= 1 ? 0.0f : float(1 - ert)};
    rep.samples += castBrick(s, c);
  }
  rep.render = secondsSince(t);
  t = Clock::now();
  double ready = 0;  // wait: until the slowest rank's brick images are done
  comm.allreduceMax(&ready, 1);
  rep.wait = secondsSince(t);
  t = Clock::now();
  const uint64_t sent0 = comm.bytesSent();
  const Strips strips = equalStrips(cam.width, cam.height, comm.size());
  gatherStrips(comm, strips, directSend(f, comm, strips), cam.height, image);
  rep.bytesSent = double(comm.bytesSent() - sent0);
  rep.composite = secondsSince(t);
  return rep;
}

// Sends every rank the pieces of this rank's brick images in its strip (one message each, empty
// ones too, so every receiver knows how many to wait for; sends never wait, so no deadlock) and
// blends the pieces this rank receives into its strip, front to back.
std::vector<float> Slivr::directSend(const BaselineFrame& f, Communicator& comm, const Strips& s) {
  const int P = comm.size(), me = comm.rank();
  for (int r = 0; r < P; ++r) {
    Bytes m(8);
    uint32_t head[2] = {kWireVersion, 0};
    for (const PartialImage& im : images_) {
      const Rect piece = im.rect.intersect(s.rect(r));
      if (piece.empty()) continue;
      ++head[1];
      const PieceHeader h{im.brick, piece.x0, piece.y0, piece.x1, piece.y1};
      size_t at = m.size();
      m.resize(at + sizeof h + size_t(piece.area()) * 4 * sizeof(float));
      std::memcpy(m.data() + at, &h, sizeof h);
      at += sizeof h;
      const size_t rowBytes = size_t(piece.width()) * 4 * sizeof(float);
      for (int y = piece.y0; y < piece.y1; ++y, at += rowBytes)
        std::memcpy(m.data() + at, im.pixel(piece.x0, y), rowBytes);
    }
    std::memcpy(m.data(), head, 8);
    comm.send(r, kPieceTag, std::move(m));
  }
  // Receive every rank's pieces and order them front to back.
  struct Piece {
    int rank;  // visibility position of its brick
    Rect rect;
    const float* rgba;
  };
  std::vector<int> position(f.order.size());
  for (size_t i = 0; i < f.order.size(); ++i) position[size_t(f.order[i])] = int(i);
  std::vector<Bytes> got(static_cast<size_t>(P));
  std::vector<Piece> pieces;
  for (int r = 0; r < P; ++r) {
    got[size_t(r)] = comm.recv(r, kPieceTag);
    const Bytes& m = got[size_t(r)];
    uint32_t head[2];
    BR_CHECK(m.size() >= 8);
    std::memcpy(head, m.data(), 8);
    BR_CHECK_EQ(head[0], kWireVersion);
    size_t at = 8;
    for (uint32_t i = 0; i < head[1]; ++i) {
      PieceHeader h;
      BR_CHECK(at + sizeof h <= m.size());
      std::memcpy(&h, m.data() + at, sizeof h);
      at += sizeof h;
      const Rect rect{h.x0, h.y0, h.x1, h.y1};
      BR_CHECK(h.brick >= 0 && size_t(h.brick) < position.size());
      BR_CHECK(at + size_t(rect.area()) * 4 * sizeof(float) <= m.size());
      pieces.push_back(
          {position[size_t(h.brick)], rect, reinterpret_cast<const float*>(m.data() + at)});
      at += size_t(rect.area()) * 4 * sizeof(float);
    }
    BR_CHECK_EQ(at, m.size());
  }
  comm.flush();
  std::sort(pieces.begin(), pieces.end(),
            [](const Piece& a, const Piece& b) { return a.rank < b.rank; });
  // Front to back: out += (1 - out.a) * piece.
  const Rect mine = s.rect(me);
  std::vector<float> strip(size_t(mine.area()) * 4, 0.0f);
  for (const Piece& p : pieces)
    for (int y = p.rect.y0; y < p.rect.y1; ++y) {
      const float* src = p.rgba + size_t(y - p.rect.y0) * size_t(p.rect.width()) * 4;
      float* dst = strip.data() + (size_t(y - mine.y0) * size_t(mine.width()) + p.rect.x0) * 4;
      for (int x = 0; x < p.rect.width(); ++x, src += 4, dst += 4) {
        const float k = 1.0f - dst[3];
        for (int c = 0; c < 4; ++c) dst[c] += k * src[c];
      }
    }
  return strip;
}

}  // namespace

std::unique_ptr<BaselineRenderer> makeSlivr() {
  return std::make_unique<Slivr>();
}

}  // namespace baseline
}  // namespace br

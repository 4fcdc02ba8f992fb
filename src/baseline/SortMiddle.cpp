// --renderer sort-middle: VisIt's RayCasting:Compositing. Every rank extracts the classified
// samples of its bricks on the global lattice (every lattice point: the extractor does not know
// what lies in front, so it cannot stop a ray early), keeps those that are not transparent,
// sends each one (pixel, depth, colour, opacity) to the rank owning that pixel's image strip
// (strips balanced by sample count, as VisIt's image partition is), and each strip owner sorts
// every pixel's samples by depth and composites them front to back, stopping at --ert.
// One thread per rank. Its memory is the samples: extracted, in flight, and sorted.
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

constexpr int kSampleTag = 7102;
constexpr uint32_t kWireVersion = 1;

// One extracted sample: its pixel (y * width + x), its ray parameter and its classified,
// premultiplied colour and opacity.
struct Sample {
  uint32_t pixel;
  float depth;
  float rgba[4];
};
static_assert(sizeof(Sample) == 24);
// Sample buffers of gigabytes: in huge pages where the kernel gives them (Brick.h), since a
// fault per 4 KiB page costs more on this machine than writing the page.
using Samples = std::vector<Sample, LargeAllocator<Sample>>;

// Appends every non-transparent sample of the brick's rays; never ends a ray early.
struct Extractor {
  Samples& out;
  std::vector<double>& perRow;
  int width;
  uint32_t pixel = 0;
  int row = 0;
  void begin(int px, int py) { pixel = uint32_t(py) * uint32_t(width) + uint32_t(px), row = py; }
  bool sample(float t, const float rgba[4]) {
    if (rgba[3] > 0) {
      out.push_back({pixel, t, {rgba[0], rgba[1], rgba[2], rgba[3]}});
      perRow[size_t(row)] += 1;
    }
    return true;
  }
  void end(int, int) {}
};

// A message of samples: {version, count} (two uint32) then `count` Samples.
size_t decodedCount(const Bytes& m) {
  uint32_t head[2] = {0, 0};
  BR_CHECK(m.size() >= 8);
  std::memcpy(head, m.data(), 8);
  BR_CHECK_EQ(head[0], kWireVersion);
  BR_CHECK_EQ(m.size(), 8 + size_t(head[1]) * sizeof(Sample));
  return head[1];
}

class SortMiddle final : public BaselineRenderer {
 public:
  explicit SortMiddle(const BaselineOptions& o) : reverse_(o.reverseDepthOrder) {}
  std::string exchangeName() const override { return "sort-middle"; }
  BaselineReport render(const BaselineFrame& f, Communicator& comm, Image& image) override;

 private:
  void exchange(Communicator& comm, const Strips& strips);
  std::vector<float> compositeStrip(const Strips& strips, int me, float tEnd);

  bool reverse_;
  Samples extracted_;            // this rank's samples, in extraction order
  Samples sorted_;               // this strip's samples from every rank, by pixel
  std::vector<uint32_t> start_;  // sorted_[start_[i] .. start_[i+1]) are strip pixel i's
  std::vector<Bytes> messages_;  // received, until sorted_ is filled
};

BaselineReport SortMiddle::render(const BaselineFrame& f, Communicator& comm, Image& image) {
  BaselineReport rep;
  const Camera& cam = *f.camera;
  // render: extract the samples of this rank's bricks.
  auto t = Clock::now();
  extracted_.clear();
  std::vector<double> perRow(size_t(cam.height), 0.0);
  for (const Brick& b : *f.bricks) {
    BrickSampler s(b, *f.info, cam, *f.sampling, *f.settings);
    Extractor e{extracted_, perRow, cam.width};
    rep.samples += castBrick(s, e);
  }
  rep.render = secondsSince(t);
  // wait: the strips are balanced over every rank's samples, so this sum waits for the last.
  t = Clock::now();
  comm.allreduceSum(perRow.data(), int(perRow.size()));
  rep.wait = secondsSince(t);
  // composite: send, sort, blend, gather.
  t = Clock::now();
  const uint64_t sent0 = comm.bytesSent();
  const Strips strips{balancedStrips(perRow, comm.size()), cam.width};
  exchange(comm, strips);
  const double ert = f.settings->ert;
  std::vector<float> strip = compositeStrip(strips, comm.rank(), ert >= 1 ? 0.0f : float(1 - ert));
  gatherStrips(comm, strips, std::move(strip), cam.height, image);
  rep.bytesSent = double(comm.bytesSent() - sent0);
  rep.composite = secondsSince(t);
  return rep;
}

// Every rank sends every other rank one message with the samples in its strip (its own strip's
// samples stay in extracted_), then receives P - 1 messages; sends never wait (Communicator),
// so this cannot deadlock. Message buffers come from and go back to the communicator's spares.
void SortMiddle::exchange(Communicator& comm, const Strips& strips) {
  const int P = comm.size(), me = comm.rank();
  const uint32_t W = uint32_t(strips.width);
  std::vector<int> owner(size_t(strips.rows.back()));
  for (int r = 0; r < P; ++r)
    for (int y = strips.rowBegin(r); y < strips.rowEnd(r); ++y) owner[size_t(y)] = r;
  // Write each sample into its strip owner's message, in extraction order (so each pixel's
  // samples from one brick stay front to back).
  std::vector<size_t> count(size_t(P), 0);
  for (const Sample& s : extracted_) ++count[size_t(owner[s.pixel / W])];
  std::vector<Bytes> out(static_cast<size_t>(P));
  std::vector<std::byte*> next(static_cast<size_t>(P), nullptr);
  for (int r = 0; r < P; ++r) {
    if (r == me) continue;
    Bytes& m = out[size_t(r)];
    m = comm.spare(8 + count[size_t(r)] * sizeof(Sample));
    const uint32_t head[2] = {kWireVersion, uint32_t(count[size_t(r)])};
    std::memcpy(m.data(), head, 8);
    next[size_t(r)] = m.data() + 8;
  }
  for (const Sample& s : extracted_) {
    std::byte*& to = next[size_t(owner[s.pixel / W])];
    if (!to) continue;  // this rank's own strip
    std::memcpy(to, &s, sizeof(Sample));
    to += sizeof(Sample);
  }
  for (int r = 0; r < P; ++r)
    if (r != me) comm.send(r, kSampleTag, std::move(out[size_t(r)]));
  messages_.resize(size_t(P));
  for (int r = 0; r < P; ++r)
    if (r != me) messages_[size_t(r)] = comm.recv(r, kSampleTag);
  comm.flush();
  // Bucket the strip's samples by pixel (a counting sort over every source), front to back
  // within each source.
  const uint32_t first = uint32_t(strips.rowBegin(me)) * W;
  const size_t pixels = size_t(strips.rowEnd(me) - strips.rowBegin(me)) * W;
  auto forEachSample = [&](auto&& f) {
    for (const Sample& s : extracted_)
      if (owner[s.pixel / W] == me) f(s);
    for (int r = 0; r < P; ++r) {
      if (r == me) continue;
      const Bytes& m = messages_[size_t(r)];
      const size_t n = decodedCount(m);
      for (size_t i = 0; i < n; ++i) {
        Sample s;
        std::memcpy(&s, m.data() + 8 + i * sizeof(Sample), sizeof(Sample));
        f(s);
      }
    }
  };
  start_.assign(pixels + 1, 0);
  forEachSample([&](const Sample& s) { ++start_[s.pixel - first + 1]; });
  for (size_t i = 0; i < pixels; ++i) start_[i + 1] += start_[i];
  sorted_.resize(start_[pixels]);
  std::vector<uint32_t> slot(start_.begin(), start_.end() - 1);
  forEachSample([&](const Sample& s) { sorted_[slot[s.pixel - first]++] = s; });
  for (Bytes& m : messages_) comm.recycle(std::move(m));
}

// Sorts each pixel's samples by depth and blends them front to back:
// C += T c, T *= 1 - a, until T <= tEnd (early termination, as brickray's rays stop).
std::vector<float> SortMiddle::compositeStrip(const Strips& strips, int me, float tEnd) {
  const size_t pixels = start_.size() - 1;
  std::vector<float> strip(pixels * 4, 0.0f);
  BR_CHECK_EQ(pixels, size_t(strips.rowEnd(me) - strips.rowBegin(me)) * size_t(strips.width));
  for (size_t i = 0; i < pixels; ++i) {
    Sample* b = sorted_.data() + start_[i];
    Sample* e = sorted_.data() + start_[i + 1];
    if (b == e) continue;
    auto order = [&](const Sample& x, const Sample& y) {
      return reverse_ ? x.depth > y.depth : x.depth < y.depth;
    };
    if (!std::is_sorted(b, e, order)) std::sort(b, e, order);
    float R = 0, G = 0, B = 0, T = 1;
    for (const Sample* s = b; s != e; ++s) {
      R += T * s->rgba[0];
      G += T * s->rgba[1];
      B += T * s->rgba[2];
      T *= 1.0f - s->rgba[3];
      if (T <= tEnd) break;
    }
    float* o = strip.data() + i * 4;
    o[0] = R, o[1] = G, o[2] = B, o[3] = 1.0f - T;
  }
  return strip;
}

}  // namespace

std::unique_ptr<BaselineRenderer> makeSortMiddle(const BaselineOptions& o) {
  return std::make_unique<SortMiddle>(o);
}

}  // namespace baseline
}  // namespace br

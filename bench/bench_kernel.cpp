// Micro-benchmarks of the sampling kernel at the protocol: Marschner-Lobb, 1024x933, orbit
// view (30°, 20°), classified trilinear samples per second. Each case reports samples per wall
// second and per CPU second of the process (`Msamples_per_cpu_s`, divided by the threads
// running: per core), since on a loaded machine only the CPU-time figure is the kernel's own.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <vector>

#include "app/Frame.h"
#include "read/VolumeSource.h"

namespace {

double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// The builtin volume quantised to an integer type over its own range (0..1 for Marschner-Lobb),
// so that every type renders the same picture with the same transfer function.
class Quantised final : public br::VolumeSource {
 public:
  Quantised(std::unique_ptr<br::VolumeSource> src, br::ScalarType t) : src_(std::move(src)) {
    info_ = src_->info();
    info_.type = t;
  }
  const br::VolumeInfo& info() const override { return info_; }
  void read(const br::Box3i& box, void* dst) override {
    std::vector<float> f(size_t(box.count()));
    src_->read(box, f.data());
    const double top = info_.type == br::ScalarType::UInt8 ? 255.0 : 32767.0;
    for (size_t i = 0; i < f.size(); ++i) {
      const double q = std::round(std::clamp(double(f[i]), 0.0, 1.0) * top);
      if (info_.type == br::ScalarType::UInt8)
        static_cast<uint8_t*>(dst)[i] = uint8_t(q);
      else
        static_cast<int16_t*>(dst)[i] = int16_t(q);
    }
  }

 private:
  std::unique_ptr<br::VolumeSource> src_;
  br::VolumeInfo info_;
};

struct Fixture {
  br::Scene scene;
  br::View3D view;
};

// One volume at a time stays loaded (the 1024³ case alone is 4 GiB).
Fixture& fixture(const std::string& input, br::ScalarType type) {
  static std::map<std::pair<std::string, br::ScalarType>, Fixture> cache;
  const auto key = std::make_pair(input, type);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  cache.clear();
  br::SingleProcess comm;
  br::SceneOptions so;
  so.input = input;
  so.ghost = 2;  // room for shading's gradients
  Fixture f;
  if (type == br::ScalarType::Float32) {
    f.scene = br::loadScene(so, comm);
  } else {
    Quantised q(br::openVolume(input), type);
    f.scene = br::loadScene(q, so, comm);
  }
  f.view = br::orbit(br::defaultView(f.scene.info.domain()), 30, 20);
  return cache.emplace(key, std::move(f)).first->second;
}

struct Case {
  const char* input;
  br::ScalarType type = br::ScalarType::Float32;
  br::SimdMode mode = br::SimdMode::Native;
  bool defaults = false;  // skipping and early termination on (else both off)
  bool shade = false;
  int threads = 1;
  int packets = br::RenderSettings().packets;    // packets in flight (the kernel's default)
  int prefetch = br::RenderSettings().prefetch;  // -1: by the brick's size (the default)
};

void renderBench(benchmark::State& state, Case c) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(c.threads));
  Fixture& fx = fixture(c.input, c.type);
  br::RenderSettings rs;
  rs.simd = c.mode;
  rs.ert = c.defaults ? 0.99 : 1.0;
  rs.skipEmpty = c.defaults;
  rs.shade = c.shade;
  rs.packets = c.packets;
  rs.prefetch = c.prefetch;
  br::Frame f;
  double samples = 0, cpu = 0;
  for (auto _ : state) {
    const double c0 = processCpuSeconds();
    br::renderFrame(fx.scene, fx.view, 1024, 933, rs, f);
    cpu += processCpuSeconds() - c0;
    samples += double(f.samples);
  }
  state.counters["Msamples_per_s"] =
      benchmark::Counter(samples * 1e-6, benchmark::Counter::kIsRate);
  state.counters["Msamples_per_cpu_s"] = samples * 1e-6 / cpu;
}

const char* kMl256 = "builtin:marschner-lobb:256";
using br::ScalarType;
using br::SimdMode;

}  // namespace

// Every sample classified (no skipping, no termination): the kernel's raw throughput.
BENCHMARK_CAPTURE(renderBench, ml256_f32_raw, Case{kMl256})->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(renderBench, ml256_u8_raw, Case{kMl256, ScalarType::UInt8})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(renderBench, ml256_i16_raw, Case{kMl256, ScalarType::Int16})
    ->Unit(benchmark::kMillisecond);
// Default settings (skipping and early termination on).
BENCHMARK_CAPTURE(renderBench, ml256_f32_default,
                  Case{kMl256, ScalarType::Float32, SimdMode::Native, true})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(renderBench, ml256_f32_shade,
                  Case{kMl256, ScalarType::Float32, SimdMode::Native, true, true})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(renderBench, ml256_f32_raw_2threads,
                  Case{kMl256, ScalarType::Float32, SimdMode::Native, false, false, 2})
    ->Unit(benchmark::kMillisecond);
// The 1-lane build of the same kernel (slow: one iteration).
BENCHMARK_CAPTURE(renderBench, ml256_f32_raw_scalar,
                  Case{kMl256, ScalarType::Float32, SimdMode::Scalar})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
// Two packets interleaved per loop iteration (the same image; one is the default above).
BENCHMARK_CAPTURE(renderBench, ml256_f32_raw_packets2,
                  Case{kMl256, ScalarType::Float32, SimdMode::Native, false, false, 1, 2})
    ->Unit(benchmark::kMillisecond);
// Software prefetch forced on at 256³ (the default leaves it off below 512 MiB bricks).
BENCHMARK_CAPTURE(renderBench, ml256_f32_raw_prefetch,
                  Case{kMl256, ScalarType::Float32, SimdMode::Native, false, false, 1, 1, 1})
    ->Unit(benchmark::kMillisecond);
// A 4 GiB brick (run on its own: --benchmark_filter=ml1024): prefetch on by default, and off.
BENCHMARK_CAPTURE(renderBench, ml1024_f32_raw, Case{"builtin:marschner-lobb:1024"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);
BENCHMARK_CAPTURE(renderBench, ml1024_f32_raw_noprefetch,
                  Case{"builtin:marschner-lobb:1024", ScalarType::Float32, SimdMode::Native, false,
                       false, 1, 1, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

BENCHMARK_MAIN();

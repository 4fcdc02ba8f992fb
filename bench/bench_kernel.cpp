// Micro-benchmarks of the sampling kernel: classified trilinear samples per second on one
// thread, native SIMD against the 1-lane build of the same kernel, per scalar type.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <map>

#include "app/Frame.h"

namespace {

struct Fixture {
  br::Scene scene;
  br::View3D view;
};

Fixture& fixture(const std::string& input) {
  static std::map<std::string, Fixture> cache;
  auto it = cache.find(input);
  if (it != cache.end()) return it->second;
  br::SingleProcess comm;
  br::SceneOptions so;
  so.input = input;
  Fixture f;
  f.scene = br::loadScene(so, comm);
  f.view = br::orbit(br::defaultView(f.scene.info.domain()), 30, 20);
  return cache.emplace(input, std::move(f)).first->second;
}

void renderBench(benchmark::State& state, const std::string& input, br::SimdMode mode, bool ert,
                 bool skip) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  Fixture& fx = fixture(input);
  br::RenderSettings rs;
  rs.simd = mode;
  rs.ert = ert ? 0.99 : 1.0;
  rs.skipEmpty = skip;
  br::Frame f;
  double samples = 0;
  for (auto _ : state) {
    br::renderFrame(fx.scene, fx.view, 512, 467, rs, f);
    samples += double(f.samples);
  }
  state.counters["samples_per_s"] = benchmark::Counter(samples, benchmark::Counter::kIsRate);
}

}  // namespace

// All samples classified (no skipping, no termination): the kernel's raw throughput.
BENCHMARK_CAPTURE(renderBench, ml128_native_raw, "builtin:marschner-lobb:128", br::SimdMode::Native,
                  false, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(renderBench, ml128_scalar_raw, "builtin:marschner-lobb:128", br::SimdMode::Scalar,
                  false, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(renderBench, ml256_native_raw, "builtin:marschner-lobb:256", br::SimdMode::Native,
                  false, false)
    ->Unit(benchmark::kMillisecond);
// Default settings (skipping and early termination on).
BENCHMARK_CAPTURE(renderBench, ml256_native_default, "builtin:marschner-lobb:256",
                  br::SimdMode::Native, true, true)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();

#!/usr/bin/env bash
# Reproduces the figures in docs/perf.md on this machine: the kernel micro-benchmarks and the
# paper's frame-rate protocol on builtin:marschner-lobb:256 at 1024x933.
# Usage: bench/perf_report.sh [BUILD_DIR]   (default build/release; builds nothing)
set -euo pipefail
cd "$(dirname "$0")/.."
b=${1:-build/release}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "## kernel micro-benchmarks (1 thread, median of 5)"
"$b"/bench/brickray_microbench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  2>/dev/null | grep -E "median"
run() {  # name, frames, then brickray bench options
  local name=$1 frames=$2; shift 2
  "$b"/brickray bench builtin:marschner-lobb:256 --size 1024x933 --frames "$frames" -q \
    --stats "$out/$name.json" --force "$@"
  python3 - "$out/$name.json" "$name" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); s = j["stages_mean_s"]
print(f"{sys.argv[2]:28s} mean {j['mean_frame_s']:.4f} s  median {j['median_frame_s']:.4f} s  "
      f"first {j['first_frame_s']:.4f} s (x{j['first_frame_s']/j['mean_frame_s']:.2f})  "
      f"render {s['render']:.4f}  composite {s['composite']:.4f}  other {s['other']:.5f}  "
      f"samples/s/thread {j['samples_per_s']/j['threads_per_rank']/1e6:.1f} M  "
      f"rss {j['peak_rss_bytes_max']/2**20:.1f} MiB (x{j['peak_rss_bytes_max']/(256**3*4 + 2*1024*933*16):.3f} of volume+2 FB)")
PY
}
echo "## brickray bench builtin:marschner-lobb:256 --size 1024x933 --frames 36"
run default 36
run threads1 36 --threads 1
run native-threads1-noert 8 --threads 1 --ert 1 --empty-skip 0
run scalar-threads1-noert 8 --threads 1 --ert 1 --empty-skip 0 --simd scalar
run bricks8 36 --bricks-per-rank 8
run shade 36 --shade

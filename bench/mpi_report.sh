#!/usr/bin/env bash
# The distributed measurements of docs/perf.md: every compositor at P = 1, 2, 4, 8 ranks
# (oversubscribed where the machine has fewer cores: then frame times mean little, bytes and
# memory still do), weak scaling at 1024*sqrt(P) square, memory per rank for a 320^3 volume, and
# 1 rank x 2 threads against 2 ranks x 1 thread.
# Usage: bench/mpi_report.sh [BUILD_DIR] [FRAMES]   (default build/release, 6)
set -euo pipefail
cd "$(dirname "$0")/.."
b=$(readlink -f "${1:-build/release}")/brickray
frames=${2:-6}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export OMPI_MCA_rmaps_base_oversubscribe=1
echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
row() {  # label, stats file
  python3 - "$2" "$1" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); s = j["stages_mean_s"]; f = j["mean_frame_s"]
print(f"{sys.argv[2]:34s} {j['compositor']:12s} mean {f:.4f} s  composite {s['composite']:.4f} s  "
      f"other {100*s['other']/f:.2f}%  sent/rank max {j['composite_bytes_sent_max']/2**20:.2f} MiB  "
      f"total {j['composite_bytes_sent_total']/2**20:.2f} MiB  rss/rank max {j['peak_rss_bytes_max']/2**20:.1f} MiB  "
      f"sum {j['peak_rss_bytes_sum']/2**20:.1f} MiB")
PY
}
bench() {  # label, ranks, threads, then options
  local label=$1 p=$2 t=$3; shift 3
  mpirun --oversubscribe --allow-run-as-root -np "$p" "$b" bench "$@" --threads "$t" \
    --frames "$frames" -q --force --stats "$out/s.json"
  row "$label" "$out/s.json"
}
ml=builtin:marschner-lobb:256
echo "## strong scaling, $ml at 1024x933, 1 thread per rank"
for p in 1 2 4 8; do
  for c in direct-send binary-swap radix-k tree reduce auto; do
    [ "$p" = 1 ] && [ "$c" != auto ] && continue
    bench "P=$p" "$p" 1 $ml --size 1024x933 --compositor $c
  done
done
echo "## weak-scaling image size 1024*sqrt(P) square"
for p in 1 2 4 8; do
  s=$(python3 -c "import math; print(round(1024*math.sqrt($p)))")
  for c in binary-swap auto; do
    bench "P=$p ${s}x${s}" "$p" 1 $ml --size "${s}x${s}" --compositor $c
  done
done
echo "## memory per rank, builtin:marschner-lobb:320 (float32, 125 MiB)"
for p in 1 4; do
  bench "P=$p 320^3" "$p" 1 builtin:marschner-lobb:320 --size 1024x933 --compositor auto
done
echo "## hybrid: 1 rank x 2 threads against 2 ranks x 1 thread"
bench "1 rank x 2 threads" 1 2 $ml --size 1024x933
bench "2 ranks x 1 thread" 2 1 $ml --size 1024x933 --compositor auto

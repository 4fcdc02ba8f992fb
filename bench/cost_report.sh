#!/usr/bin/env bash
# The cost model of docs/perf.md (issue 11): a plain MPI ping-pong against brickray's
# communicator and auto's start-up measurement, then for every compositor at P = 2, 3, 4
# (ML 256^3, 1024x933, one thread a rank) the compositing time measured (composite_s_max, the
# busiest rank's, after the wait for the slowest render) against the model's prediction.
# Usage: bench/cost_report.sh [BUILD_DIR] [FRAMES]   (default build/release, 6)
set -euo pipefail
cd "$(dirname "$0")/.."
bd=$(readlink -f "${1:-build/release}")
frames=${2:-6}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export OMPI_MCA_rmaps_base_oversubscribe=1
run=(mpirun --oversubscribe --allow-run-as-root -np)
echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1 /proc/loadavg)"
echo "## ping-pong, 2 ranks (one-way seconds per message, medians)"
"${run[@]}" 2 "$bd/bench/brickray_mpi_pingpong" 50
echo "## composite measured vs predicted, builtin:marschner-lobb:256 at 1024x933"
for p in ${PS:-2 3 4}; do
  for c in ${CS:-direct-send binary-swap radix-k tree reduce auto}; do
    "${run[@]}" "$p" "$bd/brickray" bench builtin:marschner-lobb:256 --size 1024x933 --threads 1 \
      --frames "$frames" -q --force --compositor "$c" --stats "$out/s.json"
    python3 - "$out/s.json" "$p" "$c" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); s = j["stages_mean_s"]
m, pr = j["composite_s_max"], j["composite_predicted_s"]
sent = j["composite_bytes_sent_max"]
name = sys.argv[3] if sys.argv[3] != "auto" else "auto>" + j["compositor"]
print(f"P={sys.argv[2]} {name:17s} frame {j['median_frame_s']:.4f} s  wait {s['wait']:.4f} s  "
      f"composite max {m:.4f} s  predicted {pr:.4f} s ({pr / m if m else 0:.2f}x)  "
      f"sent/rank {sent / 2**20:.2f} MiB ({sent / m / 1e9 if m else 0:.2f} GB/s of composite)  "
      f"alpha {j['cost_alpha_s'] * 1e6:.2f} us  beta {j['cost_bytes_per_s'] / 1e9:.2f} GB/s")
PY
  done
done

#!/usr/bin/env bash
# Strong scaling at P = 2 (docs/perf.md, issue 11): ML 256^3 at 1024x933, one thread a rank, one
# rank against two, with the default early termination and with --ert 1; the two-rank runs with
# the default layout (4 spread bricks a rank, opacity exchange) and with the old one (one convex
# box a rank, no exchange). Rounds interleave the variants so that the machine's load hits them
# alike; the table gives medians over rounds of each run's median frame, the ratio to one rank,
# and the load-independent figures: samples a frame and per rank, and the render-time spread.
# Usage: bench/strong_scaling.sh [BUILD_DIR] [ROUNDS] [FRAMES]   (default build/release, 3, 12)
set -euo pipefail
cd "$(dirname "$0")/.."
b=$(readlink -f "${1:-build/release}")/brickray
rounds=${2:-3}
frames=${3:-12}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export OMPI_MCA_rmaps_base_oversubscribe=1
echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
old=(--brick-assignment contiguous --bricks-per-rank 1 --opacity-exchange off)
for r in $(seq "$rounds"); do
  for ert in 0.99 1; do
    for v in one new old; do
      p=2 extra=()
      [ $v = one ] && p=1
      [ $v = old ] && extra=("${old[@]}")
      mpirun --oversubscribe --allow-run-as-root -np $p "$b" bench builtin:marschner-lobb:256 \
        --size 1024x933 --threads 1 --frames "$frames" --ert $ert -q --force "${extra[@]}" \
        --stats "$out/$v-$ert-$r.json"
      echo "$v $ert $r $(cut -d' ' -f1 /proc/loadavg)" >>"$out/load.txt"
    done
  done
done
python3 - "$out" "$rounds" <<'PY'
import json, statistics, sys
d, rounds = sys.argv[1], int(sys.argv[2])
load = [float(l.split()[3]) for l in open(f"{d}/load.txt")]
print(f"# {rounds} rounds; 1-minute load average during the runs {min(load):.1f} to {max(load):.1f}")
print("| ert | run | frame (median of run medians) | vs 1 x 1 | render | wait | composite | samples/frame | samples per rank min / max | render min / max |")
print("|---|---|---|---|---|---|---|---|---|---|")
names = {"one": "1 rank x 1 thread", "new": "2 x 1, spread (default)", "old": "2 x 1, one box a rank"}
for ert in ("0.99", "1"):
    base = None
    for v in ("one", "new", "old"):
        js = [json.load(open(f"{d}/{v}-{ert}-{r}.json")) for r in range(1, rounds + 1)]
        med = lambda f: statistics.median(f(j) for j in js)
        frame = med(lambda j: j["median_frame_s"])
        base = base or frame
        st = lambda k: med(lambda j: j["stages_mean_s"][k])
        print(f"| {ert} | {names[v]} | {frame:.3f} s | {frame / base:.2f} | {st('render'):.3f} s | "
              f"{st('wait'):.3f} s | {st('composite'):.3f} s | {med(lambda j: j['samples_per_frame']) / 1e6:.1f} M | "
              f"{med(lambda j: j['samples_per_rank_min']) / 1e6:.1f} / {med(lambda j: j['samples_per_rank_max']) / 1e6:.1f} M | "
              f"{med(lambda j: j['render_s_min']):.3f} / {med(lambda j: j['render_s_max']):.3f} s |")
PY

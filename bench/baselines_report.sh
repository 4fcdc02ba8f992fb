#!/usr/bin/env bash
# The baselines of docs/perf.md (issue 11): brickray (1 rank x P threads) against sort-middle
# and slivr (P ranks x 1 thread, VisIt's layout: one rank per core), builtin:marschner-lobb:256
# at 1024x933, `brickray bench` medians and peak RSS per rank, with the ratios the issue's
# targets name. REPS rounds run the three in turn, so that load from other work on the machine
# falls on all of them; each row is the median over the rounds. Ranks are not bound to cores
# (--bind-to none), as brickray's threads are not: Open MPI binds 2 ranks to 2 cores, where a
# rank waits for its core while another program runs on it (P = 2 took 3x P = 4 that way).
# Usage: bench/baselines_report.sh [BUILD_DIR] [FRAMES]   (default build/release, 4; PS="1 2 4",
# REPS=3)
set -euo pipefail
cd "$(dirname "$0")/.."
bd=$(readlink -f "${1:-build/release}")
frames=${2:-4}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export OMPI_MCA_rmaps_base_oversubscribe=1
run=(mpirun --oversubscribe --bind-to none --allow-run-as-root -np)
vol=builtin:marschner-lobb:256
echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1 /proc/loadavg)"
for p in ${PS:-1 2 4}; do
  for rep in $(seq "${REPS:-3}"); do
    "$bd/brickray" bench $vol --size 1024x933 --threads "$p" --frames "$frames" -q --force \
      --stats "$out/brickray-$p-$rep.json"
    for r in slivr sort-middle; do
      "${run[@]}" "$p" "$bd/brickray" bench $vol --size 1024x933 --renderer $r --frames "$frames" \
        -q --force --stats "$out/$r-$p-$rep.json"
    done
  done
done
echo "# load at the end $(cut -d' ' -f1 /proc/loadavg)"
python3 - "$out" ${PS:-1 2 4} <<'PY'
import glob, json, statistics, sys
d = sys.argv[1]
print("| P | renderer | ranks x threads | median frame | fps | brickray's fps / its | peak RSS per rank | its / brickray's | samples per frame |")
print("|---|---|---|---|---|---|---|---|---|")
for p in sys.argv[2:]:
    rows = {}
    for r in ["brickray", "slivr", "sort-middle"]:
        js = [json.load(open(f)) for f in sorted(glob.glob(f"{d}/{r}-{p}-*.json"))]
        rows[r] = dict(frame=statistics.median(j["median_frame_s"] for j in js),
                       rss=statistics.median(j["peak_rss_bytes_max"] for j in js),
                       samples=statistics.median(j["samples_per_frame"] for j in js),
                       layout=f"{js[0]['ranks']} x {js[0]['threads_per_rank']}", n=len(js))
    b = rows["brickray"]
    for r, v in rows.items():
        print(f"| {p} | {r} | {v['layout']} | {v['frame']:.3f} s | {1 / v['frame']:.2f} | "
              f"{v['frame'] / b['frame']:.1f}x | {v['rss'] / 2**20:.0f} MiB | "
              f"{v['rss'] / b['rss']:.1f}x | {v['samples'] / 1e6:.1f} M |")
PY

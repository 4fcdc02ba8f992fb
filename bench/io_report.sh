#!/usr/bin/env bash
# Read throughput of docs/perf.md: MPI-IO collective against independent reads at P = 1, 2, 4
# ranks on a raw file of at least 1 GiB, next to the page-cache copy bandwidth of the same file
# on the same machine (P dd readers of disjoint parts of it at once),
# and the peak RSS per rank right after the read (a whole-file buffer would show there).
# The file is read from the page cache (it is read once before timing): this measures what the
# read path costs above a memory copy, not the disk. Medians of REPS runs.
# Usage: bench/io_report.sh [BUILD_DIR] [REPS] [DIMS]   (default build/release, 5, 1024x1024x1024)
set -euo pipefail
cd "$(dirname "$0")/.."
b=$(readlink -f "${1:-build/release}")/brickray
reps=${2:-5}
dims=${3:-1024x1024x1024}
out=$(mktemp -d "${TMPDIR:-/tmp}/brickray-io.XXXXXX")
trap 'rm -rf "$out"' EXIT
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
f="$out/vol_${dims}_uint8.raw"
bytes=$(python3 -c "import math; print(math.prod(int(v) for v in '$dims'.split('x')))")
echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)," \
  "$(free -g | awk '/Mem:/ {print $2}') GiB"
echo "# file: $dims uint8, $bytes bytes ($(python3 -c "print(round($bytes/2**30, 3))") GiB)"
head -c "$bytes" /dev/urandom >"$f"
cat "$f" >/dev/null  # into the page cache
median() { python3 -c "import statistics, sys; print(statistics.median(float(v) for v in sys.argv[1:]))" "$@"; }

# Page-cache copy bandwidth: P dd readers of disjoint parts at once (P = 1: the whole file).
for p in 1 2 4; do
  ts=()
  for r in $(seq "$reps"); do
    part=$((bytes / p / 1048576))
    t0=$(date +%s.%N)
    for i in $(seq 0 $((p - 1))); do
      dd if="$f" of=/dev/null bs=1M skip=$((i * part)) count="$part" status=none &
    done
    wait
    t1=$(date +%s.%N)
    ts+=("$(python3 -c "print($t1 - $t0)")")
  done
  t=$(median "${ts[@]}")
  python3 -c "print(f'page cache, {$p} dd reader(s): median {$t:.3f} s, aggregate {$bytes/$t/2**30:.2f} GiB/s, per reader {$bytes/$p/$t/2**30:.2f} GiB/s')"
  echo "$p $t" >>"$out/dd.txt"
done

# brickray's read stage (read_s: open + every rank's bricks + ghosts), 16x16 image, 1 thread.
for p in 1 2 4; do
  for io in collective independent; do
    for r in $(seq "$reps"); do
      mpirun --oversubscribe --allow-run-as-root -np "$p" "$b" render "$f" --size 16x16 --threads 1 \
        --io "$io" --out "$out/x.png" --force --stats "$out/s_${p}_${io}_$r.json" >/dev/null
    done
    python3 - "$out" "$p" "$io" "$reps" "$bytes" <<'PY'
import json, statistics, sys
out, p, io, reps, size = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4]), int(sys.argv[5])
runs = [json.load(open(f"{out}/s_{p}_{io}_{r}.json")) for r in range(1, reps + 1)]
t = statistics.median(j["read_s"] for j in runs)
j = runs[0]
dd = {int(a): float(b) for a, b in (l.split() for l in open(f"{out}/dd.txt"))}
agg = j["read_bytes_total"] / t
cache = size / dd[p]
print(f"brickray P={p} {io:11s}: read_s median {t:.3f} s, aggregate {agg/2**30:.2f} GiB/s "
      f"({100*agg/cache:.0f}% of {p} dd reader(s)), per rank {j['read_bytes_max']/t/2**30:.2f} GiB/s, "
      f"bytes read / file {j['read_bytes_total']/size:.3f}, peak RSS per rank after read "
      f"{j['read_peak_rss_bytes_max']/2**20:.0f} MiB (rank's share {j['read_bytes_max']/2**20:.0f} MiB)")
PY
  done
done

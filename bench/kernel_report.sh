#!/usr/bin/env bash
# Every target of issue 10 (docs/perf.md, "Issue 10 targets, one command") in one run, printed as
# a markdown table with met / not met: the kernel micro-benchmarks (ML 256³ f32/u8/i16 raw, f32
# defaults, shaded, 2 threads, ML 1024³, medians of 3, one process), `brickray bench` at its
# defaults (first/steady frame, peak RSS), thread scaling 1..nproc, and the frame ratio against
# VTK's CPU ray-cast mapper and its GPU mapper on Mesa llvmpipe by bench/paraview_baseline.py's
# protocol, each VTK run between two brickray runs of the same frames and threads so that both
# see the same load. Pictures, JSON and logs stay in the output folder it names at the end.
# Usage: bench/kernel_report.sh BUILD_DIR [--quick]
#   --quick: one repetition, fewer frames (12 for brickray bench, 8 for the VTK pairs), thread
#            scaling at 1, 2 and nproc only. Environment: KR_OUT=DIR keeps the files there;
#            VTK_PYTHON=EXE picks the Python with VTK (default: pvpython, /usr/bin/python3, python3).
set -euo pipefail
cd "$(dirname "$0")/.."
die() {
  echo "kernel_report: $*" >&2
  exit 2
}
[ $# -ge 1 ] || die "usage: bench/kernel_report.sh BUILD_DIR [--quick]"
b=$(readlink -f "$1")
quick=0
[ "${2:-}" = --quick ] && quick=1
[ -x "$b/brickray" ] || die "$b/brickray not found (scripts/build release -DBRICKRAY_BENCH=ON)"
[ -x "$b/bench/brickray_microbench" ] ||
  die "$b/bench/brickray_microbench not found (configure with -DBRICKRAY_BENCH=ON)"
[ -x /usr/bin/time ] || die "/usr/bin/time missing (apt-get install -y --no-remove time)"
for c in xvfb-run Xvfb; do
  command -v $c >/dev/null ||
    die "$c missing (apt-get install -y --no-remove --no-install-recommends xvfb xauth)"
done
vtkpy=
pythons=${VTK_PYTHON:-pvpython /usr/bin/python3 python3}
for c in $pythons; do
  if command -v "$c" >/dev/null &&
    "$c" -c "import numpy, vtkmodules.vtkRenderingVolumeOpenGL2" 2>/dev/null; then
    vtkpy=$c
    break
  fi
done
[ -n "$vtkpy" ] || die "no Python with numpy and VTK's OpenGL2 volume rendering among $pythons" \
  "(apt-get install -y --no-remove python3-vtk9, or set VTK_PYTHON)"

out=${KR_OUT:-$(mktemp -d -t kernel_report.XXXXXX)}
mkdir -p "$out"
np=$(nproc)
if [ $quick = 1 ]; then
  reps=1 bench_frames=12 vtk_frames=8 threads="1 2 $np"
else
  reps=3 bench_frames=36 vtk_frames=36 threads=$(seq 1 "$np")
fi
threads=$(echo "$threads" | tr ' ' '\n' | awk '$1 <= '"$np"' && !seen[$1]++' | xargs)
vtk_threads=$(printf '%s\n' 1 "$np" | awk '!seen[$1]++' | xargs)
busy() { awk '/^cpu /{print $2+$3+$4+$7+$8+$9}' /proc/stat; } # jiffies busy, all processes
t_start=$(date +%s.%N)
busy0=$(busy)
{
  echo "date $(date -u +%FT%TZ)"
  dirty=$(git diff --quiet HEAD -- src 2>/dev/null || echo ' (src modified)')
  echo "commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown)$dirty"
  cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)
  echo "machine $np cores, $cpu, $(free -g | awk '/^Mem:/{print $2}') GiB"
  echo "quick $quick"
  echo "vtk_python $vtkpy"
  echo "load_start $(cut -d' ' -f1-3 /proc/loadavg)"
} >"$out/meta.txt"
phase() { echo "$1 $(date +%s.%N) $(cut -d' ' -f1 /proc/loadavg)" >>"$out/phases.txt"; }
log() { echo "kernel_report: $*" >&2; }

# ---- (a) kernel micro-benchmarks: one process, ML 256³ cases then the 4 GiB ML 1024³ brick ----
phase microbench
filter='ml256_(f32_raw|u8_raw|i16_raw|f32_default|f32_shade|f32_raw_2threads)$'
avail_gib=$(awk '/^MemAvailable:/{print int($2 / 1048576)}' /proc/meminfo)
if [ "$avail_gib" -ge 6 ]; then # its peak RSS is 4.1 GiB (a 1028³ float brick with ghosts)
  filter="$filter|ml1024_f32_raw" # and ml1024_f32_raw_noprefetch
else
  log "ML 1024³ skipped: $avail_gib GiB available, it needs about 4.5"
fi
log "microbench ($reps repetitions)"
/usr/bin/time -f "%M" -o "$out/microbench_rss_kib.txt" "$b/bench/brickray_microbench" \
  --benchmark_filter="$filter" --benchmark_repetitions=$reps --benchmark_report_aggregates_only=true \
  --benchmark_out="$out/microbench.json" --benchmark_out_format=json >"$out/microbench.txt" 2>&1 ||
  die "brickray_microbench failed: see $out/microbench.txt"

# ---- (b) brickray bench at its defaults ----
phase bench
log "brickray bench builtin:marschner-lobb:256 --size 1024x933 --frames $bench_frames"
"$b/brickray" bench builtin:marschner-lobb:256 --size 1024x933 --frames "$bench_frames" -q --force \
  --stats "$out/bench_default.json"

# ---- (d) thread scaling, kernel settings of the micro-benchmark (no skipping, no termination) ----
phase scaling
for t in $threads; do
  log "thread scaling: $t thread(s)"
  "$b/brickray" bench builtin:marschner-lobb:256 --size 1024x933 --frames $((quick ? 4 : 8)) -q \
    --force --threads "$t" --ert 1 --empty-skip 0 --stats "$out/scaling_t$t.json"
done

# ---- (c) VTK's mappers against brickray, same volume, view, transfer function, frames, threads ----
phase vtk
"$b/brickray" render builtin:marschner-lobb:256 --size 1024x933 --opacity ramp:0.1,1,0.5 -q --force \
  -o "$out/brickray.png"
# brickray's side of a pair (its default early termination, as VTK's), with the process's CPU
# time: that of a one-frame run subtracted, it is the CPU of the frames but the last (the last
# frame and a one-frame run's only frame are the same view).
brb() { # threads, tag[, frames]
  /usr/bin/time -f "%U %S" -o "$out/pair_br_$2.cpu" "$b/brickray" bench builtin:marschner-lobb:256 \
    --size 1024x933 --frames "${3:-$vtk_frames}" -q --force --opacity ramp:0.1,1,0.5 --threads "$1" \
    --stats "$out/pair_br_$2.json"
}
for t in $vtk_threads; do
  brb "$t" "one_t$t" 1
  for m in fixed gpu; do
    log "VTK $m mapper, $t thread(s), $vtk_frames frames, between two brickray runs"
    brb "$t" "${m}_t${t}_a"
    LP_NUM_THREADS=$t xvfb-run -a -s "-screen 0 1280x1024x24" "$vtkpy" bench/paraview_baseline.py \
      --mapper $m --threads "$t" --frames "$vtk_frames" --out "$out/vtk_${m}_t$t.png" \
      --json "$out/vtk_${m}_t$t.json" >"$out/vtk_${m}_t$t.txt" 2>&1 ||
      die "VTK $m mapper failed: see $out/vtk_${m}_t$t.txt"
    brb "$t" "${m}_t${t}_b"
  done
done
phase end
busy1=$(busy)
times >"$out/times.txt" # in this shell (not a subshell): line 2 is its waited-for children's CPU
{
  awk -v a="$t_start" -v b="$(date +%s.%N)" 'BEGIN{print "wall_s", b - a}'
  awk -v a="$busy0" -v b="$busy1" -v hz="$(getconf CLK_TCK)" 'BEGIN{print "busy_s", (b - a) / hz}'
  sed -n 2p "$out/times.txt" | tr ms '  ' | awk '{print "own_cpu_s", $1 * 60 + $2 + $3 * 60 + $4}'
  echo "load_end $(cut -d' ' -f1-3 /proc/loadavg)"
} >>"$out/meta.txt"
"$vtkpy" bench/kernel_report.py "$out"
echo
echo "files (pictures, JSON, logs): $out"

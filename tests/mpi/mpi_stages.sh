#!/usr/bin/env bash
# Real MPI: the stats' stages say what they measure (docs/design.md §7). At P = 2 and 3, for a
# few compositors: every stage ≥ 0, the stages (means over ranks) add up to at most the frame,
# the per-rank spread brackets the mean, and the cost model's keys are there and positive.
# Then a deliberately unbalanced run: at P = 2 the view (along x, zoomed on z = 0.5) keeps the
# z < 0 rank's brick off screen, so that rank renders almost nothing and idles in `wait` until
# the other's partial image is ready. Its wait must cover at least half the render gap
# (render_s_max - render_s_min): the barrier cannot release it before the slow rank arrives, and
# the half allows for the two ranks starting the frame up to (gap / 2) apart on a loaded machine;
# the gap itself is ~60 ms here against scheduling slices of a few ms. Charging that idle time to
# `composite`, as brickray did before, or to nothing fails it. It takes the contiguous layout (one
# box a rank): the default spread layout gives every rank bricks on both sides, balancing it.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$1"
fails=0 passes=0
check() {  # name, stats file, python condition script reading s (the stats)
  if why=$(python3 - "$2" "$3" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); st = s['stages_mean_s']; errs = []
exec(sys.argv[2])
if errs: print('; '.join(errs)); sys.exit(1)
PY
  ); then passes=$((passes + 1)); else fails=$((fails + 1)); echo "FAIL $1: $why"; fi
}
sane='
for k in ["metadata", "overhead", "render", "wait", "composite", "other"]:
    if not st.get(k, -1) >= 0: errs.append("stage %s is %r" % (k, st.get(k)))
if sum(st.values()) > s["mean_frame_s"] * (1 + 1e-9) + 1e-9:
    errs.append("stages add up to %r > frame %r" % (sum(st.values()), s["mean_frame_s"]))
if not s["render_s_min"] <= st["render"] * (1 + 1e-9) + 1e-12 <= s["render_s_max"] * (1 + 2e-9) + 2e-12:
    errs.append("render %r not within [%r, %r]" % (st["render"], s["render_s_min"], s["render_s_max"]))
if not st["wait"] <= s["wait_s_max"] * (1 + 1e-9) + 1e-12: errs.append("wait above wait_s_max")
if not st["composite"] <= s["composite_s_max"] * (1 + 1e-9) + 1e-12: errs.append("composite above composite_s_max")
P = s["ranks"]
if not P * s["samples_per_rank_min"] <= s["samples_per_frame"] * (1 + 1e-9) <= P * s["samples_per_rank_max"] * (1 + 2e-9):
    errs.append("samples_per_frame outside ranks x [min, max] per rank")
for k in ["cost_alpha_s", "cost_bytes_per_s", "cost_s_per_pixel", "cost_s_per_pixel_copied",
          "composite_predicted_s", "composite_cpu_s_max", "composite_cpu_s_max_median"]:
    if not s[k] > 0: errs.append("%s is %r, not positive" % (k, s[k]))
# Per frame: the compositor that ran it (the one named, or for auto one of the scheduled
# algorithms, the last frame being the one the run names) and its work, whose median is the
# median the run reports.
cf, wf = s.get("compositor_frames", []), s.get("composite_cpu_s_frames", [])
if len(cf) != s["frames"] or len(wf) != s["frames"]:
    errs.append("%d compositor_frames, %d composite_cpu_s_frames for %d frames" % (len(cf), len(wf), s["frames"]))
elif cf[-1] != s["compositor"] or not all(c in ("direct-send", "binary-swap", "radix-k", "tree", "reduce") for c in cf):
    errs.append("compositor_frames %r against compositor %r" % (cf, s["compositor"]))
elif abs(sorted(wf)[(len(wf) - 1) // 2] + sorted(wf)[len(wf) // 2] - 2 * s["composite_cpu_s_max_median"]) > 1e-12:
    errs.append("the median of composite_cpu_s_frames %r is not composite_cpu_s_max_median %r" % (wf, s["composite_cpu_s_max_median"]))
# CPU seconds of compositing work, less the spin of its waits, never exceed the wall time by
# more than the granularity of the clocks (one thread a rank).
if not s["composite_cpu_s_max"] <= s["composite_s_max"] * 1.05 + 2e-3:
    errs.append("composite_cpu_s_max %r above composite_s_max %r" % (s["composite_cpu_s_max"], s["composite_s_max"]))
'
vol=builtin:marschner-lobb:48
for P in 2 3; do
  for comp in binary-swap tree auto; do
    if timeout 120 "${MPIRUN[@]}" $P "$BR" bench $vol --size 96x80 --frames 3 --threads 1 -q \
        --compositor $comp --stats "p$P-$comp.json"; then
      check "P=$P $comp stages" "p$P-$comp.json" "$sane"
    else
      fails=$((fails + 1)); echo "FAIL P=$P $comp: mpirun exited non-zero"
    fi
  done
done
echo '{"focus":[0,0,0.5],"viewNormal":[1,0,0],"viewUp":[0,1,0],"imageZoom":4}' > half.json
if timeout 120 "${MPIRUN[@]}" 2 "$BR" bench builtin:marschner-lobb:64 --size 256x256 --frames 3 \
    --threads 1 --ert 1 -q --view half.json --compositor binary-swap --stats unbalanced.json \
    --brick-assignment contiguous --bricks-per-rank 1; then
  check "P=2 unbalanced" unbalanced.json "$sane"'
if not s["samples_per_rank_min"] < 0.01 * s["samples_per_rank_max"]:
    errs.append("the off-screen rank sampled %r of %r: the view does not unbalance" % (s["samples_per_rank_min"], s["samples_per_rank_max"]))
gap = s["render_s_max"] - s["render_s_min"]
if not s["wait_s_max"] >= 0.5 * gap:
    errs.append("wait_s_max %r is below half the render gap %r" % (s["wait_s_max"], gap))
'
else
  fails=$((fails + 1)); echo "FAIL P=2 unbalanced: mpirun exited non-zero"
fi
echo "mpi_stages: $passes passed, $fails failed"
[ $fails -eq 0 ]

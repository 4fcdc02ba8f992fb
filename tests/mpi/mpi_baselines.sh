#!/usr/bin/env bash
# Real MPI: the baselines (--renderer sort-middle|slivr, docs/design.md §8) give brickray's
# picture at P in {1,2,3,4}, perspective and orthographic: sort-middle within 2 levels of one
# brickray process (it ends each pixel's sorted samples at --ert, as one process ends its rays),
# slivr within 3 of brickray at the same P (both end each brick's rays at --ert; with --ert 1,
# within 3 of one process). Measured: at most 1 level (float rounding to 8 bits). The stats name
# the renderer and its exchange and carry the stages, samples and peak memory; bench runs. And
# the comparison catches a wrong lattice: brickray on a lattice 0.8 times as fine differs by more.
# Also shaded, and with 3 bricks a rank zoomed so that some are off screen.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$1"
fails=0 passes=0
vol=builtin:marschner-lobb:33x29x31
common=(--size 72x60 --azimuth 35 --elevation 20 -q)
check() {  # name, reference, image, tolerance
  if out=$("$BR" compare "$2" "$3" --tolerance "$4" 2>&1); then
    passes=$((passes + 1))
  else
    fails=$((fails + 1)); echo "FAIL $1: $out"
  fi
}
stats() {  # name, stats file, renderer, exchange, ranks
  if why=$(python3 - "$2" "$3" "$4" "$5" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
want = {'renderer': sys.argv[2], 'compositor': sys.argv[3], 'ranks': int(sys.argv[4]),
        'threads_per_rank': 1, 'simd': 'scalar'}
bad = ['%s is %r, not %r' % (k, s.get(k), v) for k, v in want.items() if s.get(k) != v]
for k in ['samples_per_frame', 'peak_rss_bytes_max', 'peak_rss_bytes_sum', 'mean_frame_s']:
    if not s.get(k, 0) > 0: bad.append('%s is %r' % (k, s.get(k)))
st = s.get('stages_mean_s', {})
for k in ['metadata', 'overhead', 'render', 'wait', 'composite', 'other']:
    if k not in st: bad.append('no stage ' + k)
if not st.get('render', 0) > 0: bad.append('render stage is %r' % st.get('render'))
if int(sys.argv[4]) > 1 and not s.get('composite_bytes_sent_total', 0) > 0: bad.append('no bytes sent')
print('; '.join(bad)); sys.exit(1 if bad else 0)
PY
  ); then passes=$((passes + 1)); else fails=$((fails + 1)); echo "FAIL $1 stats: $why"; fi
}
run() {  # P, output stem, args...
  local P=$1 out=$2; shift 2
  timeout 120 "${MPIRUN[@]}" "$P" "$BR" render $vol "${common[@]}" "$@" --out "$out.png" \
    --stats "$out.json" || { fails=$((fails + 1)); echo "FAIL mpirun -np $P $* exited non-zero"; return 1; }
}
for proj in --perspective --ortho; do
  "$BR" render $vol "${common[@]}" $proj --out ref.png || { echo "FAIL reference render"; exit 1; }
  "$BR" render $vol "${common[@]}" $proj --ert 1 --out ref1.png || { echo "FAIL reference render"; exit 1; }
  for P in 1 2 3 4; do
    run $P sm$P $proj --renderer sort-middle && check "sort-middle P=$P $proj" ref.png sm$P.png 2 &&
      stats "sort-middle P=$P" sm$P.json sort-middle sort-middle $P
    run $P sme$P $proj --renderer sort-middle --ert 1 && check "sort-middle P=$P $proj --ert 1" ref1.png sme$P.png 2
    run $P br$P $proj --compositor direct-send &&
      run $P sl$P $proj --renderer slivr && check "slivr P=$P $proj" br$P.png sl$P.png 3 &&
      stats "slivr P=$P" sl$P.json slivr direct-send $P
    run $P sle$P $proj --renderer slivr --ert 1 && check "slivr P=$P $proj --ert 1" ref1.png sle$P.png 3
  done
done
# Shaded (ghost 2: gradients cross rank boundaries), against one shaded brickray process.
"$BR" render $vol "${common[@]}" --shade --ert 1 --out refs.png || { echo "FAIL shaded reference"; exit 1; }
for r in sort-middle slivr; do
  run 3 s$r --renderer $r --shade --ert 1 && check "$r P=3 --shade" refs.png s$r.png 2
done
# Several bricks a rank, zoomed so that some bricks are off screen.
"$BR" render $vol "${common[@]}" --zoom 2.5 --ert 1 --out refz.png || { echo "FAIL zoomed reference"; exit 1; }
for r in sort-middle slivr; do
  run 3 z$r --renderer $r --zoom 2.5 --ert 1 --bricks-per-rank 3 && check "$r P=3 x 3 bricks zoomed" refz.png z$r.png 2
done
# The comparison would catch a wrong lattice: sort-middle's picture against brickray's on a
# lattice 0.8 times as fine must fail at the tolerance the checks above pass with.
"$BR" render $vol "${common[@]}" --sampling-rate 1.25 --out lattice.png
if "$BR" compare lattice.png sm2.png --tolerance 2 >/dev/null; then
  fails=$((fails + 1)); echo "FAIL a different lattice passed the comparison"
else passes=$((passes + 1)); fi
# bench with a baseline: the frame-rate protocol and its stats.
if timeout 120 "${MPIRUN[@]}" 2 "$BR" bench $vol --size 72x60 --frames 3 -q --renderer sort-middle \
    --stats bench.json; then
  stats "bench sort-middle P=2" bench.json sort-middle sort-middle 2
  python3 -c "import json,sys; s=json.load(open('bench.json')); sys.exit(0 if s['frames']==3 and len(s['frame_s'])==3 else 1)" &&
    passes=$((passes + 1)) || { fails=$((fails + 1)); echo "FAIL bench stats do not carry 3 frames"; }
else
  fails=$((fails + 1)); echo "FAIL bench --renderer sort-middle exited non-zero"
fi
echo "mpi_baselines: $passes passed, $fails failed"
[ $fails -eq 0 ]

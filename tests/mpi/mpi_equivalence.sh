#!/usr/bin/env bash
# Real MPI: mpirun -np P brickray render equals one process for P in {1,2,3,4,5,7,8} and every
# compositor (small volume and image so the sweep stays within a couple of minutes on 2 cores;
# the threads-as-ranks tests cover the big sweep). Tolerance, in 8-bit levels: 1 with early
# termination off (the samples are the same; only the grouping of the float sums differs, by
# ~2e-7, which can move a channel across a rounding boundary by one level and no more), 3 with
# the default (a brick may stop at a slightly different opacity). Also shaded (ghost 2: the
# gradients cross rank boundaries) at P = 2, 3, 5 and jittered at P = 3, against one process.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$1"
fails=0 passes=0
common=(--size 72x60 --threads 1 --azimuth 35 --elevation 20 -q)
check() {  # name, reference, image, tolerance
  if out=$("$BR" compare "$2" "$3" --tolerance "$4" 2>&1); then
    passes=$((passes + 1))
  else
    fails=$((fails + 1)); echo "FAIL $1: $out"
  fi
}
vol=builtin:marschner-lobb:33x29x31
for proj in --perspective --ortho; do
  "$BR" render $vol "${common[@]}" $proj --ert 1 --out ref.png || { echo "FAIL reference render"; exit 1; }
  for P in 1 2 3 4 5 7 8; do
    for comp in direct-send binary-swap radix-k tree reduce auto; do
      if timeout 120 "${MPIRUN[@]}" "$P" "$BR" render $vol "${common[@]}" $proj --ert 1 \
          --compositor $comp --out "p$P-$comp.png" --stats "p$P-$comp.json"; then
        check "P=$P $comp $proj" ref.png "p$P-$comp.png" 1
        grep -q "\"ranks\": $P" "p$P-$comp.json" || { fails=$((fails + 1)); echo "FAIL P=$P $comp: stats do not say $P ranks"; }
      else
        fails=$((fails + 1)); echo "FAIL P=$P $comp $proj: mpirun exited non-zero"
      fi
    done
  done
done
# Shaded and jittered: the same picture as one process, ERT off.
for extra in --shade --jitter; do
  "$BR" render $vol "${common[@]}" $extra --ert 1 --out "ref$extra.png" || { echo "FAIL reference render $extra"; exit 1; }
  for P in 2 3 5; do
    [[ $extra == --jitter && $P != 3 ]] && continue
    if timeout 120 "${MPIRUN[@]}" "$P" "$BR" render $vol "${common[@]}" $extra --ert 1 --out "p$P$extra.png"; then
      check "P=$P $extra" "ref$extra.png" "p$P$extra.png" 1
    else
      fails=$((fails + 1)); echo "FAIL P=$P $extra: mpirun exited non-zero"
    fi
  done
done
# Default early termination, zoomed so some ranks' bricks are off screen.
"$BR" render $vol "${common[@]}" --zoom 2.5 --out refz.png
for P in 3 8; do
  timeout 120 "${MPIRUN[@]}" $P "$BR" render $vol "${common[@]}" --zoom 2.5 --out z$P.png &&
    check "P=$P zoomed, ERT on" refz.png z$P.png 3 || { fails=$((fails + 1)); echo "FAIL P=$P zoomed"; }
done
# The default decomposition spreads 4 bricks a rank over the volume (fragments interleave in the
# order) and, with termination on, exchanges opacity between ranks; rear bricks then add at most
# 1 - ert = 2.55 levels, so 3 levels, as above. The old layout (one convex box a rank) as well.
"$BR" render $vol "${common[@]}" --out refd.png
"$BR" render $vol "${common[@]}" --ert 1 --out refc.png
for P in 2 3 4 5; do
  timeout 120 "${MPIRUN[@]}" $P "$BR" render $vol "${common[@]}" --out d$P.png &&
    check "P=$P spread, opacity exchange" refd.png d$P.png 3 || { fails=$((fails + 1)); echo "FAIL P=$P opacity exchange"; }
  timeout 120 "${MPIRUN[@]}" $P "$BR" render $vol "${common[@]}" --ert 1 --brick-assignment contiguous \
      --bricks-per-rank 1 --out c$P.png &&
    check "P=$P contiguous" refc.png c$P.png 1 || { fails=$((fails + 1)); echo "FAIL P=$P contiguous"; }
done
echo "mpi_equivalence: $passes passed, $fails failed"
[ $fails -eq 0 ]

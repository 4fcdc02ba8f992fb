#!/usr/bin/env bash
# Real MPI: mpirun -np P brickray render equals one process for P in {1,2,3,4,5,7,8} and every
# compositor (small volume and image so the sweep stays within a couple of minutes on 2 cores;
# the threads-as-ranks tests cover the big sweep). Tolerance: 1/255 with early termination off
# (samples are bit-identical; only the grouping of `over` differs), 3/255 with the default.
set -u
BR=$(readlink -f "$1")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
MPIRUN=(mpirun --oversubscribe --allow-run-as-root -np)
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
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
# Default early termination, zoomed so some ranks' bricks are off screen.
"$BR" render $vol "${common[@]}" --zoom 2.5 --out refz.png
for P in 3 8; do
  timeout 120 "${MPIRUN[@]}" $P "$BR" render $vol "${common[@]}" --zoom 2.5 --out z$P.png &&
    check "P=$P zoomed, ERT on" refz.png z$P.png 3 || { fails=$((fails + 1)); echo "FAIL P=$P zoomed"; }
done
echo "mpi_equivalence: $passes passed, $fails failed"
[ $fails -eq 0 ]

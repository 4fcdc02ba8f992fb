#!/usr/bin/env bash
# Bad input under mpirun -np 3: every rank reaches the same verdict, the job ends within seconds
# with a non-zero status and exactly one message (printed by rank 0), never a hang.
set -u
BR=$(readlink -f "$1")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
fails=0 passes=0
expect_fail() {  # name, then brickray arguments
  local name=$1; shift
  timeout 60 mpirun --oversubscribe --allow-run-as-root -np 3 "$BR" "$@" >out.txt 2>err.txt
  local rc=$?
  local lines
  lines=$(grep -c "^brickray: " err.txt)
  if [ $rc -eq 124 ]; then fails=$((fails + 1)); echo "FAIL $name: hung (killed after 60 s)"
  elif [ $rc -eq 0 ]; then fails=$((fails + 1)); echo "FAIL $name: exit status 0"
  elif [ "$lines" != 1 ]; then fails=$((fails + 1)); echo "FAIL $name: $lines messages:"; cat err.txt
  elif grep -q "internal error" err.txt; then fails=$((fails + 1)); echo "FAIL $name: internal error"; cat err.txt
  else passes=$((passes + 1)); echo "ok   $name: $(grep '^brickray: ' err.txt)"; fi
}
printf 'DATA_FILE: nothere.raw\nDATA_SIZE: 8 8 8\nDATA_FORMAT: FLOAT\n' > missing.bov
head -c 1000 /dev/zero > short_8x8x8_float32.raw
expect_fail "missing file" render nothere.nii.gz --out x.png
expect_fail "unknown builtin" render builtin:teapot --out x.png
expect_fail "BOV data file missing" render missing.bov --out x.png
expect_fail "raw size mismatch" render short_8x8x8_float32.raw --out x.png
expect_fail "bad option value" render builtin:marschner-lobb:16 --size 0x0 --out x.png
expect_fail "unknown compositor" render builtin:marschner-lobb:16 --compositor bogus --out x.png
expect_fail "more ranks than cells" render builtin:marschner-lobb:2 --bricks-per-rank 1 --out x.png
expect_fail "unwritable output" render builtin:marschner-lobb:16 --size 16x16 --out /nonexistent/x.png
[ -e x.png ] && { fails=$((fails + 1)); echo "FAIL an output file was left behind"; }
echo "mpi_errors: $passes passed, $fails failed"
[ $fails -eq 0 ]

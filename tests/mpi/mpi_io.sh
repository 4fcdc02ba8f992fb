#!/usr/bin/env bash
# Parallel reads under real mpirun: every rank reads only its bricks + ghosts straight from the
# file, with MPI-IO collective (two-phase) and independent reads, and the picture is the one a
# single process makes from the same values (tolerance 1/255: compositing order may round the
# last bit differently; the values read are exact). Also: a sparse file over 2 GiB and 2^31
# values (64-bit offsets end to end, no whole-file buffer), BOV bricklets, a .visit time series,
# and a rank that fails to read its part (one verdict, no hang).
# Usage: bash mpi_io.sh BRICKRAY_EXE DATA_DIR
set -u
source "$(dirname "$0")/../app/lib.sh"
br_init "$@"
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
cd "$T" || exit 2
run() {  # np, then brickray arguments; stdout+stderr to run.log
  local np=$1; shift
  timeout 300 mpirun --oversubscribe --allow-run-as-root -np "$np" "$BR" "$@" >run.log 2>&1
}
same() {  # name, reference png, png
  if "$BR" compare "$2" "$3" --tolerance 1 >cmp.log 2>&1; then br_pass "$1"
  else br_fail "$1" "$(tail -1 cmp.log)"; fi
}
render_case() {  # name, np, reference, input, extra arguments...
  local name=$1 np=$2 ref=$3 input=$4; shift 4
  local out="out_${BR_CASE_N}_$RANDOM.png"
  BR_CASE_N=$((BR_CASE_N + 1))
  if ! run "$np" render "$input" --size 96x96 --background 0,0,0 --out "$out" "$@"; then
    br_fail "$name" "exit $?: $(tail -3 run.log)"; return
  fi
  same "$name" "$ref" "$out"
}

# The values: a smooth blob on a 48x40x36 float32 grid (longest in x, so P = 3 cuts across x and
# MPI-IO reads those bricks' whole rows and cuts them in memory), written as raw, as big-endian BOV with a
# byte offset, as 4x2x3 BOV bricklets (12x20x12 each) and as a two-step .visit series.
/usr/bin/python3 - <<'PY' || { echo "mpi_io: Debian python3 with numpy (python3-numpy) is required"; exit 1; }
import numpy as np
z, y, x = np.mgrid[0:36, 0:40, 0:48].astype(np.float32)
v = np.exp(-((x - 20) ** 2 / 150 + (y - 22) ** 2 / 90 + (z - 17) ** 2 / 60)) + 0.3 * np.sin(x / 5)
v = v.astype('<f4')
v.tofile('blob_48x40x36_float32.raw')
with open('blob_be.dat', 'wb') as f:
    f.write(b'\0' * 16)
    f.write(v.astype('>f4').tobytes())
open('blob_be.bov', 'w').write('DATA_FILE: blob_be.dat\nDATA_SIZE: 48 40 36\nDATA_FORMAT: FLOAT\n'
                               'DATA_ENDIAN: BIG\nBYTE_OFFSET: 16\nBRICK_SIZE: 47 39 35\n')
i = 0
for bz in range(3):
    for by in range(2):
        for bx in range(4):
            v[bz*12:(bz+1)*12, by*20:(by+1)*20, bx*12:(bx+1)*12].tofile('part%02d.bin' % i)
            i += 1
open('bricklets.bov', 'w').write('DATA_FILE: part%02d.bin\nDATA_SIZE: 48 40 36\n'
                                 'DATA_FORMAT: FLOAT\nDATA_BRICKLETS: 12 20 12\nBRICK_SIZE: 47 39 35\n')
(v[::-1] * 0.5).astype('<f4').tofile('step0.raw')
open('step0.bov', 'w').write('DATA_FILE: step0.raw\nDATA_SIZE: 48 40 36\nDATA_FORMAT: FLOAT\n'
                             'BRICK_SIZE: 47 39 35\nTIME: 0\n')
open('step1.bov', 'w').write('DATA_FILE: blob_48x40x36_float32.raw\nDATA_SIZE: 48 40 36\n'
                             'DATA_FORMAT: FLOAT\nBRICK_SIZE: 47 39 35\nTIME: 10\n')
open('run.visit', 'w').write('step0.bov\nstep1.bov\n')
PY
RAW=blob_48x40x36_float32.raw
TF=(--range 0:1.3)  # one value range for every input, so that only the values can differ
run 1 render "$RAW" --size 96x96 --background 0,0,0 --out ref.png "${TF[@]}" \
  || { br_fail "reference render" "$(tail -3 run.log)"; br_finish; exit; }
if python3 "$T/pngcheck.py" ref.png content 96 96; then br_pass "reference shows the volume"
else br_fail "reference shows the volume" "blank"; fi

for io in collective independent; do
  render_case "raw, 3 ranks, $io" 3 ref.png "$RAW" --io "$io" "${TF[@]}"
  render_case "raw, 4 ranks x 3 bricks, $io" 4 ref.png "$RAW" --io "$io" --bricks-per-rank 3 "${TF[@]}"
  render_case "big-endian BOV with offset, 3 ranks, $io" 3 ref.png blob_be.bov --io "$io" "${TF[@]}"
done
render_case "BOV bricklets, 1 rank" 1 ref.png bricklets.bov "${TF[@]}"
render_case "BOV bricklets, 3 ranks" 3 ref.png bricklets.bov "${TF[@]}"
render_case ".visit series step 1, 3 ranks" 3 ref.png run.visit --time 1 "${TF[@]}"
run 3 render run.visit --time 0 --size 96x96 --background 0,0,0 --out step0.png "${TF[@]}"
if "$BR" compare ref.png step0.png --tolerance 1 >/dev/null 2>&1; then
  br_fail ".visit step 0 differs from step 1" "the same picture"
else br_pass ".visit step 0 differs from step 1"; fi

# A sparse uint8 file of 1400x1300x1200 = 2,184,000,000 values (over 2^31 values and bytes):
# zero except a 100^3 cube of 200 in the far corner, so every offset past 2 GiB must be right.
"$BR_PY" - <<'PY'
f = open('big_1400x1300x1200_uint8.raw', 'wb')
f.truncate(1400 * 1300 * 1200)
row = bytes([200]) * 100
for z in range(1100, 1200):
    for y in range(1200, 1300):
        f.seek((z * 1300 + y) * 1400 + 1300)
        f.write(row)
f.close()
PY
BIG=big_1400x1300x1200_uint8.raw
VIEW=(--size 64x64 --background 0,0,0 --opacity flat:0.5 --range 0:255)
if run 1 render "$BIG" "${VIEW[@]}" --out big1.png --stats big1.json; then
  if python3 "$T/pngcheck.py" big1.png content 64 64; then br_pass "sparse 2 GiB file, 1 process"
  else br_fail "sparse 2 GiB file, 1 process" "the far corner's cube is missing"; fi
  # One 2.2 GB brick would pass 32-bit offsets: the decomposition makes 2, and says so.
  bpr=$("$BR_PY" -c "import json; print(json.load(open('big1.json'))['bricks_per_rank'])")
  if [ "$bpr" = 2 ] && grep -q "^brickray: note: --bricks-per-rank 1 asked, 2 ran" run.log; then
    br_pass "sparse 2 GiB file, 1 process: 2 bricks ran, as the stats and stderr say"
  else br_fail "sparse 2 GiB file, 1 process: bricks" "bricks_per_rank $bpr; stderr: $(head -3 run.log)"; fi
else br_fail "sparse 2 GiB file, 1 process" "$(tail -3 run.log)"; fi
for io in collective; do  # (independent MPI-IO is covered above; each run here takes a while)
  if run 3 render "$BIG" "${VIEW[@]}" --io "$io" --out "big3_$io.png" --stats "big3_$io.json"; then
    same "sparse 2 GiB file, 3 ranks, $io" big1.png "big3_$io.png"
    # Each rank holds a third of the volume (+ ghosts): a whole-file buffer would show here.
    rss=$("$BR_PY" -c "import json; print(int(json.load(open('big3_$io.json'))['peak_rss_bytes_max']))")
    # Under AddressSanitizer its shadow (1/8 of what is touched) and allocator redzones come on
    # top (measured 1.23e9 there): 1.6e9 still refuses a whole-file buffer (2.18e9 alone).
    limit=1100000000
    ldd "$BR" 2>/dev/null | grep -q libasan && limit=1600000000
    if [ "$rss" -lt "$limit" ]; then br_pass "sparse 2 GiB file, 3 ranks, $io: peak RSS per rank $rss bytes"
    else br_fail "sparse 2 GiB file, 3 ranks, $io" "peak RSS per rank $rss bytes (over $limit)"; fi
  else br_fail "sparse 2 GiB file, 3 ranks, $io" "$(tail -3 run.log)"; fi
done
rm -f "$BIG"

# A rank that fails to read its part: a gzip NIfTI-1 (header written here by the standard's
# layout) cut short at 80% of its stream. Its header opens on every rank; the volume is
# longest in z, so only the rank whose bricks lie past the cut fails, and every rank must end
# with the one verdict.
/usr/bin/python3 - <<'PY'
import gzip, struct
import numpy as np
hdr = bytearray(348)
struct.pack_into('<i', hdr, 0, 348)
struct.pack_into('<8h', hdr, 40, 3, 24, 24, 240, 1, 1, 1, 1)
struct.pack_into('<hh', hdr, 70, 16, 32)  # datatype float32, bitpix
struct.pack_into('<8f', hdr, 76, 1, 1, 1, 1, 1, 1, 1, 1)
struct.pack_into('<f', hdr, 108, 352.0)
hdr[344:348] = b'n+1\0'
v = np.random.default_rng(1).random((240, 24, 24), dtype=np.float32)
data = gzip.compress(bytes(hdr) + b'\0' * 4 + v.tobytes())
open('cut.nii.gz', 'wb').write(data[:int(len(data) * 0.8)])
PY
timeout 120 mpirun --oversubscribe --allow-run-as-root -np 3 "$BR" render cut.nii.gz --size 32x32 \
  --out cut.png >cut.out 2>cut.err
rc=$?
msgs=$(grep -c "^brickray: " cut.err)
if [ $rc -eq 124 ]; then br_fail "truncated gzip under 3 ranks" "hung"
elif [ $rc -eq 0 ] || [ "$msgs" != 1 ] || [ -e cut.png ]; then
  br_fail "truncated gzip under 3 ranks" "exit $rc, $msgs messages: $(head -3 cut.err)"
else br_pass "truncated gzip under 3 ranks: $(grep '^brickray: ' cut.err)"; fi
br_finish

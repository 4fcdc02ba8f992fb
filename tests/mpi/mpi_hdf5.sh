#!/usr/bin/env bash
# Parallel HDF5 under real MPI: a chunked, gzip+shuffle, big-endian dataset and a contiguous one
# (written by h5py), rendered with mpirun -np 1 and -np 3 in both --io modes, must equal the same
# values read from a raw file in one process (tolerance 1/255, early termination off). Bad input
# (a missing dataset, damaged compressed chunks) must end every rank with one message, no hang.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$1"
fails=0 passes=0
fail() { fails=$((fails + 1)); echo "FAIL $*"; }

# Debian's python3 has python3-h5py; a pyenv or virtualenv python3 on PATH usually does not.
PY=
for p in /usr/bin/python3 python3; do
  if $p -c 'import h5py, numpy' 2>/dev/null; then PY=$p; break; fi
done
[ -n "$PY" ] || { echo "FAIL no python3 imports h5py and numpy (apt-get install python3-h5py)"; exit 1; }
"$PY" - <<'EOF' || { echo "FAIL the h5py writer failed"; exit 1; }
import numpy as np
import h5py

nx, ny, nz = 41, 36, 30
z, y, x = np.meshgrid(np.linspace(-1, 1, nz), np.linspace(-1, 1, ny), np.linspace(-1, 1, nx),
                      indexing="ij")
v = (np.exp(-4 * (x * x + y * y + z * z)) + 0.3 * np.sin(5 * x) * np.cos(4 * y + z)).astype("f4")
v.tofile("vol_%dx%dx%d_float32.raw" % (nx, ny, nz))  # x fastest, little-endian
with h5py.File("vol.h5", "w") as f:
    f.create_dataset("fields/gzip", data=v.astype(">f4"), chunks=(7, 9, 11), compression="gzip",
                     shuffle=True)
    f["fields/contiguous"] = v
with h5py.File("damaged.h5", "w") as f:
    d = f.create_dataset("v", data=v, chunks=(6, 36, 41), compression="gzip")
    chunks = [d.id.get_chunk_info(i) for i in range(d.id.get_num_chunks())]
with open("damaged.h5", "r+b") as f:
    for c in chunks[1::2]:  # every other z-slab of chunks: some ranks fail, others do not
        f.seek(c.byte_offset + c.size // 3)
        f.write(bytes(range(0, 250, 25)))
EOF

common=(--size 64x64 --threads 1 --azimuth 30 --elevation 25 --ert 1 -q)
"$BR" render vol_41x36x30_float32.raw "${common[@]}" --out ref.png || { echo "FAIL reference render"; exit 1; }
for var in /fields/gzip /fields/contiguous; do
  for P in 1 3; do
    for io in collective independent; do
      name="$var P=$P --io $io"
      out="p$P-$io-${var##*/}.png"
      if timeout 120 "${MPIRUN[@]}" $P "$BR" render "vol.h5:$var" "${common[@]}" --io $io \
          --out "$out" --stats "$out.json"; then
        if diff=$("$BR" compare ref.png "$out" --tolerance 1 2>&1); then
          passes=$((passes + 1)); echo "ok   $name"
        else
          fail "$name: $diff"
        fi
        grep -q "\"ranks\": $P" "$out.json" || fail "$name: stats do not say $P ranks"
      else
        fail "$name: mpirun exited non-zero"
      fi
    done
  done
done
# --var on a bare file gives the same picture.
timeout 120 "${MPIRUN[@]}" 3 "$BR" render vol.h5 --var /fields/gzip "${common[@]}" --out var.png &&
  "$BR" compare ref.png var.png --tolerance 1 >/dev/null && passes=$((passes + 1)) ||
  fail "--var /fields/gzip under -np 3"

expect_fail() {  # name, then brickray arguments
  local name=$1; shift
  timeout 60 "${MPIRUN[@]}" 3 "$BR" "$@" >out.txt 2>err.txt
  local rc=$? lines
  lines=$(grep -c "^brickray: " err.txt)
  if [ $rc -eq 124 ]; then fail "$name: hung (killed after 60 s)"
  elif [ $rc -eq 0 ]; then fail "$name: exit status 0"
  elif [ "$lines" != 1 ]; then fail "$name: $lines messages:"; cat err.txt
  elif grep -q "internal error" err.txt; then fail "$name: internal error"; cat err.txt
  else passes=$((passes + 1)); echo "ok   $name: $(grep '^brickray: ' err.txt)"; fi
}
expect_fail "missing dataset" render vol.h5:/fields/nothere "${common[@]}" --out x.png
for io in collective independent; do
  expect_fail "damaged chunks, --io $io" render damaged.h5 "${common[@]}" --io $io --out x.png
done
[ -e x.png ] && fail "an output file was left behind"
echo "mpi_hdf5: $passes passed, $fails failed"
[ $fails -eq 0 ]

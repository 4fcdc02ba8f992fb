#!/usr/bin/env bash
# The stats' io says how each reader read under real mpirun, not what --io asked: collective or
# independent where MPI-IO (raw, BOV in one file, raw NRRD in one file, a .visit over those) or
# parallel HDF5 read, per-rank where each rank read its own bricks (gzip NIfTI and NRRD, NetCDF,
# BOV bricklets, builtin volumes, one rank). An --io the user gave that did not apply prints one
# note on stderr (rank 0 only, none under -q); the default --io prints none.
# Usage: bash mpi_io_report.sh BRICKRAY_EXE DATA_DIR
set -u
source "$(dirname "$0")/../app/lib.sh"
br_init "$@"
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
cd "$T" || exit 2
PY=/usr/bin/python3  # Debian's, with numpy, h5py, netCDF4 and nibabel

# One 24x20x16 float32 volume in each format, written here (NRRD headers by the format's
# layout; NIfTI, HDF5 and NetCDF by their own libraries).
$PY - <<'PY' || { echo "mpi_io_report: Debian python3 with numpy, h5py, netCDF4 and nibabel is required"; exit 1; }
import gzip
import numpy as np
import h5py, netCDF4
import nibabel as nib
z, y, x = np.mgrid[0:16, 0:20, 0:24].astype(np.float32)
v = np.exp(-((x - 11) ** 2 + (y - 9) ** 2 + (z - 7) ** 2) / 40).astype('<f4')
v.tofile('v_24x20x16_float32.raw')
open('v.bov', 'w').write('DATA_FILE: v_24x20x16_float32.raw\nDATA_SIZE: 24 20 16\n'
                         'DATA_FORMAT: FLOAT\nBRICK_SIZE: 23 19 15\n')
for i in range(2):
    v[i * 8:(i + 1) * 8].tofile('part%d.bin' % i)
open('bricklets.bov', 'w').write('DATA_FILE: part%d.bin\nDATA_SIZE: 24 20 16\nDATA_FORMAT: FLOAT\n'
                                 'DATA_BRICKLETS: 24 20 8\nBRICK_SIZE: 23 19 15\n')
open('series.visit', 'w').write('v.bov\nv.bov\n')
head = 'NRRD0004\ntype: float\ndimension: 3\nsizes: 24 20 16\nendian: little\n'
open('v.nhdr', 'w').write(head + 'encoding: raw\ndata file: v_24x20x16_float32.raw\n')
open('v.nrrd', 'wb').write((head + 'encoding: gzip\n\n').encode() + gzip.compress(v.tobytes()))
nib.save(nib.Nifti1Image(v.transpose(2, 1, 0), np.eye(4)), 'v.nii.gz')  # x fastest
with h5py.File('v.h5', 'w') as f:
    f.create_dataset('/v', data=v)
with netCDF4.Dataset('v.nc', 'w', format='NETCDF4') as f:
    for n, s in (('z', 16), ('y', 20), ('x', 24)):
        f.createDimension(n, s)
    f.createVariable('v', 'f4', ('z', 'y', 'x'))[:] = v
PY

# case NAME NP EXPECTED_IO NOTE(yes|no) INPUT [brickray options...]: renders INPUT on NP ranks
# with --stats and checks the stats' io and whether stderr holds exactly one note.
case_io() {
  local name=$1 np=$2 want=$3 note=$4 input=$5
  shift 5
  rm -f s.json out.png
  if ! timeout 120 mpirun --oversubscribe --allow-run-as-root -np "$np" "$BR" render "$input" \
      --size 32x32 --out out.png --stats s.json "$@" >run.out 2>run.err; then
    br_fail "$name" "exit $?: $(tail -2 run.err)"; return
  fi
  local got notes
  got=$("$BR_PY" -c "import json; print(json.load(open('s.json'))['io'])")
  notes=$(grep -c "^brickray: note: --io" run.err)
  if [[ "$got" != "$want" ]]; then br_fail "$name" "io is '$got', not '$want'"
  elif [[ $note == yes && ( $notes != 1 || $(grep -c "(io: $want)" run.err) != 1 ) ]]; then
    br_fail "$name" "$notes notes on stderr, not one saying io: $want: $(head -3 run.err)"
  elif [[ $note == no && $notes != 0 ]]; then br_fail "$name" "a note nobody asked for: $(head -1 run.err)"
  elif [[ $note == yes ]]; then br_pass "$name: io $got; $(grep '^brickray: note' run.err)"
  else br_pass "$name: io $got, no note"; fi
}

RAW=v_24x20x16_float32.raw
for io in collective independent; do
  case_io "raw, 2 ranks, --io $io" 2 "$io" no "$RAW" --io "$io"
  case_io "BOV in one file, 3 ranks, --io $io" 3 "$io" no v.bov --io "$io"
  case_io "raw NRRD in one file, 2 ranks, --io $io" 2 "$io" no v.nhdr --io "$io"
  case_io ".visit over BOV, 2 ranks, --io $io" 2 "$io" no series.visit --io "$io" --time 1
  case_io "HDF5, 2 ranks, --io $io" 2 "$io" no v.h5 --io "$io"
done
case_io "raw, 2 ranks, default --io" 2 collective no "$RAW"
case_io "raw, 1 rank, default --io" 1 per-rank no "$RAW"
case_io "raw, 1 rank, --io collective" 1 per-rank yes "$RAW" --io collective
case_io "gzip NIfTI, 2 ranks, --io collective" 2 per-rank yes v.nii.gz --io collective
case_io "gzip NIfTI, 2 ranks, --io independent" 2 per-rank yes v.nii.gz --io independent
case_io "gzip NIfTI, 2 ranks, --io collective -q" 2 per-rank no v.nii.gz --io collective -q
case_io "gzip NIfTI, 2 ranks, default --io" 2 per-rank no v.nii.gz
case_io "gzip NRRD, 2 ranks, --io collective" 2 per-rank yes v.nrrd --io collective
case_io "NetCDF, 2 ranks, --io collective" 2 per-rank yes v.nc --io collective
case_io "BOV bricklets, 2 ranks, --io collective" 2 per-rank yes bricklets.bov --io collective
case_io "builtin, 2 ranks, --io collective" 2 per-rank yes builtin:marschner-lobb:16 --io collective
br_finish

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
  last_rc=$rc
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
# The kind of error crosses ranks with the verdict: rank 0 alone checks the output name, and
# every rank must exit with the usage status 2 (mpirun reports the first rank to exit non-zero,
# often not rank 0, so a kind lost on the way shows as status 1).
expect_fail "output name of an unknown format" render builtin:marschner-lobb:16 --size 16x16 --out x.tiff
[ "$last_rc" = 2 ] || { fails=$((fails + 1)); echo "FAIL output name of an unknown format: exit status $last_rc, not 2"; }
# The readers of issue 4: each refusal reaches every rank as one verdict.
head -c 100 /dev/zero >short.raw
printf 'NRRD0004\ntype: float\ndimension: 3\nsizes: 8 8 8\nencoding: bzip2\nendian: little\n\nxx' >bz.nrrd
printf 'NRRD0004\ntype: float\ndimension: 3\nsizes: 8 8 8\nencoding: raw\nendian: little\ndata file: short.raw\n' >short.nhdr
printf 'NRRD0004\ntype: long long\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nendian: little\n\n' >i64.nrrd
head -c 64 /dev/zero >>i64.nrrd
printf '# vtk DataFile Version 3.0\ncut\nBINARY\nDATASET STRUCTURED_POINTS\nDIMENSIONS 4 4 4\nORIGIN 0 0 0\nSPACING 1 1 1\nPOINT_DATA 64\nSCALARS v float 1\nLOOKUP_TABLE default\n' >cut.vtk
head -c 10 /dev/zero >>cut.vtk
printf 'DATA_FILE: part%%d.bin\nDATA_SIZE: 8 8 8\nDATA_FORMAT: FLOAT\nDATA_BRICKLETS: 4 8 8\n' >bricklets.bov
head -c 1024 /dev/zero >part0.bin
printf 'DATA_FILE: short.raw\nDATA_SIZE: 5 5 1\nDATA_FORMAT: FLOAT\n' >step0.bov
printf 'DATA_FILE: short.raw\nDATA_SIZE: 5 1 1\nDATA_FORMAT: FLOAT\n' >step1.bov
printf 'step0.bov\nstep1.bov\n' >run.visit
printf 'netcdf t {\ndimensions:\n  z = 2 ;\n  y = 2 ;\n  x = 2 ;\nvariables:\n  float a(z, y, x) ;\n  float flat(y, x) ;\n}\n' >t.cdl
ncgen -o t.nc t.cdl
/usr/bin/python3 -c "import h5py, numpy; h5py.File('flat.h5', 'w')['img'] = numpy.zeros((4, 4), 'f4')"
# A 100-byte .nii.gz declaring 16384^3 float32: every rank refuses before allocating its bricks.
python3 -c "
import gzip, struct
h = bytearray(348)
struct.pack_into('<i', h, 0, 348)
struct.pack_into('<8h', h, 40, 3, 16384, 16384, 16384, 1, 1, 1, 1)
struct.pack_into('<hh', h, 70, 16, 32)
struct.pack_into('<8f', h, 76, 1, 1, 1, 1, 1, 0, 0, 0)
struct.pack_into('<f', h, 108, 352.0)
h[344:348] = b'n+1\\0'
open('huge.nii.gz', 'wb').write(gzip.compress(bytes(h) + bytes(4)))"
expect_fail "NRRD bzip2 encoding" render bz.nrrd --out x.png
expect_fail "nii.gz declaring 16 TiB" render huge.nii.gz --out x.png
grep -q "would hold .* TiB of bricks.*shared by 3 ranks here); use more ranks" err.txt || { fails=$((fails + 1)); echo "FAIL the memory refusal does not name the 3 ranks sharing this machine"; }
expect_fail "NRRD data shorter than its header says" render short.nhdr --out x.png
expect_fail "NRRD 64-bit integers" render i64.nrrd --out x.png
expect_fail "truncated legacy VTK" render cut.vtk --out x.png
expect_fail "BOV bricklet file missing" render bricklets.bov --out x.png
expect_fail ".visit steps that disagree" render run.visit --out x.png
expect_fail "NetCDF unknown variable" render t.nc --var nothere --out x.png
expect_fail "NetCDF 2-D variable" render t.nc --var flat --out x.png
expect_fail "HDF5 2-D dataset" render flat.h5:/img --out x.png
expect_fail "time step out of range" render t.nc --time 3 --out x.png
[ -e x.png ] && { fails=$((fails + 1)); echo "FAIL an output file was left behind"; }
echo "mpi_errors: $passes passed, $fails failed"
[ $fails -eq 0 ]

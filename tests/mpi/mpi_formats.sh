#!/usr/bin/env bash
# Every format renders the picture the same values make as a raw file, at P = 1 and at P = 3
# (tolerance 1/255 against raw at the same P: the values read are exact, so the pictures
# should be too; the tolerance covers float rounding only). The files
# are written by each format's own tools: teem's unu (NRRD), netCDF4-python (NetCDF), h5py
# (HDF5), VTK's writers (vtkmodules of python3-vtk9 or python3-paraview: .vti appended+zlib
# and base64, legacy .vtk binary), a
# NIfTI-1 header laid out per the standard, and a BOV header.
# Usage: bash mpi_formats.sh BRICKRAY_EXE DATA_DIR
set -u
source "$(dirname "$0")/../app/lib.sh"
br_init "$@"
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
cd "$T" || exit 2
PY=/usr/bin/python3  # Debian's, with numpy, h5py, netCDF4 and vtk
UNU=$(command -v unu || command -v teem-unu) || { echo "mpi_formats: teem's unu (teem-apps) is required"; exit 1; }

# A smooth blob plus ripples on 48x40x36 float32 values, spacing 1, origin 0, nodal.
$PY - <<'PY' || { echo "mpi_formats: Debian python3 with numpy, h5py, netCDF4 and VTK (python3-vtk9 or python3-paraview) is required"; exit 1; }
import gzip, struct
import numpy as np
import h5py, netCDF4
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter
from vtkmodules.vtkIOLegacy import vtkStructuredPointsWriter
from vtkmodules.util.numpy_support import numpy_to_vtk
z, y, x = np.mgrid[0:36, 0:40, 0:48].astype(np.float32)
v = (np.exp(-((x - 20) ** 2 / 150 + (y - 22) ** 2 / 90 + (z - 17) ** 2 / 60))
     + 0.3 * np.sin(x / 5) * np.cos(z / 7)).astype(np.float32)
v.astype('<f4').tofile('vol_48x40x36_float32.raw')
with h5py.File('vol.h5', 'w') as f:
    f.create_dataset('/fields/density', data=v, chunks=(9, 10, 12), compression='gzip', shuffle=True)
with netCDF4.Dataset('vol.nc', 'w', format='NETCDF4') as f:
    for n, s in (('z', 36), ('y', 40), ('x', 48)):
        f.createDimension(n, s)
    d = f.createVariable('density', 'f4', ('z', 'y', 'x'), zlib=True, chunksizes=(6, 20, 24))
    d[:] = v
with netCDF4.Dataset('vol_classic.nc', 'w', format='NETCDF3_CLASSIC') as f:
    for n, s in (('z', 36), ('y', 40), ('x', 48)):
        f.createDimension(n, s)
    f.createVariable('density', 'f4', ('z', 'y', 'x'))[:] = v
img = vtkImageData()
img.SetDimensions(48, 40, 36)
img.SetOrigin(0, 0, 0)
img.SetSpacing(1, 1, 1)
a = numpy_to_vtk(v.ravel(), deep=True)
a.SetName('density')
img.GetPointData().SetScalars(a)
for name, mode in (('appended.vti', 'appended'), ('base64.vti', 'binary')):
    w = vtkXMLImageDataWriter()
    w.SetFileName(name)
    w.SetInputData(img)
    w.SetCompressorTypeToZLib()
    w.SetDataModeToAppended() if mode == 'appended' else w.SetDataModeToBinary()
    w.Write()
w = vtkStructuredPointsWriter()
w.SetFileName('legacy.vtk')
w.SetInputData(img)
w.SetFileTypeToBinary()
w.Write()
hdr = bytearray(348)
struct.pack_into('<i', hdr, 0, 348)
struct.pack_into('<8h', hdr, 40, 3, 48, 40, 36, 1, 1, 1, 1)
struct.pack_into('<hh', hdr, 70, 16, 32)
struct.pack_into('<8f', hdr, 76, 1, 1, 1, 1, 1, 1, 1, 1)
struct.pack_into('<f', hdr, 108, 352.0)
hdr[344:348] = b'n+1\0'
open('vol.nii.gz', 'wb').write(gzip.compress(bytes(hdr) + b'\0' * 4 + v.tobytes()))
open('vol.bov', 'w').write('DATA_FILE: vol_48x40x36_float32.raw\nDATA_SIZE: 48 40 36\n'
                           'DATA_FORMAT: FLOAT\nBRICK_SIZE: 47 39 35\n')
PY
RAW=vol_48x40x36_float32.raw
# (unu make's -e names the input's encoding; unu save writes the gzip one.)
"$UNU" make -i "$RAW" -t float -s 48 40 36 -e raw -en little -sp 1 1 1 -o vol_raw.nrrd
"$UNU" save -i vol_raw.nrrd -f nrrd -e gzip -o vol.nrrd
"$UNU" make -i "$RAW" -t float -s 48 40 36 -e raw -en little -sp 1 1 1 -h -o vol.nhdr
grep -aq "^encoding: gzip" vol.nrrd || { br_fail "unu wrote a gzip NRRD" "$(head -c 300 vol.nrrd)"; }
OPTS=(--size 80x80 --background 0,0,0 --range -0.4:1.3 --azimuth 30 --elevation 20)
# The raw references, one per rank count: a format must match raw at the same P (P = 3
# composites in another order than P = 1, which the equivalence test covers on its own).
for np in 1 3; do
  timeout 120 mpirun --oversubscribe --allow-run-as-root -np $np "$BR" render "$RAW" "${OPTS[@]}" \
    --out ref_$np.png >run.log 2>&1 || { br_fail "raw reference at P=$np" "$(tail -3 run.log)"; br_finish; exit; }
  if python3 "$T/pngcheck.py" ref_$np.png content 80 80; then br_pass "raw reference at P=$np shows the volume"
  else br_fail "raw reference at P=$np shows the volume" "blank"; fi
done
for input in vol.bov vol.nii.gz vol.nrrd vol.nhdr "vol.h5:/fields/density" vol.nc vol_classic.nc \
    appended.vti base64.vti legacy.vtk; do
  for np in 1 3; do
    out="$(echo "$input" | tr -c 'a-z0-9\n' _)_$np.png"
    if ! timeout 120 mpirun --oversubscribe --allow-run-as-root -np $np "$BR" render "$input" \
        "${OPTS[@]}" --out "$out" >run.log 2>&1; then
      br_fail "$input at P=$np" "$(tail -2 run.log)"; continue
    fi
    if "$BR" compare ref_$np.png "$out" --tolerance 1 >cmp.log 2>&1; then br_pass "$input at P=$np equals raw"
    else br_fail "$input at P=$np equals raw" "$(tail -1 cmp.log)"; fi
  done
done
br_finish

#!/usr/bin/env python3
"""Makes the tests' real volumes in one folder (the CTest fixture data.prepare runs this).

Every volume is real data that this project did not produce, shipped by a Debian package
(scripts/deps --test installs them); nothing here is downloaded. Usage: prepare.py OUT_DIR

  file in OUT_DIR                           what it is                        Debian package
  ch2.nii.gz                                MRI T1 of a head (Colin27),       mricron-data
                                            181x217x181 uint8, 1 mm
  example4d.nii.gz                          functional MRI, 2 time steps,     python3-nibabel
                                            128x96x24 int16, 2x2x2.2 mm
  cranium_ct_256x256x108_int16.raw          CT of a head in Hounsfield        invesalius-examples
  + cranium_ct.bov                          units, 0.957x0.957x1.5 mm: the
                                            raw int16 matrix.dat of the
                                            InVesalius project Cranium.inv3
                                            (a tar.gz), unchanged
  nachr_water_density_46x46x78_float32.raw  water density around a receptor   python3-griddataformats
                                            (molecular dynamics): the values
                                            of the gOpenMol grid
                                            nAChR_M2_water.plt, unchanged
  levitus_climatology.cdf                   ocean climatology (NetCDF)        ferret-datasets

The three files used as they are become links to the package's file. A missing package is an
error that names it: the tests must never run without their data. (--root DIR looks for the
packages' files under DIR instead of /, for the test of that error.)
"""
import os
import plistlib
import struct
import sys
import tarfile

SOURCES = {
    "ch2.nii.gz": ("/usr/share/mricron/templates/ch2.nii.gz", "mricron-data"),
    "example4d.nii.gz": ("/usr/lib/python3/dist-packages/nibabel/tests/data/example4d.nii.gz",
                         "python3-nibabel"),
    "levitus_climatology.cdf": ("/usr/share/ferret-vis/data/levitus_climatology.cdf",
                                "ferret-datasets"),
}
CRANIUM = ("/usr/share/doc/invesalius-examples/examples/Cranium.inv3", "invesalius-examples")
NACHR = ("/usr/lib/python3/dist-packages/gridData/tests/datafiles/nAChR_M2_water.plt",
         "python3-griddataformats")
CT_RAW = "cranium_ct_256x256x108_int16.raw"
NACHR_RAW = "nachr_water_density_46x46x78_float32.raw"


def fail(message):
    sys.exit("data.prepare: " + message)


def up_to_date(target, source):
    return os.path.exists(target) and os.path.getmtime(target) >= os.path.getmtime(source)


def write_atomically(path, data):
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


def link(target, source):
    if os.path.islink(target) and os.readlink(target) == source:
        return
    tmp = target + ".tmp"
    if os.path.lexists(tmp):
        os.remove(tmp)
    os.symlink(source, tmp)
    os.replace(tmp, target)


def cranium(out, inv3):
    """The CT: InVesalius stores the volume as raw int16 (x fastest) in matrix.dat, its shape
    (z, y, x) and spacing (x, y, z) in main.plist."""
    raw, bov = os.path.join(out, CT_RAW), os.path.join(out, "cranium_ct.bov")
    if up_to_date(raw, inv3) and up_to_date(bov, inv3):
        return
    members = {}
    with tarfile.open(inv3, "r:gz") as tar:
        for m in tar.getmembers():
            if os.path.basename(m.name) in ("main.plist", "matrix.dat"):
                members[os.path.basename(m.name)] = tar.extractfile(m).read()
    if set(members) != {"main.plist", "matrix.dat"}:
        fail(inv3 + " holds no main.plist and matrix.dat: not the InVesalius project expected")
    project = plistlib.loads(members["main.plist"])
    matrix, spacing = project["matrix"], project["spacing"]
    dims = list(reversed(matrix["shape"]))
    if matrix["dtype"] != "int16" or dims != [256, 256, 108] or \
            len(members["matrix.dat"]) != 2 * 256 * 256 * 108:
        fail("%s: matrix.dat is %s %s (%d bytes), not int16 256x256x108" %
             (inv3, matrix["dtype"], dims, len(members["matrix.dat"])))
    write_atomically(raw, members["matrix.dat"])
    size = " ".join("%.1f" % (n * s) for n, s in zip(dims, spacing))
    write_atomically(bov, (
        "# CT of a human head (InVesalius example \"Cranium\", %s), Hounsfield units\n"
        "TIME: 0\nDATA_FILE: %s\nDATA_SIZE: 256 256 108\nDATA_FORMAT: SHORT\nVARIABLE: hu\n"
        "DATA_ENDIAN: LITTLE\nCENTERING: ZONAL\nBRICK_ORIGIN: 0. 0. 0.\nBRICK_SIZE: %s\n"
        "DATA_COMPONENTS: 1\n" % (project.get("name", "Cranium.inv3"), CT_RAW, size)).encode())


def nachr(out, plt):
    """gOpenMol .plt: int32 rank (3), type, nz, ny, nx; six float32 bounds; then nx*ny*nz
    float32 values, x fastest (little-endian here)."""
    raw = os.path.join(out, NACHR_RAW)
    if up_to_date(raw, plt):
        return
    data = open(plt, "rb").read()
    rank, _, nz, ny, nx = struct.unpack("<5i", data[:20])
    if rank != 3 or (nx, ny, nz) != (46, 46, 78) or len(data) != 44 + 4 * nx * ny * nz:
        fail("%s: a rank-%d grid %dx%dx%d in %d bytes, not the 46x46x78 float32 expected" %
             (plt, rank, nx, ny, nz, len(data)))
    write_atomically(raw, data[44:])


def main():
    args = sys.argv[1:]
    root = ""
    if len(args) == 3 and args[0] == "--root":
        root, args = args[1], args[2:]
    if len(args) != 1:
        sys.exit("usage: prepare.py [--root DIR] OUT_DIR")
    out = args[0]
    links = {name: (root + path, pkg) for name, (path, pkg) in SOURCES.items()}
    inv3, plt = (root + CRANIUM[0], CRANIUM[1]), (root + NACHR[0], NACHR[1])
    missing = [s for s in list(links.values()) + [inv3, plt] if not os.path.isfile(s[0])]
    if missing:
        fail("the tests' real volumes are missing: %s (install with: apt-get install "
             "--no-remove %s, or run scripts/deps --test)" %
             (", ".join("%s (Debian package %s)" % m for m in missing),
              " ".join(pkg for _, pkg in missing)))
    os.makedirs(out, exist_ok=True)
    for name, (path, _) in links.items():
        link(os.path.join(out, name), path)
    cranium(out, inv3[0])
    nachr(out, plt[0])
    print("data.prepare: real volumes ready in " + out)


main()

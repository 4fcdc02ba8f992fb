# The set-up scripts keep their promises: no apt-get install that may remove a package, the demo
# installs no test tool and builds only the brickray binary, the tests get their tools and real
# volumes, VTK's Python comes from python3-vtk9 only where none is importable, the format check
# fails without clang-format, and the data fixture fails without the data packages. The scripts run on a copy, with cmake, apt-get, dpkg-query
# and sudo replaced by stubs that log their arguments. Usage: bash setup_scripts.sh SOURCE_DIR
set -uo pipefail
SRC=$(readlink -f "${1:?usage: setup_scripts.sh SOURCE_DIR}")
T=$(mktemp -d "${TMPDIR:-/tmp}/brickray-setup.XXXXXX")
mkdir -p "$T/bin"
trap 'rm -rf "$T"' EXIT
fails=0 passes=0
pass() { passes=$((passes + 1)); echo "ok    $1"; }
fail() { fails=$((fails + 1)); echo "FAIL  $1: $2"; }
check() { if eval "$2"; then pass "$1"; else fail "$1" "${3:-$2}"; fi; }

# Packages only the tests need: none may be installed by the demo.
TEST_ONLY=(libgtest-dev libbenchmark-dev python3-numpy python3-matplotlib hdf5-tools python3-h5py netcdf-bin
           python3-netcdf4 teem-apps python3-vtk9 python3-paraview clang-format chromium npm mricron-data
           python3-nibabel invesalius-examples python3-griddataformats ferret-datasets)
DATA_PKGS=(mricron-data python3-nibabel invesalius-examples python3-griddataformats ferret-datasets)

# ------------------------------------------------ every apt-get install refuses removals
# Commands only: comment lines and messages (echo) may name apt-get too.
lines=$(grep -nE '(apt-get|apt|aptitude)[[:space:]]' "$SRC"/scripts/* "$SRC"/.ci/* |
        grep -vE '^[^:]*:[0-9]+:[[:space:]]*#|echo ' || true)
check "scripts run apt-get install somewhere (the check below sees them)" \
  'grep -q "apt-get.* install " <<<"$lines"' "$lines"
bad=0
while IFS= read -r l; do
  [[ -z $l ]] && continue
  if [[ $l =~ (remove|purge|autoremove|dist-upgrade|full-upgrade)[[:space:]] && $l != *--no-remove* ]]; then
    fail "no script removes packages" "$l"; bad=1
  fi
  [[ $l == *" install "* ]] || continue
  for flag in --no-remove -y --no-install-recommends; do
    [[ $l == *" $flag "* ]] || { fail "apt-get install carries $flag" "$l"; bad=1; }
  done
done <<<"$lines"
[[ $bad == 0 ]] && pass "every apt-get install in scripts/ and .ci/ has --no-remove -y --no-install-recommends"

# ------------------------------------------------ the package lists
in_list() { grep -qx -- "$1" <<<"$2"; }
demo=$("$SRC/scripts/deps" --list)
tests=$(BRICKRAY_PYTHON=/usr/bin/python3 "$SRC/scripts/deps" --test --list)
extra=$(for p in "${TEST_ONLY[@]}"; do in_list "$p" "$demo" && echo "$p"; done)
check "demo's packages (scripts/deps) hold none of: ${TEST_ONLY[*]}" '[[ -z $extra ]]' "$extra"
absent=$(for p in $demo "${DATA_PKGS[@]}" libgtest-dev; do in_list "$p" "$tests" || echo "$p"; done)
check "scripts/deps --test installs the build packages, GoogleTest and the five data packages" \
  '[[ -z $absent ]]' "missing: $absent"
evalpk=$("$SRC/scripts/deps" --eval --list)
absent=$(for p in $demo python3-matplotlib; do in_list "$p" "$evalpk" || echo "$p"; done)
check "scripts/deps --eval (scripts/evaluate) installs the build packages and matplotlib" \
  '[[ -z $absent ]]' "missing: $absent"
check "scripts/deps --test installs matplotlib (the scripts.evaluate test plots)" \
  'in_list python3-matplotlib "$tests"'
nope=$(BRICKRAY_PYTHON=/bin/false "$SRC/scripts/deps" --test --list)
check "without an importable VTK Python, --test installs python3-vtk9" 'in_list python3-vtk9 "$nope"'
check "scripts/deps --test installs Debian's Chromium for the viewer's browser tests" 'in_list chromium "$tests"'
nonpm=$(BRICKRAY_NPM=/nonexistent/npm BRICKRAY_PYTHON=/usr/bin/python3 "$SRC/scripts/deps" --test --list)
withnpm=$(BRICKRAY_NPM=/bin/true BRICKRAY_PYTHON=/usr/bin/python3 "$SRC/scripts/deps" --test --list)
check "npm is asked for only where no npm command exists" 'in_list npm "$nonpm" && ! in_list npm "$withnpm"'
# A Python that has vtkmodules (ParaView's or python3-vtk9's): python3-vtk9 must not be asked for.
mkdir -p "$T/fakevtk/vtkmodules"
: >"$T/fakevtk/vtkmodules/__init__.py"
: >"$T/fakevtk/vtkmodules/vtkIOXML.py"
printf '#!/bin/sh\nPYTHONPATH=%s exec python3 "$@"\n' "$T/fakevtk" >"$T/pyvtk"
chmod +x "$T/pyvtk"
with=$(BRICKRAY_PYTHON="$T/pyvtk" "$SRC/scripts/deps" --test --list)
check "with a VTK Python present, --test never asks for python3-vtk9 (it conflicts with python3-paraview)" \
  '! in_list python3-vtk9 "$with"'

# ------------------------------------------------ demo and test, run on a copy with stubs
copy() {
  rm -rf "$T/repo" "$T/log"
  mkdir -p "$T/repo/build/release"
  cp -r "$SRC/scripts" "$SRC/.ci" "$T/repo/"
  : >"$T/log"
}
stub() { printf '#!/bin/sh\necho "%s $*" >>%s\n%s\n' "$1" "$T/log" "${2:-exit 0}" >"$T/bin/$1"; chmod +x "$T/bin/$1"; }
stub cmake
stub apt-get
stub sudo 'exec "$@"'
stub ctest
stub dpkg-query 'exit 1'  # nothing is installed: every package is asked for
copy
# The demo's brickray: writes the file its --out names.
printf '#!/bin/sh\nwhile [ $# -gt 0 ]; do [ "$1" = --out ] && : >"$2"; shift; done\n' \
  >"$T/repo/build/release/brickray"
chmod +x "$T/repo/build/release/brickray"
out=$(PATH="$T/bin:$PATH" bash "$T/repo/scripts/demo" 2>&1)
check "scripts/demo prints the PNG's path" '[[ $out == *"brickray demo image: $T/repo/out/demo.png"* ]]' "$out"
builds=$(grep '^cmake --build' "$T/log")
check "scripts/demo builds the brickray target only" \
  '[[ $(wc -l <<<"$builds") == 1 && $builds == *"--target brickray" && $builds != *"--target brickray "* ]]' "$builds"
check "scripts/demo configures without tests and benchmarks" \
  'grep -q "^cmake --preset release -DBRICKRAY_TESTS=OFF -DBRICKRAY_BENCH=OFF" "$T/log"' "$(cat "$T/log")"
inst=$(grep '^apt-get install' "$T/log")
check "scripts/demo's apt-get install refuses removals" '[[ $inst == *" --no-remove "* ]]' "$inst"
extra=$(for p in "${TEST_ONLY[@]}"; do [[ " $inst " == *" $p "* ]] && echo "$p"; done)
check "scripts/demo installs none of the test-only packages" '[[ -z $extra ]]' "$extra"

copy
out=$(PATH="$T/bin:$PATH" bash "$T/repo/scripts/test" 2>&1)
inst=$(grep '^apt-get install' "$T/log")
ok=1
for p in "${DATA_PKGS[@]}" libgtest-dev; do [[ " $inst " == *" $p "* ]] || ok=0; done
check "scripts/test installs the test tools and data packages, refusing removals" \
  '[[ $ok == 1 && $inst == *" --no-remove "* ]]' "$inst"
check "scripts/test builds every target with the tests on, then runs ctest" \
  'grep -q "^cmake --preset release -DBRICKRAY_TESTS=ON" "$T/log" && grep -q "^ctest" "$T/log" &&
   [[ $(grep "^cmake --build" "$T/log") != *--target* ]]' "$(cat "$T/log")"

copy
out=$(PATH="$T/bin:$PATH" bash "$T/repo/.ci/run" 2>&1)
check "CI installs clang-format (refusing removals) before the format check" \
  '[[ $(grep -m1 "^apt-get install" "$T/log") == *"--no-remove"*" clang-format"* ]]' "$(cat "$T/log")"

# ------------------------------------------------ the format check without clang-format
out=$(CLANG_FORMAT=no-such-clang-format bash "$SRC/scripts/format-check" 2>&1)
rc=$?
check "format-check fails with one line when clang-format is missing" \
  '[[ $rc != 0 && $(wc -l <<<"$out") == 1 && $out == *"not installed"* ]]' "rc $rc: $out"

# ------------------------------------------------ the data fixture without its packages
# Only mricron-data's file present: the other four packages must be named, mricron-data not.
mkdir -p "$T/root/usr/share/mricron/templates"
: >"$T/root/usr/share/mricron/templates/ch2.nii.gz"
out=$(python3 "$SRC/tests/data/prepare.py" --root "$T/root" "$T/testdata" 2>&1)
rc=$?
named=1
for p in python3-nibabel invesalius-examples python3-griddataformats ferret-datasets; do
  [[ $out == *"Debian package $p)"* ]] || named=0
done
check "data.prepare fails, naming each missing package, where the packages are not installed" \
  '[[ $rc != 0 && $named == 1 && $out != *"package mricron-data"* && ! -e $T/testdata ]]' "rc $rc: $out"

echo "setup_scripts: $passes passed, $fails failed"
[[ $fails -eq 0 ]]

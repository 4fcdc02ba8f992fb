# Shared helpers for the command-line tests in tests/app/*.sh, which source this file.
# Each test script calls br_init "$@" with BRICKRAY_EXE DATA_DIR, runs cases, then br_finish.
# A case runs the binary under `timeout 60` in a fresh empty folder, so "no output was left
# behind" is checked by comparing the folder's contents before and after.
# br_selftest (at the end; run by cli_harness.sh, or by running this file) tests the checks
# themselves, so that a checker that can no longer fail is caught.

BR_FAILS=0
BR_PASSES=0
BR_CASE_N=0

# Set BR_VERBOSE=1 to see the message of every refusal that passed.

# br_init BRICKRAY_EXE DATA_DIR: checks the arguments, makes the temp folder ($T) and its
# inputs folder ($IN), writes the PNG checker and disables core files.
br_init() {
  if [[ $# -lt 2 || ! -x "$1" ]]; then
    echo "usage: bash $0 BRICKRAY_EXE DATA_DIR (got '$*')" >&2
    exit 2
  fi
  BR=$(readlink -f "$1")
  DATA=$(readlink -f "$2")
  # The real volumes (the CTest fixture data.prepare makes them): cases that name one must not
  # meet an empty path.
  if [[ ! -f "$DATA/ch2.nii.gz" ]]; then
    echo "$0: no real volumes in '$2' (the CTest fixture data.prepare makes them)" >&2
    exit 2
  fi
  T=$(mktemp -d "${TMPDIR:-/tmp}/brickray-cli.XXXXXX")
  chmod 755 "$T"  # so that the unreadable-file case can run as another user
  trap 'rm -rf "$T"' EXIT
  IN="$T/in"
  mkdir -p "$IN"
  # The interpreter itself, once: a version-manager shim (pyenv) costs a third of a second a call.
  BR_PY=$(python3 -c 'import sys; print(sys.executable)') || { echo "$0: python3 is required" >&2; exit 2; }
  ulimit -c 0  # a crash shows as a signal exit status, without littering core files
  br_write_png_tool
}

br_pass() { BR_PASSES=$((BR_PASSES + 1)); echo "ok    $1"; }
br_fail() {
  BR_FAILS=$((BR_FAILS + 1))
  echo "FAIL  $1: $2"
  if [[ -n "${BR_LAST_CMD:-}" ]]; then
    echo "      command: $BR_LAST_CMD"
    echo "      exit status: ${BR_RC:-?}"
    [[ -s "$BR_ERR" ]] && sed 's/^/      stderr: /' "$BR_ERR" | head -20
    [[ -s "$BR_OUT" ]] && sed 's/^/      stdout: /' "$BR_OUT" | head -5
  fi
  return 0
}

# br_finish: prints the tally and exits non-zero when any case failed.
br_finish() {
  echo "$(basename "$0"): $BR_PASSES passed, $BR_FAILS failed"
  [[ $BR_FAILS -eq 0 ]]
}

# br_case: a fresh empty folder, made the current one; returns its path in $BR_CASE.
br_case() {
  BR_CASE_N=$((BR_CASE_N + 1))
  BR_CASE="$T/case.$BR_CASE_N"
  mkdir -p "$BR_CASE"
  cd "$BR_CASE" || exit 2
}

# The folder's entries with each one's size and modification time: any new, changed or removed
# entry (an output file, a leftover temporary file, an overwritten file) changes it.
br_snapshot() {
  find "$BR_CASE" -mindepth 1 -printf '%y %P %s %T@\n'
}

# br_exec ARGS...: runs the binary with ARGS under timeout 60 (or $BR_TIMEOUT) in $BR_CASE, as an
# unprivileged user when $BR_UNPRIVILEGED is set (see br_unprivileged); sets BR_RC, BR_OUT,
# BR_ERR (the file names of stdout and stderr).
br_exec() {
  BR_OUT="$T/stdout.$BR_CASE_N"
  BR_ERR="$T/stderr.$BR_CASE_N"
  BR_LAST_CMD="brickray $*"
  local runner=() exe=$BR
  [[ -n "${BR_UNPRIVILEGED:-}" ]] && { br_unprivileged; runner=("${BR_UNPRIV_RUNNER[@]}"); exe=$BR_UNPRIV_EXE; }
  cd "$BR_CASE" || exit 2
  "${runner[@]}" timeout "${BR_TIMEOUT:-60}" "$exe" "$@" >"$BR_OUT" 2>"$BR_ERR"
  BR_RC=$?
}

# br_unprivileged: how to run the binary so that permission bits apply to it. As root (CI on a
# fresh machine) that is user nobody (uid/gid 65534 where there is no such user) without
# supplementary groups, on a copy of the binary in $T (mode 755), which that user can reach
# wherever the build folder is; as anyone else, the binary itself, as that user. Sets
# BR_UNPRIV_RUNNER (a command prefix, possibly empty) and BR_UNPRIV_EXE.
br_unprivileged() {
  [[ -n "${BR_UNPRIV_EXE:-}" ]] && return 0
  BR_UNPRIV_RUNNER=()
  BR_UNPRIV_EXE=$BR
  [[ $(id -u) -ne 0 ]] && return 0
  local uid gid
  uid=$(id -u nobody 2>/dev/null || echo 65534)
  gid=$(id -g nobody 2>/dev/null || echo 65534)
  BR_UNPRIV_RUNNER=(setpriv --reuid="$uid" --regid="$gid" --clear-groups)
  mkdir -p "$T/bin" && cp "$BR" "$T/bin/brickray" && chmod 755 "$T/bin" "$T/bin/brickray" ||
    { echo "$0: cannot copy $BR into $T/bin" >&2; exit 2; }
  BR_UNPRIV_EXE="$T/bin/brickray"
  "${BR_UNPRIV_RUNNER[@]}" "$BR_UNPRIV_EXE" --help >/dev/null 2>&1 ||
    { echo "$0: $BR_UNPRIV_EXE cannot run as uid $uid" >&2; exit 2; }
}

# expect_fail NAME STATUS PATTERN ARGS...: the run must exit with STATUS, write exactly one
# stderr line that starts with "brickray: " and matches the extended regex PATTERN
# (case-insensitive), say nothing of an internal error, and leave the case folder unchanged.
# Call br_case first (and create any files the case needs in it or in $IN).
expect_fail() {
  local name=$1 want=$2 pattern=$3
  shift 3
  local before after
  before=$(br_snapshot)
  br_exec "$@"
  after=$(br_snapshot)
  # Bash builtins only from here: forks are slow on small CI machines.
  local lines=()
  mapfile lines <"$BR_ERR"
  local first=${lines[0]:-}
  shopt -s nocasematch
  if [[ $BR_RC -ge 124 ]]; then
    br_fail "$name" "crashed or timed out (exit status $BR_RC)"
  elif [[ $BR_RC -ne $want ]]; then
    br_fail "$name" "exit status $BR_RC, expected $want"
  elif [[ ${#lines[@]} -ne 1 || $first != *$'\n' ]]; then
    br_fail "$name" "stderr has ${#lines[@]} line(s), expected exactly one ending in a newline"
  elif [[ $first != "brickray: "* ]]; then
    br_fail "$name" "stderr does not start with 'brickray: '"
  elif [[ $first =~ internal\ error|check\ failed|AddressSanitizer|runtime\ error|core\ dumped ]]; then
    br_fail "$name" "stderr reports an internal error"
  elif ! [[ ${first%$'\n'} =~ $pattern ]]; then
    br_fail "$name" "stderr does not match /$pattern/"
  elif [[ "$before" != "$after" ]]; then
    br_fail "$name" "the run created or changed files: $(diff <(echo "$before") <(echo "$after") | grep '^[<>]' | head -5 | tr '\n' ' ')"
  else
    br_pass "$name"
    [[ -n "${BR_VERBOSE:-}" ]] && echo "      $first" | head -c 400
  fi
  shopt -u nocasematch
}

# expect_ok NAME ARGS...: the run must exit 0 with an empty stderr.
# Returns non-zero when it did not (so that callers skip checks of the output).
expect_ok() {
  local name=$1
  shift
  br_exec "$@"
  if [[ $BR_RC -ne 0 ]]; then
    br_fail "$name" "exit status $BR_RC, expected 0"
    return 1
  fi
  if [[ -s "$BR_ERR" ]]; then
    br_fail "$name" "exit status 0 but stderr is not empty"
    return 1
  fi
  return 0
}

# png_check FILE MODE [W H [R,G,B]]: decodes an 8-bit RGB/RGBA non-interlaced PNG and checks
#   MODE=content: at least 0.5% of the pixels differ from the background colour by more than 2
#   MODE=background: every pixel is within 1 of the background colour
#   MODE=any: only that it decodes (and has the size W x H)
# and, when given, the size W x H. R,G,B is the background in 0..255 (default 0,0,0).
# Prints the reason on failure.
png_check() {
  "$BR_PY" "$T/pngcheck.py" "$@"
}

br_write_png_tool() {
  cat >"$T/pngcheck.py" <<'PY'
import struct, sys, zlib

def decode(path):
    data = open(path, 'rb').read()
    if data[:8] != b'\x89PNG\r\n\x1a\n':
        raise ValueError('not a PNG (bad signature)')
    pos, idat, ihdr = 8, b'', None
    while pos < len(data):
        n, kind = struct.unpack('>I4s', data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        crc = struct.unpack('>I', data[pos + 8 + n:pos + 12 + n])[0]
        if zlib.crc32(kind + body) & 0xffffffff != crc:
            raise ValueError('bad CRC in chunk %r' % kind)
        if kind == b'IHDR':
            ihdr = struct.unpack('>IIBBBBB', body)
        elif kind == b'IDAT':
            idat += body
        elif kind == b'IEND':
            break
        pos += 12 + n
    if ihdr is None:
        raise ValueError('no IHDR chunk')
    w, h, depth, ctype, _, _, interlace = ihdr
    if depth != 8 or ctype not in (2, 6) or interlace != 0:
        raise ValueError('unsupported PNG: depth %d colour type %d interlace %d' % (depth, ctype, interlace))
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(idat)
    stride = w * bpp
    if len(raw) != h * (stride + 1):
        raise ValueError('image data has %d bytes, expected %d' % (len(raw), h * (stride + 1)))
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 0: p = 0
            elif f == 1: p = a
            elif f == 2: p = b
            elif f == 3: p = (a + b) // 2
            elif f == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            else:
                raise ValueError('bad filter type %d in row %d' % (f, y))
            line[i] = (line[i] + p) & 255
        rows.append(line)
        prev = line
    return w, h, bpp, rows

def main():
    path, mode = sys.argv[1], sys.argv[2]
    want = sys.argv[3:5]
    bg = [int(v) for v in sys.argv[5].split(',')] if len(sys.argv) > 5 else [0, 0, 0]
    try:
        w, h, bpp, rows = decode(path)
    except Exception as e:
        print('%s: %s' % (path, e)); return 1
    if want and (w, h) != (int(want[0]), int(want[1])):
        print('%s is %dx%d, expected %sx%s' % (path, w, h, want[0], want[1])); return 1
    differ, worst = 0, 0
    for line in rows:
        for x in range(w):
            d = max(abs(line[x * bpp + c] - bg[c]) for c in range(3))
            worst = max(worst, d)
            if d > 2: differ += 1
    if mode == 'content' and differ < 0.005 * w * h:
        print('%s: only %d of %d pixels differ from the background %s' % (path, differ, w * h, bg)); return 1
    if mode == 'background' and worst > 1:
        print('%s: %d pixels differ from the background %s (by up to %d)' % (path, differ, bg, worst)); return 1
    return 0

sys.exit(main())
PY
}

# expect_png NAME FILE MODE [W H [R,G,B]]: png_check as a case of its own.
expect_png() {
  local name=$1
  shift
  local why
  if why=$(png_check "$@" 2>&1); then br_pass "$name"; else
    BR_LAST_CMD="" br_fail "$name" "$why"
  fi
}

# The checks themselves must be able to fail: a PNG checker that passes everything, or an
# expect_fail that misses a created file, would make every test above vacuous.
br_selftest() {
  br_init "$@"
  "$BR_PY" - "$IN" <<'PY'
import struct, sys, zlib
def png(path, w, h, pix):
    def chunk(k, b): return struct.pack('>I', len(b)) + k + b + struct.pack('>I', zlib.crc32(k + b) & 0xffffffff)
    raw = b''.join(b'\x00' + bytes(c for x in range(w) for c in pix(x, y)) for y in range(h))
    open(path, 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0))
                           + chunk(b'IDAT', zlib.compress(raw)) + chunk(b'IEND', b''))
png(sys.argv[1] + '/bg.png', 20, 10, lambda x, y: (10, 20, 30))
png(sys.argv[1] + '/fg.png', 20, 10, lambda x, y: (200, 20, 30) if x < 5 else (10, 20, 30))
open(sys.argv[1] + '/bad.png', 'wb').write(b'\x89PNG\r\n\x1a\nnonsense')
PY
  local ok=1
  png_check "$IN/bg.png" background 20 10 10,20,30 >/dev/null || ok=0
  png_check "$IN/fg.png" content 20 10 10,20,30 >/dev/null || ok=0
  png_check "$IN/fg.png" background 20 10 10,20,30 >/dev/null && ok=0
  png_check "$IN/bg.png" content 20 10 10,20,30 >/dev/null && ok=0
  png_check "$IN/bg.png" background 21 10 10,20,30 >/dev/null && ok=0
  png_check "$IN/bad.png" content >/dev/null && ok=0
  [[ $ok -eq 1 ]] && br_pass "png_check tells content from background" ||
    br_fail "png_check tells content from background" "a verdict was wrong"

  # A stand-in binary that fails properly except for one flaw each; every flaw must be caught.
  local real=$BR fake="$IN/fake-brickray" flaw caught=0 total=0 passes=$BR_PASSES
  for flaw in creates two-lines no-prefix status internal crash; do
    cat >"$fake" <<SH
#!/bin/bash
case $flaw in
  creates) echo x > out.png; echo "brickray: bad input"; exit 1 ;;
  two-lines) printf 'brickray: bad input\\nmore\\n' ;;
  no-prefix) echo "bad input" ;;
  status) echo "brickray: bad input"; exit 2 ;;
  internal) echo "brickray: internal error: bad input" ;;
  crash) echo "brickray: bad input"; kill -SEGV \$\$ ;;
esac >&2
exit 1
SH
    chmod +x "$fake"
    BR=$fake
    local fails=$BR_FAILS
    br_case
    expect_fail "flaw $flaw" 1 'bad input' render x >"$T/selftest.$flaw" 2>&1  # bash's crash report too
    total=$((total + 1))
    [[ $BR_FAILS -gt $fails ]] && caught=$((caught + 1))
    BR_FAILS=$fails
  done
  BR=$real
  BR_PASSES=$passes
  BR_LAST_CMD=""
  [[ $caught -eq $total ]] && br_pass "expect_fail catches each of $total flaws" ||
    br_fail "expect_fail catches each of $total flaws" "it caught only $caught"
  br_finish
}

if [[ "${BASH_SOURCE[0]}" == "$0" ]]; then
  br_selftest "$@"
  exit $?
fi

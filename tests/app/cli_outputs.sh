# Output files as a user meets them: an unwritable or odd destination must be refused with one
# "brickray: ..." line and exit 1 (2 for a file name brickray cannot tell the format of), with
# nothing left behind; a file brickray did not write is replaced only with --force; PNG, JPEG
# and the stats file come out well formed. Usage: bash cli_outputs.sh BRICKRAY DATA_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
br_init "$@"

M=builtin:marschner-lobb:16
S=(--size 32x24)

# ------------------------------------------------------------------ destinations that cannot work
br_case; expect_fail "--out into a missing folder" 1 "/nonexistent/dir/x.png.*does not exist" render $M "${S[@]}" --out /nonexistent/dir/x.png
br_case; echo x >file
expect_fail "--out below a plain file" 1 "file/x.png" render $M "${S[@]}" --out file/x.png
br_case; mkdir out.png
expect_fail "--out that is a folder" 1 "out.png.*folder" render $M "${S[@]}" --out out.png
br_case; mkdir out
expect_fail "--out that is a folder without extension" 2 "out.*must end in .png, .jpg or .jpeg" render $M "${S[@]}" --out out
br_case; expect_fail "--out x.bmp" 2 "x.bmp.*must end in .png, .jpg or .jpeg" render $M "${S[@]}" --out x.bmp
br_case; expect_fail "--out without extension" 2 "must end in .png" render $M "${S[@]}" --out picture
br_case; expect_fail "--out empty" 2 "must end in .png" render $M "${S[@]}" --out ""
# A folder the user cannot write to (as root: run as nobody, whom the bits bind).
br_case; chmod 555 "$BR_CASE"
BR_UNPRIVILEGED=1 expect_fail "--out into a folder without write permission" 1 "x.png.*permission denied" render $M "${S[@]}" --out x.png
BR_UNPRIVILEGED=1 expect_fail "--stats into a folder without write permission" 1 "s.json.*permission denied" bench $M "${S[@]}" --frames 1 --stats s.json
chmod 755 "$BR_CASE"
br_case; mkfifo pipe.png
BR_TIMEOUT=5 expect_fail "--out that is a FIFO" 1 "pipe.png" render $M "${S[@]}" --out pipe.png
br_case; mkfifo pipe.json
BR_TIMEOUT=5 expect_fail "--stats that is a FIFO" 1 "pipe.json" bench $M "${S[@]}" --frames 1 --stats pipe.json

# ------------------------------------------------------------------ files brickray did not write
br_case; echo "my notes" >notes.png
expect_fail "--out over a foreign file" 1 "notes.png.*not written by brickray.*--force" render $M "${S[@]}" --out notes.png
"$BR_PY" - "$BR_CASE/photo.png" <<'PY'
import struct, sys, zlib
def chunk(k, b): return struct.pack('>I', len(b)) + k + b + struct.pack('>I', zlib.crc32(k + b) & 0xffffffff)
raw = b''.join(b'\x00' + bytes(3 * 4) for y in range(4))
open(sys.argv[1], 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', 4, 4, 8, 2, 0, 0, 0))
                              + chunk(b'IDAT', zlib.compress(raw)) + chunk(b'IEND', b''))
PY
expect_fail "--out over a PNG from another program" 1 "photo.png.*--force" render $M "${S[@]}" --out photo.png
printf '\xff\xd8\xff\xe0\x00\x10JFIF\x00\x01\x01\x00\x00\x01\x00\x01\x00\x00\xff\xd9' >photo.jpg
expect_fail "--out over a JPEG from another program" 1 "photo.jpg.*--force" render $M "${S[@]}" --out photo.jpg
if expect_ok "--out over a foreign file with --force" render $M "${S[@]}" --out notes.png --force; then
  expect_png "the forced file is brickray's PNG" notes.png content 32 24
  expect_ok "--out over brickray's own file without --force" render $M "${S[@]}" --out notes.png
fi
if expect_ok "--out over a foreign JPEG with -f" render $M "${S[@]}" --out photo.jpg -f; then
  expect_ok "--out over brickray's own JPEG without --force" render $M "${S[@]}" --out photo.jpg
fi

# ------------------------------------------------------------------ stats file
br_case; mkdir stats
expect_fail "--stats into a folder (render)" 1 "stats.*folder" render $M "${S[@]}" --out img.png --stats stats
br_case; mkdir stats
expect_fail "--stats into a folder (bench)" 1 "stats.*folder" bench $M "${S[@]}" --frames 2 --stats stats
br_case; expect_fail "--stats into a missing folder" 1 "/nonexistent/dir/s.json.*(does not exist|no such)" bench $M "${S[@]}" --frames 2 --stats /nonexistent/dir/s.json
br_case; echo '{"mine": true}' >results.json
expect_fail "--stats over a foreign file" 1 "results.json.*not written by brickray.*--force" bench $M "${S[@]}" --frames 2 --stats results.json
if expect_ok "--stats over a foreign file with --force" bench $M "${S[@]}" --frames 2 --stats results.json --force; then
  expect_ok "--stats over brickray's own file without --force" bench $M "${S[@]}" --frames 2 --stats results.json
fi
br_case; echo "my scratch file" >s.json.tmp
if expect_ok "--stats beside a file named like its temporary" bench $M "${S[@]}" --frames 1 --stats s.json; then
  if [[ "$(cat s.json.tmp 2>/dev/null)" == "my scratch file" ]]; then br_pass "s.json.tmp is left as it was"; else
    BR_LAST_CMD="" br_fail "s.json.tmp is left as it was" "brickray replaced or removed a file it did not write"
  fi
fi

# ------------------------------------------------------------------ formats
br_case
if expect_ok "--out x.jpg" render $M "${S[@]}" --out x.jpg; then
  if [[ $(head -c 3 x.jpg | od -An -tx1 | tr -d ' \n') == ffd8ff ]]; then br_pass "x.jpg starts with FF D8 FF"; else
    BR_LAST_CMD="" br_fail "x.jpg starts with FF D8 FF" "it starts with $(head -c 3 x.jpg | od -An -tx1)"
  fi
fi
if expect_ok "--out x.jpeg" render $M "${S[@]}" --out x.jpeg; then
  if [[ $(head -c 3 x.jpeg | od -An -tx1 | tr -d ' \n') == ffd8ff ]]; then br_pass "x.jpeg is a JPEG"; else
    BR_LAST_CMD="" br_fail "x.jpeg is a JPEG" "it is missing or starts with $(head -c 3 x.jpeg 2>&1 | od -An -tx1)"
  fi
fi
expect_ok "--out X.PNG (upper case)" render $M "${S[@]}" --out X.PNG && expect_png "X.PNG is a PNG" X.PNG content 32 24
expect_ok "--out into a subfolder" render $M "${S[@]}" --out "$BR_CASE/x.png" && expect_png "subfolder PNG" x.png content 32 24
leftovers=$(find "$BR_CASE" -name '*tmp*')
[[ -z "$leftovers" ]] && br_pass "no temporary files are left" || BR_LAST_CMD="" br_fail "no temporary files are left" "$leftovers"

# ------------------------------------------------------------------ compare
# Two PNGs one level apart at every level 0..254: tolerance 1 passes, 0 fails (exit 4). Scaled
# to floats, 1/255 * 255 came out above 1 at levels 1, 2, 4, ..., 128 and tolerance 1 failed.
br_case
"$BR_PY" - "$BR_CASE" <<'PY'
import struct, sys, zlib
def png(path, levels):
    def chunk(k, b): return struct.pack('>I', len(b)) + k + b + struct.pack('>I', zlib.crc32(k + b) & 0xffffffff)
    raw = b'\x00' + bytes(v for v in levels for _ in range(3))
    open(path, 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', len(levels), 1, 8, 2, 0, 0, 0))
                           + chunk(b'IDAT', zlib.compress(raw)) + chunk(b'IEND', b''))
png(sys.argv[1] + '/lo.png', range(0, 255))
png(sys.argv[1] + '/hi.png', range(1, 256))
PY
if expect_ok "compare one level apart, --tolerance 1" compare lo.png hi.png --tolerance 1; then
  br_pass "compare one level apart, --tolerance 1"
fi
br_exec compare lo.png hi.png --tolerance 0
if [[ $BR_RC -eq 4 ]]; then br_pass "compare one level apart, --tolerance 0 exits 4"; else
  br_fail "compare one level apart, --tolerance 0 exits 4" "exit status $BR_RC"
fi

br_finish

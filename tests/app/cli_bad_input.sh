# Bad input files as a user meets them: each must be refused with exit status 1 (2 for a bad
# builtin name or size, which is an option), one "brickray: ..." line that names the problem,
# no crash, no internal error and no output file. Usage: bash cli_bad_input.sh BRICKRAY DATA_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
br_init "$@"

S=(--size 32x24 --out out.png)  # every case names an output, which must not appear

# ------------------------------------------------------------------ inputs made here
"$BR_PY" - "$IN" <<'PY'
import gzip, struct, sys, os
d = sys.argv[1]
def w(name, data): open(os.path.join(d, name), 'wb').write(data)

w('plain.raw', bytes(512))
w('nodims_uint8.raw', bytes(512))
w('x_8x8x8.raw', bytes(512))
w('x_8x8x8_complex.raw', bytes(512))
w('x_8x0x8_uint8.raw', bytes(0))
w('short_8x8x8_uint8.raw', bytes(500))
w('long_8x8x8_uint8.raw', bytes(600))
w('short_8x8x8_float32.raw', bytes(512))      # a quarter of the 2048 bytes
# Products that wrap in 32 bits: 2^32 (wraps to 0, the size of this empty file) and 4.9e9.
w('wrap_65536x65536x1_uint8.raw', b'')
w('big_70000x70000x1_uint8.raw', bytes(100))
w('wrap_65536x65536x2_uint16.raw', b'')       # 2^34 bytes: wraps to 0 in 32 bits
w('huge_4294967296x4294967296x2_uint8.raw', bytes(16))  # overflows 64 bits

# BOV headers beside their data.
w('data_8x8x8_uint8.raw', bytes(range(256)) * 2)
def bov(name, text): w(name, text.encode())
good = 'DATA_FILE: data_8x8x8_uint8.raw\nDATA_SIZE: 8 8 8\nDATA_FORMAT: BYTE\nVARIABLE: v\n'
bov('no_size.bov', 'DATA_FILE: data_8x8x8_uint8.raw\nDATA_FORMAT: BYTE\n')
bov('empty_size.bov', 'DATA_FILE: data_8x8x8_uint8.raw\nDATA_SIZE:\nDATA_FORMAT: BYTE\n')
bov('two_sizes.bov', 'DATA_FILE: data_8x8x8_uint8.raw\nDATA_SIZE: 8 8\nDATA_FORMAT: BYTE\n')
bov('neg_size.bov', 'DATA_FILE: data_8x8x8_uint8.raw\nDATA_SIZE: 8 -8 8\nDATA_FORMAT: BYTE\n')
bov('word_size.bov', 'DATA_FILE: data_8x8x8_uint8.raw\nDATA_SIZE: 8 eight 8\nDATA_FORMAT: BYTE\n')
bov('no_format.bov', 'DATA_FILE: data_8x8x8_uint8.raw\nDATA_SIZE: 8 8 8\n')
bov('bad_format.bov', 'DATA_FILE: data_8x8x8_uint8.raw\nDATA_SIZE: 8 8 8\nDATA_FORMAT: COMPLEX\n')
bov('no_file.bov', 'DATA_SIZE: 8 8 8\nDATA_FORMAT: BYTE\n')
bov('missing_file.bov', 'DATA_FILE: not_there.raw\nDATA_SIZE: 8 8 8\nDATA_FORMAT: BYTE\n')
bov('folder_file.bov', 'DATA_FILE: .\nDATA_SIZE: 8 8 8\nDATA_FORMAT: BYTE\n')
bov('short_data.bov', 'DATA_FILE: data_8x8x8_uint8.raw\nDATA_SIZE: 8 8 9\nDATA_FORMAT: BYTE\n')
bov('short_float.bov', 'DATA_FILE: data_8x8x8_uint8.raw\nDATA_SIZE: 8 8 8\nDATA_FORMAT: FLOAT\n')
bov('offset_past.bov', good + 'BYTE_OFFSET: 1\n')
bov('big_size.bov', 'DATA_FILE: data_8x8x8_uint8.raw\nDATA_SIZE: 70000 70000 1\nDATA_FORMAT: BYTE\n')
bov('huge_size.bov', 'DATA_FILE: data_8x8x8_uint8.raw\nDATA_SIZE: 4294967296 4294967296 4294967296\nDATA_FORMAT: BYTE\n')
bov('components.bov', good + 'DATA_COMPONENTS: 3\n')
bov('bricklets.bov', good + 'DATA_BRICKLETS: 4 4 4\n')
bov('centering.bov', good + 'CENTERING: cell\n')
bov('endian.bov', good + 'DATA_ENDIAN: MIDDLE\n')
bov('brick_size.bov', good + 'BRICK_SIZE: 1 0 1\n')
bov('twice.bov', good + 'DATA_SIZE: 4 4 4\n')
bov('no_colon.bov', good + 'this line has no colon\n')
bov('empty.bov', '')
w('binary.bov', bytes(range(256)) * 4)
bov('long_line.bov', good + 'A' * 1000 + '\n')
bov('huge_line.bov', good + 'A' * 100000 + '\n')
bov('huge_header.bov', good + ('# comment\n' * 200000))
bov('control.bov', 'DATA_FILE: data_8x8x8_uint8.raw\nDATA_SIZE: 8 8 8\nDATA_FORMAT: BY\x1b[31mTE\r\n')

# NIfTI-1: a valid 8x8x8 float32 header, then one flaw per file.
def nii(dims=(8, 8, 8), datatype=16, bitpix=32, sizeof=348, ndim=None, vox=352.0,
        magic=b'n+1\0', payload=None, big=False):
    e = '>' if big else '<'
    h = bytearray(348)
    struct.pack_into(e + 'i', h, 0, sizeof)
    dim = [len(dims) if ndim is None else ndim] + list(dims) + [1] * (7 - len(dims))
    struct.pack_into(e + '8h', h, 40, *dim)
    struct.pack_into(e + 'hh', h, 70, datatype, bitpix)
    struct.pack_into(e + '8f', h, 76, 1, 1, 1, 1, 1, 0, 0, 0)
    struct.pack_into(e + 'f', h, 108, vox)
    h[344:348] = magic
    n = 1
    for v in dims: n *= max(v, 0)
    if payload is None: payload = bytes(n * max(bitpix, 8) // 8)
    return bytes(h) + bytes(4) + payload
w('sizeof.nii', nii(sizeof=123))
w('nifti2.nii', nii(sizeof=540))
w('dim7.nii', nii(ndim=7))
w('dim2.nii', nii(dims=(8, 8), ndim=2))
w('dim0.nii', nii(dims=(8, 0, 8)))
w('magic.nii', nii(magic=b'abc\0'))
w('pair.nii', nii(magic=b'ni1\0'))
w('bitpix.nii', nii(bitpix=16))
w('vox.nii', nii(vox=0.0))
w('vox_huge.nii', nii(vox=1e30))                 # past INT64_MAX: no int64 conversion may wrap
w('vox_far.nii', nii(vox=4e9))                   # past the end of the file
w('complex64.nii', nii(datatype=32, bitpix=64))
w('rgb24.nii', nii(datatype=128, bitpix=24))
w('int64.nii', nii(datatype=1024, bitpix=64))
w('header_only.nii', nii()[:200])
w('empty.nii', b'')
w('truncated.nii', nii()[:352 + 1000])           # 1000 of the 2048 data bytes
w('big.nii', nii(dims=(32767, 32767, 32767), payload=bytes(16)))
import random
good_nii = nii(payload=random.Random(1).randbytes(2048))  # incompressible, so a cut is in the data
assert len(gzip.compress(good_nii)) > 2000
w('truncated.nii.gz', gzip.compress(good_nii)[:1200])  # stream cut inside the data
z = bytearray(gzip.compress(good_nii))
for i in range(1000, 1100): z[i] ^= 0x5a            # corrupt the deflate data of the values
w('corrupt.nii.gz', bytes(z))
z = bytearray(gzip.compress(good_nii))
z[-8] ^= 0xff                                     # CRC-32 of the uncompressed data
w('badcrc.nii.gz', bytes(z))
w('notgzip.nii.gz', b'\x1f\x8b' + bytes(range(200)))
w('short.nii.gz', gzip.compress(nii()[:300]))     # header cut short after decompression
# 16384^3 float32 (16 TiB) declared by a 100-byte file: refused before any brick is allocated.
w('huge.nii.gz', gzip.compress(nii(dims=(16384, 16384, 16384), payload=b'')))
PY

# ------------------------------------------------------------------ missing and unreadable
br_case; expect_fail "missing raw file" 1 "$IN/nope_8x8x8_uint8.raw.*no such file" render "$IN/nope_8x8x8_uint8.raw" "${S[@]}"
br_case; expect_fail "missing bov file" 1 "nope.bov.*no such file" render "$IN/nope.bov" "${S[@]}"
br_case; expect_fail "missing nii file" 1 "nope.nii.*no such file" render "$IN/nope.nii" "${S[@]}"
br_case; expect_fail "missing nii.gz file" 1 "nope.nii.gz.*no such file" render "$IN/nope.nii.gz" "${S[@]}"
br_case; expect_fail "missing file of unknown format" 1 "nope.vol.*no such file" render "$IN/nope.vol" "${S[@]}"
br_case; expect_fail "info of a missing file" 1 "no such file" info "$IN/nope_8x8x8_uint8.raw"
cp "$IN/binary.bov" "$IN/volume.vol"
br_case; expect_fail "existing file of unknown format" 1 "volume.vol.*not a format" render "$IN/volume.vol" "${S[@]}"
mkdir -p "$IN/folder_8x8x8_uint8.raw" "$IN/folder.nii" "$IN/folder.bov"
br_case; expect_fail "raw name that is a folder" 1 "not a regular file" render "$IN/folder_8x8x8_uint8.raw" "${S[@]}"
br_case; expect_fail "nii name that is a folder" 1 "not a regular file" render "$IN/folder.nii" "${S[@]}"
br_case; expect_fail "bov name that is a folder" 1 "not a regular file" render "$IN/folder.bov" "${S[@]}"

# A FIFO named as an input must be refused, not block in open() for a writer that never comes.
mkfifo "$IN/fifo_8x8x8_uint8.raw" "$IN/fifo.nii" "$IN/fifo.bov" "$IN/fifo_data_8x8x8_uint8.raw"
printf 'DATA_FILE: fifo_data_8x8x8_uint8.raw\nDATA_SIZE: 8 8 8\nDATA_FORMAT: BYTE\n' >"$IN/fifo_data.bov"
br_case; BR_TIMEOUT=5 expect_fail "raw name that is a FIFO" 1 "not a regular file" render "$IN/fifo_8x8x8_uint8.raw" "${S[@]}"
br_case; BR_TIMEOUT=5 expect_fail "nii name that is a FIFO" 1 "not a regular file" render "$IN/fifo.nii" "${S[@]}"
br_case; BR_TIMEOUT=5 expect_fail "bov name that is a FIFO" 1 "not a regular file" render "$IN/fifo.bov" "${S[@]}"
br_case; BR_TIMEOUT=5 expect_fail "bov whose DATA_FILE is a FIFO" 1 "not a regular file" render "$IN/fifo_data.bov" "${S[@]}"
ln -s /dev/zero "$IN/zero_8x8x8_uint8.raw"
br_case; BR_TIMEOUT=5 expect_fail "raw name that links to /dev/zero" 1 "not a regular file" info "$IN/zero_8x8x8_uint8.raw"

cp "$IN/data_8x8x8_uint8.raw" "$IN/locked_8x8x8_uint8.raw"
chmod 000 "$IN/locked_8x8x8_uint8.raw"
printf 'DATA_FILE: locked_8x8x8_uint8.raw\nDATA_SIZE: 8 8 8\nDATA_FORMAT: BYTE\n' >"$IN/locked_data.bov"
# As root (CI) these run as nobody on a copy of the binary: root reads files whatever their mode.
br_case; chmod 777 "$BR_CASE"
BR_UNPRIVILEGED=1 expect_fail "unreadable raw file" 1 "permission denied" render "$IN/locked_8x8x8_uint8.raw" "${S[@]}"
br_case; chmod 777 "$BR_CASE"
BR_UNPRIVILEGED=1 expect_fail "bov whose data is unreadable" 1 "permission denied" render "$IN/locked_data.bov" "${S[@]}"

# ------------------------------------------------------------------ builtins (options: exit 2)
br_case; expect_fail "unknown builtin" 2 "builtin:nosuch.*marschner-lobb" render builtin:nosuch "${S[@]}"
br_case; expect_fail "empty builtin name" 2 "names no generated volume" render builtin: "${S[@]}"
br_case; expect_fail "builtin size 0" 2 "at least 2" render builtin:noise:0 "${S[@]}"
br_case; expect_fail "builtin size 1x1x1" 2 "at least 2" render builtin:shells:1x1x1 "${S[@]}"
br_case; expect_fail "builtin negative size" 2 "bad size" render builtin:shells:-8 "${S[@]}"
br_case; expect_fail "builtin two sizes" 2 "bad size" render builtin:shells:8x8 "${S[@]}"
br_case; expect_fail "builtin size with letters" 2 "bad size" render builtin:shells:8x8xq "${S[@]}"
br_case; expect_fail "builtin size past int64" 2 "bad size" render builtin:noise:99999999999999999999 "${S[@]}"
br_case; expect_fail "builtin 5000^3 (more than 2^36 values)" 2 "more than 2\^36" render builtin:noise:5000x5000x5000 "${S[@]}"
br_case; expect_fail "builtin product past int64" 2 "more than 2\^36" render builtin:noise:4294967296x4294967296x4294967296 "${S[@]}"
br_case; expect_fail "info of an unknown builtin" 2 "names no generated volume" info builtin:nosuch

# ------------------------------------------------------------------ raw names and sizes
br_case; expect_fail "raw name without dims" 1 "does not give its dimensions" render "$IN/plain.raw" "${S[@]}"
br_case; expect_fail "raw name with a word for dims" 1 "where its dimensions" render "$IN/nodims_uint8.raw" "${S[@]}"
br_case; expect_fail "raw name without type" 1 "no value type" render "$IN/x_8x8x8.raw" "${S[@]}"
br_case; expect_fail "raw name with unknown type" 1 "unknown value type 'complex'" render "$IN/x_8x8x8_complex.raw" "${S[@]}"
br_case; expect_fail "raw name with a zero dim" 1 "dimensions" render "$IN/x_8x0x8_uint8.raw" "${S[@]}"
br_case; expect_fail "raw file too short" 1 "has 500 bytes.*need exactly 512" render "$IN/short_8x8x8_uint8.raw" "${S[@]}"
br_case; expect_fail "raw file too long" 1 "has 600 bytes.*need exactly 512" render "$IN/long_8x8x8_uint8.raw" "${S[@]}"
br_case; expect_fail "raw float32 file too short" 1 "has 512 bytes.*need exactly 2048" render "$IN/short_8x8x8_float32.raw" "${S[@]}"
br_case; expect_fail "raw 65536x65536x1 (2^32 wraps to 0)" 1 "has 0 bytes.*need exactly 4294967296" render "$IN/wrap_65536x65536x1_uint8.raw" "${S[@]}"
br_case; expect_fail "raw 70000x70000x1 for 100 bytes" 1 "has 100 bytes.*need exactly 4900000000" render "$IN/big_70000x70000x1_uint8.raw" "${S[@]}"
br_case; expect_fail "raw 65536x65536x2 uint16 (2^34 bytes)" 1 "need exactly 17179869184" render "$IN/wrap_65536x65536x2_uint16.raw" "${S[@]}"
br_case; expect_fail "raw dims past 64 bits" 1 "64 bits" render "$IN/huge_4294967296x4294967296x2_uint8.raw" "${S[@]}"
br_case; expect_fail "info of a raw file too short" 1 "need exactly 512" info "$IN/short_8x8x8_uint8.raw"

# ------------------------------------------------------------------ BOV headers
br_case; expect_fail "bov without DATA_SIZE" 1 "no_size.bov.*no DATA_SIZE" render "$IN/no_size.bov" "${S[@]}"
br_case; expect_fail "bov with empty DATA_SIZE" 1 "DATA_SIZE" render "$IN/empty_size.bov" "${S[@]}"
br_case; expect_fail "bov with two sizes" 1 "DATA_SIZE is '8 8'" render "$IN/two_sizes.bov" "${S[@]}"
br_case; expect_fail "bov with a negative size" 1 "DATA_SIZE.*positive" render "$IN/neg_size.bov" "${S[@]}"
br_case; expect_fail "bov with a word for a size" 1 "DATA_SIZE.*positive" render "$IN/word_size.bov" "${S[@]}"
br_case; expect_fail "bov without DATA_FORMAT" 1 "no DATA_FORMAT" render "$IN/no_format.bov" "${S[@]}"
br_case; expect_fail "bov with bad DATA_FORMAT" 1 "DATA_FORMAT 'COMPLEX'" render "$IN/bad_format.bov" "${S[@]}"
br_case; expect_fail "bov without DATA_FILE" 1 "no DATA_FILE" render "$IN/no_file.bov" "${S[@]}"
br_case; expect_fail "bov whose DATA_FILE is missing" 1 "missing_file.bov.*not_there.raw" render "$IN/missing_file.bov" "${S[@]}"
br_case; expect_fail "bov whose DATA_FILE is a folder" 1 "not a regular file" render "$IN/folder_file.bov" "${S[@]}"
br_case; expect_fail "bov data file too short" 1 "has 512 bytes.*need 576" render "$IN/short_data.bov" "${S[@]}"
br_case; expect_fail "bov float data file too short" 1 "has 512 bytes.*need 2048" render "$IN/short_float.bov" "${S[@]}"
br_case; expect_fail "bov BYTE_OFFSET past the data" 1 "BYTE_OFFSET 1.*need 513" render "$IN/offset_past.bov" "${S[@]}"
br_case; expect_fail "bov 70000x70000x1 for 512 bytes" 1 "need 4900000000" render "$IN/big_size.bov" "${S[@]}"
br_case; expect_fail "bov DATA_SIZE past 64 bits" 1 "too large" render "$IN/huge_size.bov" "${S[@]}"
br_case; expect_fail "bov DATA_COMPONENTS 3" 1 "DATA_COMPONENTS is 3" render "$IN/components.bov" "${S[@]}"
br_case; expect_fail "bov DATA_BRICKLETS" 1 "DATA_BRICKLETS" render "$IN/bricklets.bov" "${S[@]}"
br_case; expect_fail "bov bad CENTERING" 1 "CENTERING" render "$IN/centering.bov" "${S[@]}"
br_case; expect_fail "bov bad DATA_ENDIAN" 1 "DATA_ENDIAN" render "$IN/endian.bov" "${S[@]}"
br_case; expect_fail "bov zero BRICK_SIZE" 1 "BRICK_SIZE" render "$IN/brick_size.bov" "${S[@]}"
br_case; expect_fail "bov key given twice" 1 "DATA_SIZE twice" render "$IN/twice.bov" "${S[@]}"
br_case; expect_fail "bov line without a colon" 1 "not KEY: value" render "$IN/no_colon.bov" "${S[@]}"
br_case; expect_fail "empty bov file" 1 "empty.bov.*no DATA_SIZE" render "$IN/empty.bov" "${S[@]}"
br_case; expect_fail "binary bov file" 1 "binary.bov.*line 1 holds binary data" render "$IN/binary.bov" "${S[@]}"
br_case; expect_fail "bov with a 1000-character line" 1 "line 5 \('A{40}\.\.\.'\) is not KEY: value\.$" render "$IN/long_line.bov" "${S[@]}"
br_case; expect_fail "bov with a 100000-character line" 1 "line 5 has 100000 characters, more than the 8192 a line may have, so it is not a BOV header\.$" render "$IN/huge_line.bov" "${S[@]}"
br_case; expect_fail "bov header of 2 MB" 1 "huge_header.bov' cannot be used: it has [0-9]+ bytes, more than the 1048576 a text header or list may have" render "$IN/huge_header.bov" "${S[@]}"
br_case; expect_fail "bov with a control character" 1 "DATA_FORMAT 'BY\\\\x1B\[31mTE' is not" render "$IN/control.bov" "${S[@]}"
br_case; expect_fail "info of a bov without DATA_SIZE" 1 "no DATA_SIZE" info "$IN/no_size.bov"

# ------------------------------------------------------------------ NIfTI
br_case; expect_fail "nii bad sizeof_hdr" 1 "sizeof_hdr is 123" render "$IN/sizeof.nii" "${S[@]}"
br_case; expect_fail "nii NIfTI-2" 1 "NIfTI-2" render "$IN/nifti2.nii" "${S[@]}"
br_case; expect_fail "nii dim[0]=7" 1 "7 dimensions" render "$IN/dim7.nii" "${S[@]}"
br_case; expect_fail "nii dim[0]=2" 1 "2 dimensions" render "$IN/dim2.nii" "${S[@]}"
br_case; expect_fail "nii dim[2]=0" 1 "dim\[2\] is 0" render "$IN/dim0.nii" "${S[@]}"
br_case; expect_fail "nii bad magic" 1 "magic" render "$IN/magic.nii" "${S[@]}"
br_case; expect_fail "nii .hdr/.img magic" 1 "hdr/.img" render "$IN/pair.nii" "${S[@]}"
br_case; expect_fail "nii bitpix against datatype" 1 "bitpix is 16" render "$IN/bitpix.nii" "${S[@]}"
br_case; expect_fail "nii vox_offset inside the header" 1 "vox_offset" render "$IN/vox.nii" "${S[@]}"
br_case; expect_fail "nii vox_offset 1e30" 1 "vox_offset 1e\+30 is too large" render "$IN/vox_huge.nii" "${S[@]}"
br_case; expect_fail "nii vox_offset past the end" 1 "vox_offset 4000000000.*need 4000002048" render "$IN/vox_far.nii" "${S[@]}"
br_case; expect_fail "nii complex64" 1 "complex64" render "$IN/complex64.nii" "${S[@]}"
br_case; expect_fail "nii RGB24" 1 "RGB24" render "$IN/rgb24.nii" "${S[@]}"
br_case; expect_fail "nii int64" 1 "int64" render "$IN/int64.nii" "${S[@]}"
br_case; expect_fail "nii header cut short" 1 "200 bytes.*348" render "$IN/header_only.nii" "${S[@]}"
br_case; expect_fail "empty nii" 1 "0 bytes.*348" render "$IN/empty.nii" "${S[@]}"
br_case; expect_fail "nii data cut short" 1 "1352 bytes.*need 2400" render "$IN/truncated.nii" "${S[@]}"
br_case; expect_fail "nii 32767^3 for 16 bytes" 1 "need" render "$IN/big.nii" "${S[@]}"
br_case; BR_TIMEOUT=20 expect_fail "nii.gz declaring 16 TiB" 1 "rank 0 would hold 16 TiB of bricks of .*huge.nii.gz, but it has .* \(MemAvailable .*, cgroup room .*\); use more ranks, or --memory-check off to try anyway$" render "$IN/huge.nii.gz" "${S[@]}"
br_case; expect_fail "nii.gz stream cut short" 1 "truncated.nii.gz.*(ends|damaged|unexpected end)" render "$IN/truncated.nii.gz" "${S[@]}"
br_case; expect_fail "nii.gz corrupt data" 1 "corrupt.nii.gz" render "$IN/corrupt.nii.gz" "${S[@]}"
br_case; expect_fail "nii.gz bad CRC" 1 "badcrc.nii.gz" render "$IN/badcrc.nii.gz" "${S[@]}"
br_case; expect_fail "nii.gz that is not gzip" 1 "notgzip.nii.gz" render "$IN/notgzip.nii.gz" "${S[@]}"
br_case; expect_fail "nii.gz header cut short" 1 "300 bytes after decompression" render "$IN/short.nii.gz" "${S[@]}"
br_case; expect_fail "info of a corrupt nii.gz" 1 "corrupt.nii.gz" info "$IN/corrupt.nii.gz"
br_case; expect_fail "info of a nii.gz cut short" 1 "truncated.nii.gz.*(ends|damaged|unexpected end)" info "$IN/truncated.nii.gz"

# ------------------------------------------------------------------ variables and time steps
br_case; expect_fail "--time 7 on a 2-step NIfTI" 2 "2 time steps.*time step 7" render "$DATA/example4d.nii.gz" --time 7 "${S[@]}"
br_case; expect_fail "--time 2 on a 2-step NIfTI" 2 "time step 2 does not exist" render "$DATA/example4d.nii.gz" --time 2 "${S[@]}"
br_case; expect_fail "--time -1" 2 "time" render "$DATA/example4d.nii.gz" --time -1 "${S[@]}"
br_case; expect_fail "--time 1 on a 3-D volume" 2 "1 time step" render builtin:shells:8 --time 1 "${S[@]}"
br_case; expect_fail "info --time 7 on a 2-step NIfTI" 2 "time step 7" info "$DATA/example4d.nii.gz" --time 7
br_case; expect_fail "--var that does not exist" 2 "no variable 'density'" render builtin:shells:8 --var density "${S[@]}"

br_finish

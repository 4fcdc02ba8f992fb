# Inputs that must work, end to end: the four real volumes render and `info` reports what their
# README says; awkward but valid volumes (all NaN, constant, one voxel thick, every value type,
# big-endian) render with exit 0; the stats file carries every key of docs/design.md §7.
# Usage: bash cli_inputs_ok.sh BRICKRAY DATA_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
br_init "$@"

S=(--size 160x120)

# expect_info NAME INPUT LINE...: `brickray info INPUT` succeeds and prints every LINE exactly.
expect_info() {
  local name=$1 input=$2 line missing=""
  shift 2
  br_case
  expect_ok "$name" info "$input" || return
  for line in "$@"; do grep -qxF -- "$line" "$BR_OUT" || missing+=" '$line'"; done
  if [[ -z "$missing" ]]; then br_pass "$name prints $*"; else
    br_fail "$name prints the expected lines" "missing$missing"
  fi
}

# expect_render NAME MODE INPUT ARGS...: renders INPUT to a 160x120 out.png in a fresh case
# folder and checks it with png_check MODE (content or background; BG=R,G,B for the latter).
expect_render() {
  local name=$1 mode=$2
  shift 2
  br_case
  expect_ok "$name" render "$@" "${S[@]}" --out out.png -q || return 1
  expect_png "$name: image has $mode" out.png "$mode" 160 120 "${BG:-0,0,0}"
}

# ------------------------------------------------------------------ the real volumes
if [[ -f "$DATA/ch2.nii.gz" ]]; then
  expect_render "ch2.nii.gz renders" content "$DATA/ch2.nii.gz"
  expect_render "ch2.nii.gz renders shaded, 4 bricks" content "$DATA/ch2.nii.gz" --shade --bricks-per-rank 4
  expect_info "info ch2.nii.gz" "$DATA/ch2.nii.gz" "dims: 181x217x181" "type: uint8" "spacing: 1 1 1" "time steps: 1"
  expect_render "example4d.nii.gz renders" content "$DATA/example4d.nii.gz"
  t0="$BR_CASE/out.png"
  expect_render "example4d.nii.gz --time 1 renders" content "$DATA/example4d.nii.gz" --time 1
  if cmp -s "$t0" "$BR_CASE/out.png"; then
    BR_LAST_CMD="" br_fail "time steps 0 and 1 give different images" "the two PNGs are identical"
  else br_pass "time steps 0 and 1 give different images"; fi
  expect_info "info example4d.nii.gz" "$DATA/example4d.nii.gz" "dims: 128x96x24" "type: int16" "time steps: 2"
  expect_info "info example4d.nii.gz --time 1" "$DATA/example4d.nii.gz" "dims: 128x96x24" "time steps: 2"
  expect_render "cranium_ct.bov renders" content "$DATA/cranium_ct.bov" --colormap grayscale
  expect_info "info cranium_ct.bov" "$DATA/cranium_ct.bov" "dims: 256x256x108" "type: int16" \
    "spacing: 0.95703125 0.95703125 1.5" "range: -1024 2986"
  expect_render "cranium_ct raw renders" content "$DATA/cranium_ct_256x256x108_int16.raw"
  expect_info "info cranium_ct raw" "$DATA/cranium_ct_256x256x108_int16.raw" "dims: 256x256x108" "type: int16" "range: -1024 2986"
  expect_render "nachr water density renders" content "$DATA/nachr_water_density_46x46x78_float32.raw"
  expect_info "info nachr water density" "$DATA/nachr_water_density_46x46x78_float32.raw" "dims: 46x46x78" "type: float32"
else
  BR_LAST_CMD="" br_fail "real volumes" "no $DATA/ch2.nii.gz (the CTest fixture data.prepare makes it)"
fi

# ------------------------------------------------------------------ volumes made here
"$BR_PY" - "$IN" <<'PY'
import gzip, math, os, struct, sys
d = sys.argv[1]
def w(name, data): open(os.path.join(d, name), 'wb').write(data)
def field(nx, ny, nz):
    # a smooth bump in [0, 1], so every type shows structure after scaling
    return [0.5 + 0.5 * math.sin(i * 0.4) * math.cos(j * 0.3) * math.cos(k * 0.35 + 0.2)
            for k in range(nz) for j in range(ny) for i in range(nx)]
v = field(16, 16, 16)
codes = {'uint8': ('B', 255), 'int8': ('b', 127), 'uint16': ('H', 65535), 'int16': ('h', 32767),
         'uint32': ('I', 4e9), 'int32': ('i', 2e9), 'float32': ('f', 1.0), 'float64': ('d', 1.0)}
for t, (c, scale) in codes.items():
    vals = [x * scale for x in v] if c in 'fd' else [int(x * scale) for x in v]
    w('v_16x16x16_%s.raw' % t, struct.pack('<%d%s' % (len(vals), c), *vals))
w('nan_16x16x16_float32.raw', struct.pack('<f', float('nan')) * 4096)
# NaN in the slices z < 8, values in the rest: the NaN half must not blank the other.
w('halfnan_16x16x16_float32.raw', b''.join(struct.pack('<f', x if i >= 8 * 256 else float('nan')) for i, x in enumerate(v)))
w('const_16x16x16_float32.raw', struct.pack('<f', 3.5) * 4096)
w('const_16x16x16_uint8.raw', bytes([7]) * 4096)
w('zero_16x16x16_int16.raw', bytes(8192))
for dims in [(64, 64, 1), (1, 64, 64), (64, 1, 64), (1, 1, 1), (2, 1, 1), (64, 64, 2)]:
    f = field(*dims)
    w('thin_%dx%dx%d_float32.raw' % dims, struct.pack('<%df' % len(f), *f))
# The same float32 values as NIfTI little- and big-endian, gzip, and as BOV little and big.
def nii(values, big):
    e = '>' if big else '<'
    h = bytearray(348)
    struct.pack_into(e + 'i', h, 0, 348)
    struct.pack_into(e + '8h', h, 40, 3, 16, 16, 16, 1, 1, 1, 1)
    struct.pack_into(e + 'hh', h, 70, 16, 32)
    struct.pack_into(e + '8f', h, 76, 1, 1, 1, 1, 1, 0, 0, 0)
    struct.pack_into(e + 'ff', h, 108, 352.0, 0.0)
    h[344:348] = b'n+1\0'
    return bytes(h) + bytes(4) + struct.pack(e + '%df' % len(values), *values)
w('le.nii', nii(v, False))
w('be.nii', nii(v, True))
w('le.nii.gz', gzip.compress(nii(v, False)))
w('v_be.raw', struct.pack('>%df' % len(v), *v))
w('le.bov', b'# a comment\nDATA_FILE: v_16x16x16_float32.raw\nDATA_SIZE: 16 16 16\nDATA_FORMAT: FLOAT\n'
            b'BRICK_SIZE: 15 15 15\n')
w('be.bov', b'DATA_FILE: v_be.raw\r\nDATA_SIZE: 16 16 16\r\nDATA_FORMAT: FLOAT\r\nDATA_ENDIAN: BIG\r\n'
            b'BRICK_SIZE: 15 15 15\r\n')
PY

for t in uint8 int8 uint16 int16 uint32 int32 float32 float64; do
  expect_render "raw $t renders" content "$IN/v_16x16x16_$t.raw"
done

# One volume, five encodings: the images must be identical, byte for byte.
expect_render "float32 raw renders" content "$IN/v_16x16x16_float32.raw"
ref="$BR_CASE/out.png"
for f in le.nii be.nii le.nii.gz le.bov be.bov; do
  if expect_render "$f renders" content "$IN/$f"; then
    if cmp -s "$ref" "$BR_CASE/out.png"; then br_pass "$f gives the raw file's image"; else
      BR_LAST_CMD="" br_fail "$f gives the raw file's image" "the PNGs differ"
    fi
  fi
done

# All NaN: nothing to draw, so the image is the background, and info says so.
BG=51,102,153 expect_render "all-NaN volume renders" background "$IN/nan_16x16x16_float32.raw" --background 0.2,0.4,0.6
BG=51,102,153 expect_render "all-NaN volume renders shaded" background "$IN/nan_16x16x16_float32.raw" --background 0.2,0.4,0.6 --shade
BG=51,102,153 expect_render "all-NaN volume with --range" background "$IN/nan_16x16x16_float32.raw" --background '#336699' --range 0:1
expect_info "info of an all-NaN volume" "$IN/nan_16x16x16_float32.raw" "range: none (all values are NaN)"
expect_render "half-NaN volume renders" content "$IN/halfnan_16x16x16_float32.raw"

# Constant volumes: a range of zero width must not divide by zero into a crash or NaN pixels.
for f in const_16x16x16_float32.raw const_16x16x16_uint8.raw zero_16x16x16_int16.raw; do
  br_case
  expect_ok "constant volume $f renders" render "$IN/$f" "${S[@]}" --out out.png -q &&
    expect_png "constant volume $f gives a valid PNG" out.png any 160 120
done
expect_info "info of a constant volume" "$IN/const_16x16x16_float32.raw" "range: 3.5 3.5"

# One voxel thick, seen face on; and the degenerate 1x1x1 and 2x1x1 (must not crash).
expect_render "64x64x1 renders" content "$IN/thin_64x64x1_float32.raw"
expect_render "64x64x1 renders shaded in 4 bricks" content "$IN/thin_64x64x1_float32.raw" --shade --bricks-per-rank 4
expect_render "64x64x1 renders with --simd scalar" content "$IN/thin_64x64x1_float32.raw" --simd scalar
expect_render "64x64x2 renders" content "$IN/thin_64x64x2_float32.raw"
expect_render "1x64x64 renders seen along x" content "$IN/thin_1x64x64_float32.raw" --azimuth 90
expect_render "64x1x64 renders seen along y" content "$IN/thin_64x1x64_float32.raw" --elevation 90
for f in thin_1x1x1_float32.raw thin_2x1x1_float32.raw; do
  br_case
  expect_ok "$f renders" render "$IN/$f" "${S[@]}" --out out.png -q --shade &&
    expect_png "$f gives a valid PNG" out.png any 160 120
done

# Builtins at their smallest and default sizes.
expect_render "builtin:marschner-lobb:2 renders" any builtin:marschner-lobb:2
expect_render "builtin:shells:32 renders" content builtin:shells:32
expect_render "builtin:noise:16x8x4 renders" content builtin:noise:16x8x4

# ------------------------------------------------------------------ stats files
br_case
if expect_ok "render --stats" render builtin:marschner-lobb:32 --size 64x48 --out out.png --stats s.json -q; then
  why=$("$BR_PY" - s.json 1 64 48 <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
keys = ['schema', 'input', 'dims', 'type', 'image', 'ranks', 'threads_per_rank', 'bricks', 'renderer',
        'compositor', 'frames', 'first_frame_s', 'mean_frame_s', 'median_frame_s', 'fps',
        'samples_per_frame', 'samples_per_s', 'read_s', 'stages_mean_s', 'composite_bytes_sent_max',
        'composite_bytes_sent_total', 'peak_rss_bytes_max', 'peak_rss_bytes_sum',
        'render_s_min', 'render_s_max', 'samples_per_rank_min', 'samples_per_rank_max', 'wait_s_max',
        'composite_s_max', 'composite_cpu_s_max', 'composite_cpu_s_max_median', 'cost_alpha_s', 'cost_bytes_per_s',
        'cost_s_per_pixel', 'cost_s_per_pixel_copied', 'composite_predicted_s']
bad = [k for k in keys if k not in s]
bad += ['stages_mean_s.' + k for k in ['metadata', 'overhead', 'render', 'wait', 'composite', 'other']
        if k not in s.get('stages_mean_s', {})]
if bad: print('missing keys: ' + ', '.join(bad)); sys.exit(1)
want = {'schema': 1, 'frames': int(sys.argv[2]), 'image': [int(sys.argv[3]), int(sys.argv[4])],
        'dims': [32, 32, 32], 'type': 'float32', 'ranks': 1}
wrong = ['%s is %r, not %r' % (k, s[k], v) for k, v in want.items() if s[k] != v]
for k in ['first_frame_s', 'mean_frame_s', 'median_frame_s', 'fps', 'samples_per_frame', 'read_s', 'peak_rss_bytes_max']:
    if not (isinstance(s[k], (int, float)) and s[k] > 0): wrong.append('%s is %r, not positive' % (k, s[k]))
# One rank: nobody to wait for, the spread over ranks is this rank, no cost model ran.
st = s['stages_mean_s']
if st['wait'] != 0: wrong.append('wait is %r at one rank' % st['wait'])
if not (s['render_s_min'] == s['render_s_max'] == st['render']): wrong.append('render min/max/mean differ at one rank')
if not (s['samples_per_rank_min'] == s['samples_per_rank_max'] == s['samples_per_frame']):
    wrong.append('samples per rank min/max differ from samples_per_frame at one rank')
if sum(st.values()) > s['mean_frame_s'] * (1 + 1e-9): wrong.append('the stages add up to more than the frame')
if wrong: print('; '.join(wrong)); sys.exit(1)
PY
  ) && br_pass "render stats file has every key of docs/design.md §7" ||
    BR_LAST_CMD="" br_fail "render stats file has every key of docs/design.md §7" "$why"
fi
br_case
if expect_ok "bench --frames 4 --stats" bench builtin:marschner-lobb:32 --frames 4 --size 64x48 --stats s.json -q; then
  why=$("$BR_PY" - s.json <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
errs = []
if s.get('frames') != 4: errs.append('frames is %r, not 4' % s.get('frames'))
if s.get('image') != [64, 48]: errs.append('image is %r' % s.get('image'))
if len(s.get('frame_s', [])) != 4: errs.append('frame_s has %d entries' % len(s.get('frame_s', [])))
if errs: print('; '.join(errs)); sys.exit(1)
PY
  ) && br_pass "bench stats file says frames=4" || BR_LAST_CMD="" br_fail "bench stats file says frames=4" "$why"
fi

br_finish

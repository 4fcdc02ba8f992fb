# Bad options and option files as a user meets them: exit status 2 for a bad option value, 1 for
# a view or colour-map file that cannot be used; one "brickray: ..." line naming the problem, no
# crash or internal error, and no output file. Usage: bash cli_options.sh BRICKRAY DATA_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
br_init "$@"

M=builtin:marschner-lobb:16
S=(--size 32x24 --out out.png)

# ------------------------------------------------------------------ option files made here
cd "$IN" || exit 2
echo '{"focus": [0, 0,' >view_cut.json
echo '{"focus": [0, 0, 0], "zoomy": 2}' >view_unknown.json
echo '{"eyeAngle": 2}' >view_visit.json
echo '{"viewAngle": "wide"}' >view_type.json
echo '{"viewNormal": [0, 0, 0]}' >view_zero.json
echo '{"viewUp": [0, 0, 1], "viewNormal": [0, 0, 1]}' >view_parallel.json
echo '{"focus": [0, 0]}' >view_short.json
echo '[1, 2]' >view_array.json
: >view_empty.json
echo '{"imageZoom": 1e400}' >view_overflow.json
printf '{"imageZoom": 2}\x01\xff' >view_binary.json
mkdir -p view_folder.json cmap_folder.json
mkfifo view_fifo.json cmap_fifo.json
echo '[{"Name": "x", "RGBPoints": [0, 1, 0, 0, 1, 0, 0' >cmap_cut.json
echo '[{"Name": "x"}]' >cmap_no_points.json
echo '[{"Name": "x", "RGBPoints": [0, 1, 0]}]' >cmap_three.json
echo '[]' >cmap_none.json
echo '[{"Name": "x", "RGBPoints": [1, 1, 0, 0, 0, 0, 0, 1]}]' >cmap_decreasing.json
echo '[{"Name": "x", "RGBPoints": [0, 5, 0, 0, 1, 0, 0, 1]}]' >cmap_colour.json
echo '[{"Name": "x", "RGBPoints": [0, 1e400, 0, 0, 1, 0, 0, 1]}]' >cmap_overflow.json

# ------------------------------------------------------------------ --size
br_case; expect_fail "--size 0x0" 2 "--size 0x0 must be at least 1x1" render $M --size 0x0 --out out.png
br_case; expect_fail "--size 0x10" 2 "at least 1x1" render $M --size 0x10 --out out.png
br_case; expect_fail "--size -5x10" 2 "--size" render $M --size -5x10 --out out.png
br_case; expect_fail "--size 100000x100000" 2 "--size 100000x100000 is too large" render $M --size 100000x100000 --out out.png
br_case; expect_fail "--size 32768x32768 (2^30 pixels)" 2 "too large" render $M --size 32768x32768 --out out.png
br_case; expect_fail "--size past int64" 2 "--size" render $M --size 99999999999999999999x1 --out out.png
br_case; expect_fail "--size abc" 2 "--size must be WIDTHxHEIGHT.*'abc'" render $M --size abc --out out.png
br_case; expect_fail "--size 10x" 2 "WIDTHxHEIGHT" render $M --size 10x --out out.png
br_case; expect_fail "--size 10x10x10" 2 "WIDTHxHEIGHT" render $M --size 10x10x10 --out out.png
br_case; expect_fail "--size 1.5x10" 2 "WIDTHxHEIGHT" render $M --size 1.5x10 --out out.png
br_case; expect_fail "--size empty" 2 "WIDTHxHEIGHT" render $M --size "" --out out.png
br_case; expect_fail "--size without a value" 2 "--size" render $M --size

# ------------------------------------------------------------------ names chosen from lists
br_case; expect_fail "--simd avx" 2 "--simd must be one of scalar, native, not 'avx'" render $M --simd avx "${S[@]}"
br_case; expect_fail "--compositor bogus" 2 "--compositor must be one of.*'bogus'" render $M --compositor bogus "${S[@]}"
br_case; expect_fail "--io bogus" 2 "--io must be one of" render $M --io bogus "${S[@]}"
br_case; expect_fail "--renderer ospray" 2 "--renderer must be one of brickray, sort-middle, slivr, not 'ospray'" render $M --renderer ospray "${S[@]}"
# The baselines run one thread per rank with their own exchange (docs/design.md §8).
br_case; expect_fail "sort-middle --threads 2" 2 "--renderer sort-middle runs one thread per rank.*mpirun -np N.*--threads 2" render $M --renderer sort-middle --threads 2 "${S[@]}"
br_case; expect_fail "slivr --threads 4" 2 "--renderer slivr runs one thread per rank" bench $M --renderer slivr --threads 4 --frames 2 --size 32x24
br_case; expect_fail "sort-middle --compositor" 2 "--renderer sort-middle composites with its own sample exchange, so --compositor binary-swap does not apply" render $M --renderer sort-middle --compositor binary-swap "${S[@]}"
br_case; expect_fail "sort-middle --compositor direct-send" 2 "own sample exchange, so --compositor direct-send" render $M --renderer sort-middle --compositor direct-send "${S[@]}"
br_case; expect_fail "slivr --compositor radix-k" 2 "--renderer slivr composites with its own direct send, so --compositor radix-k does not apply" render $M --renderer slivr --compositor radix-k "${S[@]}"
br_case; expect_fail "slivr --jitter" 2 "--jitter is not available with --renderer slivr" render $M --renderer slivr --jitter "${S[@]}"
br_case; expect_fail "unknown colormap name" 2 "--colormap \"nosuch\" is neither.*viridis" render $M --colormap nosuch "${S[@]}"

# ------------------------------------------------------------------ numbers
br_case; expect_fail "--threads -1" 2 "--threads" render $M --threads -1 "${S[@]}"
br_case; expect_fail "--threads abc" 2 "--threads" render $M --threads abc "${S[@]}"
br_case; expect_fail "--bricks-per-rank 0" 2 "--bricks-per-rank" render $M --bricks-per-rank 0 "${S[@]}"
br_case; expect_fail "--ghost 0" 2 "--ghost" render $M --ghost 0 "${S[@]}"
br_case; expect_fail "--sampling-rate 0" 2 "--sampling-rate" render $M --sampling-rate 0 "${S[@]}"
br_case; expect_fail "--sampling-rate nan" 2 "--sampling-rate" render $M --sampling-rate nan "${S[@]}"
br_case; expect_fail "--ert 0" 2 "--ert" render $M --ert 0 "${S[@]}"
br_case; expect_fail "--ert 2" 2 "--ert" render $M --ert 2 "${S[@]}"
br_case; expect_fail "--zoom 0" 2 "--zoom" render $M --zoom 0 "${S[@]}"
br_case; expect_fail "--zoom inf" 2 "--zoom" render $M --zoom inf "${S[@]}"
br_case; expect_fail "--azimuth nan" 2 "--azimuth" render $M --azimuth nan "${S[@]}"
br_case; expect_fail "--opacity-unit -1" 2 "--opacity-unit" render $M --opacity-unit -1 "${S[@]}"
br_case; expect_fail "--opacity-unit nan" 2 "--opacity-unit" render $M --opacity-unit nan "${S[@]}"
br_case; expect_fail "bench --frames 0" 2 "--frames must be between 1" bench $M --frames 0 "${S[@]}"
br_case; expect_fail "render --frames (bench only)" 2 "--frames" render $M --frames 4 "${S[@]}"

# ------------------------------------------------------------------ transfer function
br_case; expect_fail "bad --opacity" 2 "--opacity term \"zzz\"" render $M --opacity zzz "${S[@]}"
br_case; expect_fail "bad --opacity ramp" 2 "--opacity" render $M --opacity ramp:x,1 "${S[@]}"
br_case; expect_fail "--range 5:1" 2 "--range must be LO:HI.*\"5:1\"" render $M --range 5:1 "${S[@]}"
br_case; expect_fail "--range 1:1" 2 "--range" render $M --range 1:1 "${S[@]}"
br_case; expect_fail "--range abc" 2 "--range" render $M --range abc "${S[@]}"
br_case; expect_fail "--range nan:1" 2 "--range" render $M --range nan:1 "${S[@]}"
br_case; expect_fail "--background 1,2" 2 "--background" render $M --background 1,2 "${S[@]}"
br_case; expect_fail "--background 2,0,0" 2 "--background" render $M --background 2,0,0 "${S[@]}"
br_case; expect_fail "--background #zzzzzz" 2 "--background" render $M --background '#zzzzzz' "${S[@]}"

# ------------------------------------------------------------------ command line shape
br_case; expect_fail "no subcommand" 2 "subcommand is required" 
br_case; expect_fail "unknown subcommand" 2 "paint" paint $M
br_case; expect_fail "no input" 2 "INPUT is required" render
br_case; expect_fail "unknown option" 2 "--bogus" render $M --bogus "${S[@]}"
br_case; expect_fail "two inputs" 2 "extra" render $M extra "${S[@]}"
br_case; expect_fail "empty input" 2 "no input" render "" "${S[@]}"

# ------------------------------------------------------------------ view files (exit 1: bad input)
br_case; expect_fail "missing view file" 1 "view file \".*nope.json\" cannot be read: no such file" render $M --view "$IN/nope.json" "${S[@]}"
br_case; expect_fail "malformed view JSON" 1 "view_cut.json\" is not valid JSON" render $M --view "$IN/view_cut.json" "${S[@]}"
br_case; expect_fail "empty view file" 1 "not valid JSON" render $M --view "$IN/view_empty.json" "${S[@]}"
br_case; expect_fail "view JSON with an unknown key" 1 "unknown key \"zoomy\"" render $M --view "$IN/view_unknown.json" "${S[@]}"
br_case; expect_fail "view JSON with a VisIt-only key" 1 "eyeAngle" render $M --view "$IN/view_visit.json" "${S[@]}"
br_case; expect_fail "view JSON with a string angle" 1 "viewAngle\" that is not a number" render $M --view "$IN/view_type.json" "${S[@]}"
br_case; expect_fail "view JSON with a zero normal" 1 "zero viewNormal" render $M --view "$IN/view_zero.json" "${S[@]}"
br_case; expect_fail "view JSON with up along normal" 1 "parallel" render $M --view "$IN/view_parallel.json" "${S[@]}"
br_case; expect_fail "view JSON with a 2-vector focus" 1 "focus\" that is not a list of 3" render $M --view "$IN/view_short.json" "${S[@]}"
br_case; expect_fail "view JSON that is an array" 1 "not hold a JSON object" render $M --view "$IN/view_array.json" "${S[@]}"
br_case; expect_fail "view JSON number past double (1e400)" 1 "view_overflow.json" render $M --view "$IN/view_overflow.json" "${S[@]}"
br_case; expect_fail "view JSON with binary bytes" 1 "view_binary.json\" is not valid JSON" render $M --view "$IN/view_binary.json" "${S[@]}"
br_case; expect_fail "view file that is a folder" 1 "view_folder.json.*(folder|directory)" render $M --view "$IN/view_folder.json" "${S[@]}"
br_case; BR_TIMEOUT=5 expect_fail "view file that is a FIFO" 1 "view_fifo.json" render $M --view "$IN/view_fifo.json" "${S[@]}"

# ------------------------------------------------------------------ --scale and --memory-check
echo '{"axis3DScales": [1, 1, 2]}' >"$IN/view_scaled.json"
br_case; expect_fail "--scale with two numbers" 2 "--scale must be three positive numbers SX,SY,SZ.*'1,2'" render $M --scale 1,2 "${S[@]}"
br_case; expect_fail "--scale with a zero" 2 "--scale must be three positive numbers" render $M --scale 1,0,1 "${S[@]}"
br_case; expect_fail "--scale with text after it" 2 "--scale must be three positive" render $M --scale 1,1,1x "${S[@]}"
br_case; expect_fail "--scale against the view file's axis3DScales" 2 "--scale 1,1,3 differs from the axis3DScales of the view file" render $M --scale 1,1,3 --view "$IN/view_scaled.json" "${S[@]}"
br_case; expect_ok "--scale equal to the view file's axis3DScales" render $M --scale 1,1,2 --view "$IN/view_scaled.json" "${S[@]}" && br_pass "--scale equal to the view file's axis3DScales"
br_case; expect_fail "--memory-check maybe" 2 "--memory-check must be one of on, off, not 'maybe'" render $M --memory-check maybe "${S[@]}"
br_case
if expect_ok "--memory-check off" render $M --memory-check off "${S[@]}"; then
  if [[ -s out.png ]]; then br_pass "--memory-check off renders"; else
    br_fail "--memory-check off renders" "no out.png"
  fi
fi

# ------------------------------------------------------------------ colour-map files (exit 1)
br_case; expect_fail "missing colormap file" 1 "colour map file \".*nope.json\" cannot be read" render $M --colormap "$IN/nope.json" "${S[@]}"
br_case; expect_fail "malformed colormap JSON" 1 "cmap_cut.json\" is not valid JSON" render $M --colormap "$IN/cmap_cut.json" "${S[@]}"
br_case; expect_fail "colormap JSON without RGBPoints" 1 "RGBPoints" render $M --colormap "$IN/cmap_no_points.json" "${S[@]}"
br_case; expect_fail "colormap JSON with 3 numbers" 1 "multiple of 4" render $M --colormap "$IN/cmap_three.json" "${S[@]}"
br_case; expect_fail "colormap JSON with no map" 1 "0 colour maps" render $M --colormap "$IN/cmap_none.json" "${S[@]}"
br_case; expect_fail "colormap JSON decreasing" 1 "decrease" render $M --colormap "$IN/cmap_decreasing.json" "${S[@]}"
br_case; expect_fail "colormap JSON colour outside 0..1" 1 "outside 0..1" render $M --colormap "$IN/cmap_colour.json" "${S[@]}"
br_case; expect_fail "colormap JSON number past double (1e400)" 1 "cmap_overflow.json" render $M --colormap "$IN/cmap_overflow.json" "${S[@]}"
br_case; expect_fail "colormap file that is a folder" 1 "cmap_folder.json.*(folder|directory)" render $M --colormap "$IN/cmap_folder.json" "${S[@]}"
br_case; BR_TIMEOUT=5 expect_fail "colormap file that is a FIFO" 1 "cmap_fifo.json" render $M --colormap "$IN/cmap_fifo.json" "${S[@]}"

# --help is not an error: exit 0, the usage on stdout.
br_case
if expect_ok "render --help" render --help; then
  if grep -q -- '--colormap' "$BR_OUT"; then br_pass "render --help lists the options"; else
    br_fail "render --help lists the options" "no --colormap in its output"
  fi
fi

# ------------------------------------------------------------------ the stats say what ran
# --threads beyond the cores: every asked thread runs (oneTBB's implicit arena ran only as many
# as there are cores while the stats said what was asked), the stats say so, nothing on stderr.
br_case
cores=$(nproc)
want=$((cores + 2))
if expect_ok "--threads $want (cores + 2)" bench $M --size 32x24 --frames 2 --threads $want --stats s.json -q; then
  got=$("$BR_PY" -c "import json; s = json.load(open('s.json')); print(s['threads_per_rank'], s['bricks'], s['bricks_per_rank'])")
  if [[ $got == "$want 1 1" ]]; then br_pass "stats say $want threads per rank, 1 brick"; else
    BR_LAST_CMD="" br_fail "stats say $want threads per rank, 1 brick" "threads_per_rank, bricks, bricks_per_rank: $got"
  fi
fi

# -q silences the read's progress line, which shows on a terminal once a read takes a second:
# a pseudo-terminal from script(1), and a volume that takes seconds to generate on one thread.
br_case
PROGRESS=(render builtin:noise:320 --threads 1 --size 16x16 --out n.png)
script -qec "$(printf '%q ' "$BR" "${PROGRESS[@]}")" /dev/null >loud.txt 2>&1
script -qec "$(printf '%q ' "$BR" "${PROGRESS[@]}" -q)" /dev/null >quiet.txt 2>&1
if ! grep -q "reading builtin:noise" loud.txt; then
  BR_LAST_CMD="" br_fail "a slow read shows a progress line on a terminal" "no progress line: $(head -c 300 loud.txt)"
elif [[ -s quiet.txt ]]; then
  BR_LAST_CMD="" br_fail "-q silences the progress line" "it printed: $(head -c 300 quiet.txt | tr '\r' '\n' | head -3)"
else
  br_pass "-q silences the progress line (shown without -q)"
fi

br_finish

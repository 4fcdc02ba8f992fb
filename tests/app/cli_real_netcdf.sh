# The Levitus ocean climatology (Debian's ferret-datasets) rendered as a new user would: lon/lat
# in degrees, depth in metres. With the --scale that `info` suggests, the default view must frame
# the ocean (over 10% of the image), where without it the ocean is a sliver.
# Usage: bash cli_real_netcdf.sh BRICKRAY DATA_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
br_init "$@"
L="$DATA/levitus_climatology.cdf"
S=(--size 500x300 --out out.png)

# coverage FILE MIN MAX: the fraction of pixels that differ from the black background must lie
# in [MIN, MAX] (the PNG is decoded by lib.sh's checker).
coverage() {
  "$BR_PY" - "$T/pngcheck.py" "$@" <<'PY'
import sys
tool, path, lo, hi = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
exec(open(tool).read().rsplit('sys.exit(main())', 1)[0])
w, h, bpp, rows = decode(path)
hit = sum(1 for line in rows for x in range(w) if max(line[x * bpp:x * bpp + 3]) > 2)
frac = hit / (w * h)
if not lo <= frac <= hi:
    print('%s: %.2f%% of the pixels are not background, expected %.0f%% to %.0f%%'
          % (path, 100 * frac, 100 * lo, 100 * hi))
    sys.exit(1)
PY
}

br_case
if expect_ok "info levitus_climatology.cdf" info "$L"; then
  for want in "dims: 360x180x1001" "domain: 20.5 -89.5 -5000 to 379.5 89.5 0" \
    'note: .ZAXLEVITR. has positive = "down"' "resampled to 1001 uniform points at 5 METERS, each level on a lattice point" \
    "suggested scale: --scale 1,1,0.02 "; do
    if grep -q -- "$want" "$BR_OUT"; then br_pass "info says '$want'"; else
      br_fail "info says '$want'" "$(head -c 600 "$BR_OUT")"
    fi
  done
fi

# Rendering prints the notes on stderr (so expect_ok, which wants an empty stderr, gets -q).
br_case
if expect_ok "levitus renders with --scale 1,1,0.02" render "$L" --scale 1,1,0.02 -q "${S[@]}"; then
  if why=$(coverage out.png 0.10 1.0); then br_pass "levitus with --scale covers over 10% of the image"; else
    br_fail "levitus with --scale covers over 10% of the image" "$why"
  fi
fi
br_case
if expect_ok "levitus renders without a scale" render "$L" -q "${S[@]}"; then
  if why=$(coverage out.png 0.0 0.05); then br_pass "levitus without a scale is a sliver (under 5%)"; else
    br_fail "levitus without a scale is a sliver (under 5%)" "$why"
  fi
fi
br_case
br_exec render "$L" --scale 1,1,0.02 "${S[@]}"
if [[ $BR_RC -eq 0 ]] && grep -q "^brickray: note: 'ZAXLEVITR': non-uniform axis\|^brickray: note: 'ZAXLEVITR' has positive" "$BR_ERR"; then
  br_pass "render notes the resampled depth axis on stderr"
else
  br_fail "render notes the resampled depth axis on stderr" "exit $BR_RC, stderr: $(head -c 300 "$BR_ERR")"
fi

br_finish

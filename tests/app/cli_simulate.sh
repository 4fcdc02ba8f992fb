# brickray simulate: bad arguments and bad network files refused in one line (exit 2 for an
# option, 1 for a file), the shipped network models accepted, JSON whose totals add up, and a
# 32,768-rank direct-send (the largest schedule: ~3.4e7 transfers) that completes.
# Usage: bash cli_simulate.sh BRICKRAY DATA_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
br_init "$@"
NETS=$(readlink -f "$(dirname "${BASH_SOURCE[0]}")/../../bench/networks")

S=(simulate --ranks 8 --image 64x48)
br_case
expect_fail "unknown compositor" 2 "no compositor 'fastest'" "${S[@]}" --compositor fastest
expect_fail "auto has no schedule" 2 "no compositor 'auto'" "${S[@]}" --compositor auto
expect_fail "zero ranks" 2 "--ranks must be from 1" simulate --ranks 0 --compositor tree
expect_fail "negative ranks" 2 "--ranks must be from 1" simulate --ranks -3 --compositor tree
expect_fail "no ranks" 2 "ranks is required" simulate --compositor tree
expect_fail "bad image" 2 "--image must be WIDTHxHEIGHT" "${S[@]/64x48/64by48}" --compositor tree
expect_fail "empty image" 2 "--image must be WIDTHxHEIGHT" simulate --ranks 2 --image 0x5 --compositor tree
expect_fail "active above 1" 2 "--active must be a fraction" "${S[@]}" --compositor tree --active 1.5

printf '{"topology": "fat-tree", "alpha_s": 1e-6' >"$IN/truncated.json"
printf '{"topology": "fat-tree", "alpha_s": 1e-6, "bytes_per_s": 1e9, "seconds_per_pixel": 0}' >"$IN/no_tree.json"
printf '{"topology": "dragonfly", "alpha_s": 1e-6, "bytes_per_s": 1e9}' >"$IN/no_gamma.json"
printf '{"topology": "fat-tree", "alpha_s": "fast", "bytes_per_s": 1e9, "seconds_per_pixel": 0}' >"$IN/word.json"
printf '[1, 2]' >"$IN/list.json"
expect_fail "network not JSON" 1 'truncated.json" is not valid JSON' "${S[@]}" --compositor tree --network "$IN/truncated.json"
expect_fail "network lacks fat_tree" 1 'lacks the key "fat_tree"' "${S[@]}" --compositor tree --network "$IN/no_tree.json"
expect_fail "network lacks gamma" 1 'lacks the key "seconds_per_pixel"' "${S[@]}" --compositor tree --network "$IN/no_gamma.json"
expect_fail "network word for a number" 1 '"alpha_s" .* not a non-negative number' "${S[@]}" --compositor tree --network "$IN/word.json"
expect_fail "network a list" 1 'not a JSON object' "${S[@]}" --compositor tree --network "$IN/list.json"
expect_fail "network missing" 1 'cannot open the network model' "${S[@]}" --compositor tree --network "$IN/nothing.json"

# Every shipped model and the built-in one, every compositor: a table ending in the total.
for net in local "$NETS/local.json" "$NETS/stampede2.json" "$NETS/theta.json"; do
  for c in direct-send binary-swap radix-k tree reduce; do
    br_case
    if expect_ok "$c on $(basename "$net")" simulate --ranks 64 --compositor "$c" --network "$net"; then
      grep -q '^total ' "$BR_OUT" && br_pass "$c on $(basename "$net") prints a total" ||
        br_fail "$c on $(basename "$net") prints a total" "no total row"
    fi
  done
done

# The built-in model "local" is bench/networks/local.json (the README says so): the same times.
br_case
if expect_ok "local built in" simulate --ranks 4 --compositor binary-swap --active 0.4 --json &&
  cp "$BR_OUT" "$T/builtin.json" &&
  expect_ok "local.json" simulate --ranks 4 --compositor binary-swap --active 0.4 --json --network "$NETS/local.json"; then
  why=$("$BR_PY" -c 'import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
if a["seconds"] != b["seconds"] or [r["seconds"] for r in a["rounds"]] != [r["seconds"] for r in b["rounds"]]:
    print("built-in %r s, local.json %r s" % (a["seconds"], b["seconds"]))' "$T/builtin.json" "$BR_OUT")
  [[ -z $why ]] && br_pass "the built-in local model equals bench/networks/local.json" ||
    br_fail "the built-in local model equals bench/networks/local.json" "$why"
fi

# --json: the totals are the sums over the rounds: a fold of the 4 excess ranks, 3 swaps of 8, the
# gather of 7.
br_case
if expect_ok "json output" simulate --ranks 12 --compositor binary-swap --json --network "$NETS/stampede2.json"; then
  why=$("$BR_PY" - "$BR_OUT" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
r = j["rounds"]
if [x["round"] for x in r] != ["0", "1", "2", "3", "gather"]: print("rounds", [x["round"] for x in r])
elif abs(sum(x["bytes"] for x in r) - j["bytes"]) > 0.5: print("bytes do not add up")
elif abs(sum(x["seconds"] for x in r) - j["seconds"]) > 1e-12: print("seconds do not add up")
elif sum(x["messages"] for x in r) != j["messages"] or j["messages"] != 4 + 3 * 8 + 7: print("messages", j["messages"])
PY
)
  [[ -z $why ]] && br_pass "json totals add up" || BR_LAST_CMD="" br_fail "json totals add up" "$why"
fi

# The paper's scale: 32,768 ranks (one a node) on the Stampede2 model; time is not asserted.
br_case
BR_TIMEOUT=600 expect_ok "32768 ranks direct-send" simulate --ranks 32768 --compositor direct-send --network "$NETS/stampede2.json" &&
  br_pass "32768 ranks direct-send completes"
br_case
BR_TIMEOUT=600 expect_ok "32768 ranks binary-swap" simulate --ranks 32768 --image 2048x2048 --compositor binary-swap --network "$NETS/theta.json" &&
  br_pass "32768 ranks binary-swap completes"
br_finish

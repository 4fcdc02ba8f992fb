#!/bin/bash
# The simulated compositing time (ms) of every compositor against the rank count, one rank a
# node, as a Markdown table (docs/perf.md). Usage:
#   bash bench/simulate_table.sh BRICKRAY NETWORK.json [WxH] [ACTIVE] [P...]
set -euo pipefail
br=$1 net=$2 image=${3:-1024x933} active=${4:-1}
shift $(($# < 4 ? $# : 4))
ranks=("$@")
[[ ${#ranks[@]} -gt 0 ]] || ranks=(2 4 8 16 28 32 64 128 256 1024 4096 32768)
compositors=(direct-send binary-swap radix-k tree reduce)
echo "| P | ${compositors[*]} |" | sed 's/ \([a-z]\)/ | \1/g; s/^| P | |/| P |/'
echo "|---:|$(printf -- '---:|%.0s' "${compositors[@]}")"
for P in "${ranks[@]}"; do
  row="| $P |"
  for c in "${compositors[@]}"; do
    ms=$("$br" simulate --ranks "$P" --image "$image" --active "$active" --compositor "$c" \
      --network "$net" --json | python3 -c 'import json, sys; print("%.2f" % (1e3 * json.load(sys.stdin)["seconds"]))')
    row+=" $ms |"
  done
  echo "$row"
done

#!/usr/bin/env bash
# The interaction benchmark of brickray serve in headless Chromium (bench/serve_bench.mjs), with the
# viewer tests' node_modules from the build tree (ctest -R viewer.npm makes them).
# Usage: bench/serve_bench.sh BUILD_DIR [INPUT] [WxH] [SECONDS] [P...]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:?usage: serve_bench.sh BUILD_DIR [INPUT] [WxH] [SECONDS] [P...]}" && pwd)
shift
bash "$here/../tests/viewer/npm_ci.sh" "$here/../tests/viewer" "$build/viewer-node" >/dev/null
export BRICKRAY_NODE_MODULES=$build/viewer-node/node_modules
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores" >&2
exec node --experimental-detect-module "$here/serve_bench.mjs" "$build/brickray" "$@"

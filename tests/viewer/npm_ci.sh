# The viewer tests' Node packages (puppeteer-core, pinned by package-lock.json) installed with
# `npm ci` into DIR in the build tree, never the source tree; skipped when DIR already holds this
# very lock file's install. Usage: bash npm_ci.sh SOURCE_DIR DIR
set -euo pipefail
src=$1 dir=$2
mkdir -p "$dir"
if [ -d "$dir/node_modules/puppeteer-core" ] && cmp -s "$src/package-lock.json" "$dir/installed-lock.json"; then
  echo "viewer tests' node_modules are current ($dir)"
  exit 0
fi
command -v npm >/dev/null || { echo "npm is missing: scripts/deps --test installs it" >&2; exit 1; }
cp "$src/package.json" "$src/package-lock.json" "$dir/"
(cd "$dir" && npm ci --no-audit --no-fund --ignore-scripts)
cp "$src/package-lock.json" "$dir/installed-lock.json"

# The checks of lib.sh must themselves be able to fail: this runs its self-test (a PNG checker
# that tells content from background, an expect_fail that catches each kind of bad refusal).
# Usage: bash cli_harness.sh BRICKRAY DATA_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
br_selftest "$@"

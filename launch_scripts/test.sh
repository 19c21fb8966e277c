#!/usr/bin/env bash
# The project's test command (README): every unit, property, integration and cross-process test.
# Arguments go to `cargo test`; the exit status is cargo's.
#
# Tests on the real road networks skip (they pass) when the data folder is absent, unless
# TDROUTE_REQUIRE_DATA=1 (as .ci/run sets). Cargo hides the SKIP lines of passing tests, so each
# skip is also logged to a file (TDROUTE_SKIP_LOG, common/src/data.rs) and the last line here
# says how many tests skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
skips="$(mktemp "${TMPDIR:-/tmp}/tdroute-skips.XXXXXX")"
trap 'rm -f "$skips"' EXIT
export TDROUTE_SKIP_LOG="$skips"
# The view's browser test drives Debian's chromium: install it when we can (root with apt, as on
# the project's machines); otherwise that one test says it skipped (CI makes that a failure).
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    ./launch_scripts/install_browser.sh || echo "test.sh: chromium could not be installed; the browser test will skip"
fi
status=0
cargo test --workspace --locked "$@" || status=$?
# Where data::data_dir looks: $TDROUTE_DATA_DIR, else shared/data beside the checkout.
data_dir="${TDROUTE_DATA_DIR:-$(cd .. && pwd)/shared/data}"
tests=$(cut -f1 "$skips" | sort -u | wc -l)
files=$(cut -f2 "$skips" | sort -u | wc -l)
if [ "$tests" -eq 0 ]; then
    echo "test.sh: no test skipped for want of data"
else
    [ "$tests" -eq 1 ] && what="1 test" || what="$tests tests"
    echo "test.sh: $what skipped for want of data in $data_dir ($files missing files; set TDROUTE_REQUIRE_DATA=1 to make that a failure)"
fi
exit "$status"

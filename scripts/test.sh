#!/usr/bin/env bash
# The test command from the README: every test with the default (gui) features (the examples
# and benches are not linked and run here: `.ci/run`'s clippy --all-targets compiles them), then
# the CLI tests on the core alone (--no-default-features): the binary is the one place where the
# code differs without `gui` (the library's unit tests and the other integration tests run the
# same core code, already run above; `.ci/run` lints them without `gui` too). The dev-dependencies
# carry the GUI stack with the same features as `gui`, so the second build reuses every compiled
# dependency and builds only ballboy again. Ends with one summary line "tests: N passed, M failed".
set -euo pipefail
cd "$(dirname "$0")/.."
log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
cargo test --lib --bins --tests 2>&1 | tee -a "$log" || status=1
cargo test --no-default-features --test cli 2>&1 | tee -a "$log" || status=1
passed=$(grep -Eo 'test result: [a-zA-Z]+\. [0-9]+ passed' "$log" | awk '{s+=$4} END {print s+0}')
failed=$(grep -Eo '[0-9]+ failed' "$log" | awk '{s+=$1} END {print s+0}')
echo "tests: ${passed} passed, ${failed} failed"
exit $status

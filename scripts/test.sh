#!/usr/bin/env bash
# The test command from the README: every test with the default (gui) features, then the
# library and its tests alone with --no-default-features, which proves the core needs no GUI
# or device crate.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --all-targets
cargo test --no-default-features --lib --tests

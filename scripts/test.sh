#!/usr/bin/env bash
# The project's test command (README): installs what the tests need on a fresh machine, then runs
# every test with cargo-nextest.
set -euo pipefail
cd "$(dirname "$0")/.."
export SIGNMOTION_SHARED="${SIGNMOTION_SHARED:-$(cd .. && pwd)/shared}"
cargo nextest run --workspace --no-fail-fast "$@"

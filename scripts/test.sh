#!/usr/bin/env bash
# The project's test command (README): installs what the tests need on a fresh machine, then runs
# every Rust test with cargo-nextest, the web page's end-to-end test in headless Chromium and the
# schema fuzzer (Schemathesis) against the real server.
set -euo pipefail
cd "$(dirname "$0")/.."
export SIGNMOTION_SHARED="${SIGNMOTION_SHARED:-$(cd .. && pwd)/shared}"
[ -d "$SIGNMOTION_SHARED" ] || echo "notice: shared data not found at $SIGNMOTION_SHARED; tests that need it are skipped"
# cargo-nextest runs the Rust tests; a machine without it gets it from crates.io (a few minutes).
# SIGNMOTION_NO_INSTALL=1 stops instead, saying what to install (the test test_script checks both).
if ! cargo nextest --version >/dev/null 2>&1; then
  if [ -n "${SIGNMOTION_NO_INSTALL:-}" ]; then
    echo "test.sh: cargo-nextest is missing; install it with: cargo install --locked cargo-nextest" >&2
    exit 2
  fi
  echo "test.sh: installing cargo-nextest (cargo install --locked cargo-nextest)"
  cargo install --locked cargo-nextest
fi
# The README's calls (the test readme_calls runs them) use curl and jq; that test is skipped, with
# a notice, where they are missing.
if ! command -v curl >/dev/null || ! command -v jq >/dev/null; then
  echo "test.sh: installing curl and jq"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq curl jq >/dev/null
fi
status=0
cargo nextest run --workspace --no-fail-fast "$@" || status=$?
# The e2e test reuses the test-profile binary nextest just built (the integration tests run it as
# CARGO_BIN_EXE_signmotion): a separate `cargo build --bin` would resolve features differently and
# rebuild a dozen dependencies for minutes.
bin="${CARGO_TARGET_DIR:-target}/debug/signmotion"
if [ -z "${SIGNMOTION_BIN:-}" ] && [ -x "$bin" ]; then
  export SIGNMOTION_BIN=$PWD/$bin
  case "$bin" in /*) SIGNMOTION_BIN=$bin ;; esac
fi
bash scripts/e2e.sh || status=$?
# The schema fuzzer (Schemathesis, every check) against the same binary: a summary in the log.
bash scripts/schemathesis.sh || status=$?
exit $status

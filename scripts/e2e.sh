#!/usr/bin/env bash
# End-to-end test of the web page: builds and starts the REAL server on a random port with a temporary
# data folder, drives the page in Debian's headless Chromium (playwright-core, node's test runner),
# then stops the server. Screenshots: tests/e2e/screenshots/.
#
#   bash scripts/e2e.sh
#
# Environment: SIGNMOTION_SHARED (shared data; default ../shared), CARGO_TARGET_DIR (default target),
# SIGNMOTION_BIN (a built server binary: no build), SIGNMOTION_E2E_JOB_TIMEOUT_MS (per job; default 240000).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD

if [ ! -x /usr/bin/chromium ]; then
  echo "e2e: installing Debian's chromium"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq chromium fonts-dejavu-core >/dev/null
fi
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "e2e: installing node and npm"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq nodejs npm >/dev/null
fi
(cd tests/e2e && npm ci --no-audit --no-fund --loglevel=error)

# The test profile (opt-level 2) keeps the retargeting jobs quick. SIGNMOTION_BIN skips the build.
if [ -n "${SIGNMOTION_BIN:-}" ]; then
  BIN=$SIGNMOTION_BIN
else
  TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
  cargo build --bin signmotion --profile test
  BIN=$TARGET/debug/signmotion
fi

free_port() {
  node -e 'const s=require("net").createServer().listen(0,"127.0.0.1",()=>{console.log(s.address().port);s.close()})'
}
# stop PID: SIGTERM, up to 5 s to exit, then SIGKILL.
stop() {
  if [ -n "$1" ] && kill -0 "$1" 2>/dev/null; then
    kill -TERM "$1" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$1" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$1" 2>/dev/null || true
  fi
}
# wait_ready NAME URL PID LOG: until URL/readyz answers, at most 30 s; the log if it never does.
wait_ready() {
  for i in $(seq 300); do
    if node -e 'fetch(process.argv[1]).then((r) => process.exit(r.ok ? 0 : 1), () => process.exit(1))' "$2/readyz"; then return 0; fi
    if ! kill -0 "$3" 2>/dev/null; then
      echo "e2e: the $1 exited before it was ready:"; cat "$4"; exit 1
    fi
    sleep 0.1
  done
  echo "e2e: the $1 was not ready after 30 s:"; cat "$4"; exit 1
}

PORT=$(free_port)
DATA=$(mktemp -d -t signmotion-e2e-XXXXXX)
LOG=$DATA.server.log
# A second server with an API key, for the page's keyed writes (keyed.test.mjs).
KEYED_PORT=$(free_port)
KEYED_DATA=$(mktemp -d -t signmotion-e2e-keyed-XXXXXX)
KEYED_LOG=$KEYED_DATA.server.log
KEY="e2e-$(od -An -N8 -tx1 /dev/urandom | tr -d ' \n')"
SERVER_PID=
KEYED_PID=
cleanup() {
  stop "$KEYED_PID"
  stop "$SERVER_PID"
  rm -rf "$DATA" "$LOG" "$KEYED_DATA" "$KEYED_LOG"
}
trap cleanup EXIT

# The page the binary was built with (static/ is built into it), as a user gets it.
"$BIN" serve --addr "127.0.0.1:$PORT" --data "$DATA" >"$LOG" 2>&1 &
SERVER_PID=$!
"$BIN" serve --addr "127.0.0.1:$KEYED_PORT" --data "$KEYED_DATA" --api-key "$KEY" >"$KEYED_LOG" 2>&1 &
KEYED_PID=$!
URL="http://127.0.0.1:$PORT"
KEYED_URL="http://127.0.0.1:$KEYED_PORT"
wait_ready server "$URL" "$SERVER_PID" "$LOG"
wait_ready "keyed server" "$KEYED_URL" "$KEYED_PID" "$KEYED_LOG"
echo "e2e: server $URL (data $DATA), keyed server $KEYED_URL"
if ! node -e 'fetch(process.argv[1]).then(async (r) => process.exit(r.ok && (await r.text()).includes("signmotion") ? 0 : 1), () => process.exit(1))' "$URL/"; then
  echo "e2e: the server does not serve the page (built into the binary from static/) at $URL/"; exit 1
fi

status=0
(cd tests/e2e && SIGNMOTION_URL=$URL SIGNMOTION_KEYED_URL=$KEYED_URL SIGNMOTION_KEY=$KEY node --test --test-reporter=spec --test-concurrency=1 series.test.mjs kinematics.test.mjs pose.test.mjs page.test.mjs phone.test.mjs progress.test.mjs keyed.test.mjs) || status=$?
if [ "$status" != 0 ]; then echo "e2e: server log (last 60 lines):"; tail -60 "$LOG"; fi
echo "e2e: screenshots in tests/e2e/screenshots/"
exit "$status"

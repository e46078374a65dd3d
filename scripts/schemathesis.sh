#!/usr/bin/env bash
# Schema fuzzing of the REAL server against its own description: starts the built binary on a free
# port with a fresh data folder and an API key (so that writes are exercised too), runs Schemathesis
# (PyPI, pinned) on the served /openapi.yaml with every check and a bounded number of examples per
# operation, prints a summary (operations, test cases, failures) and exits non-zero on any failure.
#
#   bash scripts/schemathesis.sh
#
# Environment: SIGNMOTION_BIN (a built server binary: no build; scripts/test.sh sets it to the
# test-profile binary nextest built), CARGO_TARGET_DIR (default target; the venv and the report live
# under it), SIGNMOTION_SCHEMATHESIS_EXAMPLES (per operation; default 25), SIGNMOTION_SCHEMATHESIS_SEED
# (default 1390969830, so that CI replays the same cases; `random` for a new one, printed, so that a failure can be replayed with it),
# SIGNMOTION_SCHEMATHESIS_SPEC (default: what the server serves at /openapi.yaml).
#
# Jobs that a generated body queues run on one worker with a 10 s budget (--job-timeout): every
# option has a bound, but their product (5000 points x 100 rounds x 20 passes x 10000 iterations)
# is bounded only by the job timeout, and the fuzzer must not spend the run's time on them.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
VERSION=4.32.5
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
case "$TARGET" in /*) ;; *) TARGET=$ROOT/$TARGET ;; esac
VENV=$TARGET/schemathesis-venv
EXAMPLES=${SIGNMOTION_SCHEMATHESIS_EXAMPLES:-25}
# A fixed seed by default, so that CI replays the same cases (a new one, e.g. `random`, explores).
SEED=${SIGNMOTION_SCHEMATHESIS_SEED:-1390969830}
[ "$SEED" = random ] && SEED=$(python3 -c 'import random; print(random.randrange(1, 2**31))')
REPORT=$TARGET/schemathesis-report
started=$(date +%s)

if ! "$VENV/bin/schemathesis" --version 2>/dev/null | grep -qF "$VERSION"; then
  echo "schemathesis: installing schemathesis $VERSION into $VENV"
  rm -rf "$VENV"
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install --quiet --disable-pip-version-check "schemathesis==$VERSION"
fi

if [ -n "${SIGNMOTION_BIN:-}" ]; then
  BIN=$SIGNMOTION_BIN
else
  cargo build --bin signmotion --profile test
  BIN=$TARGET/debug/signmotion
fi

PORT=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')
DATA=$(mktemp -d -t signmotion-schemathesis-XXXXXX)
LOG=$DATA.server.log
KEY=st-$(python3 -c 'import secrets; print(secrets.token_hex(16))')
SERVER_PID=
cleanup() {
  if [ -n "$SERVER_PID" ] && kill -0 "$SERVER_PID" 2>/dev/null; then
    kill -TERM "$SERVER_PID" 2>/dev/null || true
    for _ in $(seq 100); do kill -0 "$SERVER_PID" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$SERVER_PID" 2>/dev/null || true
  fi
  rm -rf "$DATA" "$LOG" "$DATA.openapi.yaml"
}
trap cleanup EXIT

"$BIN" serve --addr "127.0.0.1:$PORT" --data "$DATA" --api-key "$KEY" --workers 1 --job-timeout 10 \
  >"$LOG" 2>&1 &
SERVER_PID=$!
URL="http://127.0.0.1:$PORT"
for i in $(seq 300); do
  if curl -fs -o /dev/null "$URL/readyz"; then break; fi
  if ! kill -0 "$SERVER_PID" 2>/dev/null; then
    echo "schemathesis: the server exited before it was ready:"; cat "$LOG"; exit 1
  fi
  sleep 0.1
  if [ "$i" = 300 ]; then echo "schemathesis: the server was not ready after 30 s:"; cat "$LOG"; exit 1; fi
done
# The robot is built, and its display meshes simplified, on first use (seconds on a busy machine):
# built here, so that the response-time check measures requests, not that one-off build.
for path in /v1/robots /v1/robots/yumi-inspire /v1/robots/yumi-inspire/meshes; do
  curl -fs -o /dev/null --max-time 300 "$URL$path" || { echo "schemathesis: GET $path failed"; exit 1; }
done
echo "schemathesis: server $URL (data $DATA), $EXAMPLES examples per operation, seed $SEED"

rm -rf "$REPORT"
status=0
# One worker: with two, Python 3.11.7's ast.parse (which Hypothesis calls to describe a strategy)
# fails now and then in two threads at once ("AST constructor recursion depth mismatch",
# CPython gh-106905), a runtime error of the fuzzer, not a finding.
# The spec the server serves, as a file: given its own URL, Schemathesis leaves out the operation
# that serves it (GET /openapi.yaml), which is tested too this way. SIGNMOTION_SCHEMATHESIS_SPEC=
# openapi.yaml tries an edited spec without rebuilding the server (it serves the one it was built with).
SPEC=${SIGNMOTION_SCHEMATHESIS_SPEC:-}
if [ -z "$SPEC" ]; then
  SPEC=$DATA.openapi.yaml
  curl -fs -o "$SPEC" "$URL/openapi.yaml" || { echo "schemathesis: GET /openapi.yaml failed"; exit 1; }
fi
SCHEMATHESIS_HOOKS=$ROOT/scripts/schemathesis_hooks.py "$VENV/bin/schemathesis" --config-file "$ROOT/scripts/schemathesis.toml" run "$SPEC" \
  --url "$URL" \
  --checks all --exclude-checks use_after_free \
  --max-examples "$EXAMPLES" \
  --seed "$SEED" \
  --workers 1 \
  --request-timeout 30 \
  --generation-database none \
  --header "Authorization: Bearer $KEY" \
  --report junit,ndjson --report-dir "$REPORT" --report-junit-path "$REPORT/junit.xml" \
  --no-color >"$REPORT.log" 2>&1 || status=$?

# The full output and the reports stay under the target folder; the log gets a summary: one line
# (operations, test cases, failures), then Schemathesis's own summary.
python3 - "$REPORT/junit.xml" "$REPORT.log" "$status" "$SEED" "$EXAMPLES" <<'PY' || true
import re, sys, xml.etree.ElementTree as ET
junit, log, status, seed, examples = sys.argv[1:6]
text = open(log, encoding="utf-8", errors="replace").read()
tested = re.search(r"Tested: (\d+)", text)
cases = re.search(r"(\d+) generated", text)
failed = []
try:
    for c in ET.parse(junit).getroot().iter("testcase"):
        if c.find("failure") is not None or c.find("error") is not None:
            failed.append(c.get("name"))
except Exception as e:  # no report: Schemathesis did not get far
    failed.append(f"(no JUnit report: {e})")
print(
    f"schemathesis: {tested.group(1) if tested else '?'} operations, "
    f"{cases.group(1) if cases else '?'} test cases (--max-examples {examples}), "
    f"{len(failed)} failed, seed {seed}, exit {status}"
)
for name in failed:
    print(f"schemathesis:   failed: {name}")
PY
sed -n '/ SUMMARY /,$p' "$REPORT.log" | grep -v '^\s*$' | sed 's/^/schemathesis: /'
if [ "$status" != 0 ]; then
  echo "schemathesis: failures (full output: $REPORT.log):"
  sed -n '/FAILURES/,/SUMMARY/p' "$REPORT.log" | head -300
  echo "schemathesis: server log (last 30 lines):"; tail -30 "$LOG"
fi
echo "schemathesis: $(( $(date +%s) - started )) s"
exit "$status"

#!/usr/bin/env bash
# Load benchmark of the service (issue 5). Not a test: it measures and prints, it asserts nothing
# about speed. For 1 and 2 workers (`serve --workers N`) it starts the release server on a fresh
# temporary data folder and
#   A. throughput: submits JOBS retarget jobs of one dictionary sign at once and times them until the
#      last one has succeeded -> jobs per second;
#   B. latency under load: submits enough jobs to keep every worker busy for the whole run (sized from
#      A's rate), waits until all workers are running one, then runs wrk against GET /v1/signs for
#      DURATION seconds -> p50 / p99 latency; it checks that the workers were still all busy at the
#      end, then cancels the jobs left and stops the server with SIGTERM.
# Prints a table and the 2-vs-1-worker speed-up. Targets from the issue: p99 < 10 ms with the
# workers saturated, 2 workers >= 1.8x the throughput of 1.
#
# Usage: scripts/load-bench.sh
# Environment: JOBS (phase A jobs per run, default 200), DURATION (wrk seconds, default 10),
# CONNECTIONS (wrk connections, default 4), DELAY_MS (pause of each wrk connection between its
# requests, default 10: a paced load of at most CONNECTIONS * 1000 / DELAY_MS requests per second, so
# the load generator does not itself take the CPU from the workers; 0 = back-to-back, saturating), SIGN (default "more"), WORKERS_LIST (default "1 2"),
# PORT (default 18181), SIGNMOTION_BIN (use this binary instead of building the release one),
# JOB_TIMEOUT (s per phase, default 900).
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
JOBS=${JOBS:-200}
DURATION=${DURATION:-10}
CONNECTIONS=${CONNECTIONS:-4}
DELAY_MS=${DELAY_MS:-10}
SIGN=${SIGN:-more}
WORKERS_LIST=${WORKERS_LIST:-1 2}
PORT=${PORT:-18181}
JOB_TIMEOUT=${JOB_TIMEOUT:-900}
URL=http://127.0.0.1:$PORT
WORK=$(mktemp -d /tmp/signmotion-bench.XXXXXX)
SERVER_PID=

log() { printf '[load-bench] %s\n' "$*" >&2; }
fail() { log "FAIL: $*"; exit 1; }
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }

stop_server() {
  if [ -n "$SERVER_PID" ]; then
    kill -TERM "$SERVER_PID" 2>/dev/null || true
    wait "$SERVER_PID" 2>/dev/null || true
    SERVER_PID=
  fi
}
cleanup() {
  local rc=$?
  stop_server
  if [ "$rc" -ne 0 ] && [ -f "$WORK/server.log" ]; then
    log "server log (last 30 lines):"; tail -30 "$WORK/server.log" | sed 's/^/    /' >&2
  fi
  rm -rf "$WORK"
  exit "$rc"
}
trap cleanup EXIT

# ------------------------------------------------------------------------------ tools and binary
need=()
command -v wrk >/dev/null || need+=(wrk)
command -v curl >/dev/null || need+=(curl)
command -v python3 >/dev/null || need+=(python3)
if [ "${#need[@]}" -gt 0 ]; then
  [ "$(id -u)" = 0 ] || fail "need root to apt-get install ${need[*]}"
  log "installing ${need[*]}"
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null
fi
if [ -n "${SIGNMOTION_BIN:-}" ]; then
  BIN=$SIGNMOTION_BIN
else
  log "cargo build --release --bin signmotion"
  (cd "$ROOT" && cargo build --release --locked --bin signmotion) >&2
  BIN=$(cd "$ROOT" && cargo metadata --format-version 1 --no-deps \
    | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')/release/signmotion
fi
[ -x "$BIN" ] || fail "no executable binary at $BIN"
sign_file=$ROOT/assets/signs/$SIGN.json
[ -f "$sign_file" ] || fail "no sign $sign_file"
python3 -c 'import json, sys; json.dump(json.load(open(sys.argv[1]))["demonstration"], open(sys.argv[2], "w"))' \
  "$sign_file" "$WORK/demo.json"

# ------------------------------------------------------------------------------ API helpers
# One Python process drives the jobs (stdlib urllib): starting a process per poll would steal CPU
# from the workers being measured on a small machine.
cat >"$WORK/jobs.py" <<'PY'
import json, sys, time, urllib.request

url, cmd = sys.argv[1], sys.argv[2]

def call(method, path, body=None):
    req = urllib.request.Request(url + path, method=method, data=body,
                                 headers={"Content-Type": "application/json"} if body else {})
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status, r.headers, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.headers, e.read()

def post(path, body):
    code, headers, text = call("POST", path, body)
    if code // 100 != 2 or not headers.get("Location"):
        sys.exit(f"POST {path}: HTTP {code} {text[:400]!r}")
    return headers["Location"].rsplit("/", 1)[-1]

def statuses(ids):
    out = []
    for i in ids:
        code, _, text = call("GET", f"/v1/jobs/{i}")
        out.append(json.loads(text).get("status", "?") if code == 200 else f"http-{code}")
    return out

def count(status):
    """Jobs with this status, from the job list's total: polling the list (one small request), not
    every job, so that on a 2-core machine the poller takes no CPU from the workers being measured."""
    code, _, text = call("GET", f"/v1/jobs?status={status}&limit=1")
    if code != 200:
        sys.exit(f"GET /v1/jobs?status={status}: HTTP {code}")
    return json.loads(text)["total"]

def submit(demo, n):
    body = json.dumps({"demonstration_id": demo}).encode()
    return [post("/v1/jobs", body) for _ in range(n)]

if cmd == "demo":  # demo FILE -> id
    print(post("/v1/demonstrations", open(sys.argv[3], "rb").read()))
elif cmd == "throughput":  # throughput DEMO N TIMEOUT -> "wall_seconds succeeded"
    demo, n, timeout = sys.argv[3], int(sys.argv[4]), float(sys.argv[5])
    t0 = time.monotonic()
    ids = submit(demo, n)
    # The server is fresh, so the list's counts are exactly the jobs just submitted.
    while count("queued") + count("running") > 0:
        if time.monotonic() - t0 > timeout:
            sys.exit(f"{n} jobs not done after {timeout} s")
        time.sleep(0.05)
    wall = time.monotonic() - t0
    st = statuses(ids)
    print(f"{wall:.3f} {st.count('succeeded')}")
elif cmd == "saturate":  # saturate DEMO N WORKERS IDSFILE: submit N, wait until WORKERS run
    demo, n, w, ids_file = sys.argv[3], int(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
    ids = submit(demo, n)
    open(ids_file, "w").write("\n".join(ids))
    t0 = time.monotonic()
    while count("running") < w:
        if time.monotonic() - t0 > 60:
            sys.exit("the workers never all became busy")
        time.sleep(0.1)
elif cmd == "running":  # running -> number of running jobs on the (fresh) server
    print(count("running"))
elif cmd == "cancel":  # cancel IDSFILE
    for i in open(sys.argv[3]).read().split():
        call("DELETE", f"/v1/jobs/{i}")
PY
jobs() { python3 "$WORK/jobs.py" "$URL" "$@"; }

start_server() {
  local workers=$1 data
  data=$(mktemp -d "$WORK/data.XXXX")
  # Phase B queues enough jobs to outlast the wrk run: the queue bound must not refuse them.
  "$BIN" serve --addr "127.0.0.1:$PORT" --data "$data" --workers "$workers" --queue-size 100000 \
    >"$WORK/server.log" 2>&1 &
  SERVER_PID=$!
  for _ in $(seq 1 100); do
    curl -sf -o /dev/null "$URL/readyz" && return 0
    kill -0 "$SERVER_PID" 2>/dev/null || fail "server exited"
    sleep 0.2
  done
  fail "server not ready after 20 s"
}

# wrk's "Latency Distribution" percentile in milliseconds.
wrk_pct() {
  awk -v p="$1%" '$1 == p {
    v = $2; u = v; sub(/[0-9.]+/, "", u); sub(/[a-z]+$/, "", v);
    if (u == "us") v /= 1000; else if (u == "s") v *= 1000; else if (u == "m") v *= 60000;
    printf "%.2f", v }' "$2"
}

# wrk paces each connection with a Lua delay() hook.
pace=
if [ "$DELAY_MS" != 0 ]; then
  pace=$WORK/pace.lua
  printf 'function delay()\n  return %d\nend\n' "$DELAY_MS" >"$pace"
fi

# ------------------------------------------------------------------------------ the runs
ROWS=()
declare -A RATE
for W in $WORKERS_LIST; do
  log "--- $W worker(s); load average $(cut -d' ' -f1-3 /proc/loadavg)"
  start_server "$W"
  demo=$(jobs demo "$WORK/demo.json")

  # A. throughput
  out=$(jobs throughput "$demo" "$JOBS" "$JOB_TIMEOUT") || fail "throughput run failed"
  read -r wall ok <<<"$out"
  [ "$ok" -eq "$JOBS" ] || fail "only $ok of $JOBS jobs succeeded"
  rate=$(awk -v n="$JOBS" -v s="$wall" 'BEGIN { printf "%.3f", n / s }')
  RATE[$W]=$rate
  log "throughput: $JOBS jobs in $wall s = $rate jobs/s"

  # B. GET /v1/signs latency with every worker busy: enough jobs for DURATION + 10 s at rate A.
  need_jobs=$(awk -v r="$rate" -v d="$DURATION" -v w="$W" 'BEGIN { print int(r * (d + 10)) + 2 * w }')
  jobs saturate "$demo" "$need_jobs" "$W" "$WORK/ids" || fail "could not saturate the workers"
  curl -sf -o /dev/null "$URL/v1/signs" || fail "GET /v1/signs failed"
  wrk -t1 -c"$CONNECTIONS" -d"${DURATION}s" --latency ${pace:+-s "$pace"} "$URL/v1/signs" >"$WORK/wrk.txt" 2>&1 \
    || { cat "$WORK/wrk.txt" >&2; fail "wrk failed"; }
  busy_after=$(jobs running)
  p50=$(wrk_pct 50 "$WORK/wrk.txt")
  p99=$(wrk_pct 99 "$WORK/wrk.txt")
  rps=$(awk '/^Requests\/sec:/ { printf "%.0f", $2 }' "$WORK/wrk.txt")
  errors=$(awk '/Non-2xx or 3xx responses:/ || /Socket errors:/' "$WORK/wrk.txt" | paste -sd' ')
  log "GET /v1/signs: p50 $p50 ms, p99 $p99 ms, $rps req/s, busy workers after: $busy_after/$W ${errors:+($errors)}"
  [ "$busy_after" -ge "$W" ] || log "warning: not every worker was busy at the end of the wrk run"
  [ -z "$errors" ] || log "warning: wrk saw errors: $errors"
  ROWS+=("$(printf '| %7s | %4s | %8s | %6s | %14s | %14s | %7s | %11s |' \
    "$W" "$JOBS" "$wall" "$rate" "$p50" "$p99" "$rps" "$busy_after/$W")")

  jobs cancel "$WORK/ids"
  stop_server
done

# ------------------------------------------------------------------------------ report
echo
echo "signmotion load benchmark: sign '$SIGN', $(nproc) CPU(s), load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "GET /v1/signs by wrk: $CONNECTIONS connection(s), ${DURATION} s, $([ "$DELAY_MS" = 0 ] && echo "back-to-back" || echo "$DELAY_MS ms between requests per connection")"
echo "| workers | jobs | wall (s) | jobs/s | signs p50 (ms) | signs p99 (ms) |   req/s | busy at end |"
echo "| ------- | ---- | -------- | ------ | -------------- | -------------- | ------- | ----------- |"
printf '%s\n' "${ROWS[@]}"
if [ -n "${RATE[1]:-}" ] && [ -n "${RATE[2]:-}" ]; then
  echo "speed-up 2 workers vs 1: $(awk -v a="${RATE[1]}" -v b="${RATE[2]}" 'BEGIN { printf "%.2fx", b / a }') (target >= 1.8x); p99 target < 10 ms"
fi

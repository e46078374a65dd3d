#!/usr/bin/env bash
# Load benchmark of the service (issue #16). Not a test: it measures and prints, it asserts nothing
# about speed. It builds the release binary (or takes SIGNMOTION_BIN), and for each run starts
# `signmotion serve` on a free port (`--addr 127.0.0.1:0`, the port read from its stdout) with a fresh
# temporary data folder, then reports:
#
#   A. jobs/s with 1 and with 2 workers: after one untimed job (the robot model is built on first
#      use), JOBS short jobs (a dictionary sign, `points` SHORT_POINTS) submitted at once, timed until
#      the last one has ended;
#   B. with both workers busy on long jobs (the tests' crossing demonstration, 400 frames and points, to
#      a tight tolerance: minutes each): GET /v1/signs p50 / p99 by wrk at each of CONNECTIONS_LIST
#      connections, back-to-back requests (a closed loop: latency is then the queue, by Little's law
#      connections / throughput), and at PACED_CONNECTIONS connections each pausing PACE_MS between its
#      requests (an open-ish load below saturation), DURATION s each, wrk's --latency percentiles; and
#      whether the workers were still busy at the end of each;
#   C. the server's RSS (VmRSS of /proc/PID/status) idle at a fresh start, idle after the short jobs,
#      after the wrk runs, with QUEUED jobs queued (behind the two long ones), and idle again once they
#      are cancelled; and the peak RSS and thread count sampled every 0.2 s during the wrk runs.
#
# The goals of the issue are printed beside the figures: p99 <= 5 ms at 50 connections, RSS <= 50 MB
# idle and <= 150 MB with 1000 queued jobs, 2-worker throughput >= 1.9x 1-worker. The machine's load
# average is printed too: on a small shared machine the figures move with what else runs.
#
# Usage: scripts/load-bench.sh
# Environment: SIGN (default "more"), JOBS (default 40), SHORT_POINTS (default 10), DURATION (wrk
# seconds, default 10), CONNECTIONS_LIST (default "50 200"), WRK_THREADS (default 2), QUEUED (default
# 1000), PACED_CONNECTIONS (default 50), PACE_MS (default 50; 0 = no paced run), SIGNMOTION_BIN (use this binary instead of building the release one), JOB_TIMEOUT (s for
# phase A, default 900), SERVE_ARGS (extra `serve` flags, e.g. "--header-timeout 5").
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
SIGN=${SIGN:-more}
JOBS=${JOBS:-40}
SHORT_POINTS=${SHORT_POINTS:-10}
DURATION=${DURATION:-10}
CONNECTIONS_LIST=${CONNECTIONS_LIST:-50 200}
WRK_THREADS=${WRK_THREADS:-2}
PACED_CONNECTIONS=${PACED_CONNECTIONS:-50}
PACE_MS=${PACE_MS:-50}
QUEUED=${QUEUED:-1000}
JOB_TIMEOUT=${JOB_TIMEOUT:-900}
SERVE_ARGS=${SERVE_ARGS:-}
WORK=$(mktemp -d /tmp/signmotion-bench.XXXXXX)
SERVER_PID=
URL=

log() { printf '[load-bench] %s\n' "$*" >&2; }
fail() { log "FAIL: $*"; exit 1; }
now() { date +%s.%N; }

stop_server() {
  if [ -n "$SERVER_PID" ]; then
    kill -TERM "$SERVER_PID" 2>/dev/null || true
    wait "$SERVER_PID" 2>/dev/null || true
    SERVER_PID=
  fi
}
cleanup() {
  local rc=$?
  [ -n "${SAMPLER_PID:-}" ] && kill "$SAMPLER_PID" 2>/dev/null || true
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

def count(status):
    """Jobs with this status, from the job list's total (one small request per poll)."""
    code, _, text = call("GET", f"/v1/jobs?status={status}&limit=1")
    if code != 200:
        sys.exit(f"GET /v1/jobs?status={status}: HTTP {code}")
    return json.loads(text)["total"]

def submit(demo, n, options):
    body = json.dumps({"demonstration_id": demo, "options": options}).encode()
    return [post("/v1/jobs", body) for _ in range(n)]

SHORT = lambda: {"points": int(sys.argv[-1])}
LONG = {"points": 400, "max_rounds": 30, "joint": {"cost_tolerance": 1e-12, "max_iterations": 250}}

if cmd == "demo":  # demo FILE -> id
    print(post("/v1/demonstrations", open(sys.argv[3], "rb").read()))
elif cmd == "crossing":  # crossing N -> id: the tests' crossing demonstration (tests/common), N frames
    import math
    n = int(sys.argv[3])
    def frame(i):
        s = i / (max(n, 2) - 1)
        phi = math.sin(math.pi * s)
        def arm(side):
            elbow = [0.05, side * 0.2, -0.29]
            half = -side * phi / 2
            return {"wrist": [elbow[0] + 0.26 * math.cos(phi), elbow[1] - side * 0.26 * math.sin(phi), elbow[2]],
                    "wrist_quat": [math.cos(half), 0.0, 0.0, math.sin(half)],
                    "elbow": elbow, "shoulder": [0.0, side * 0.18, 0.0]}
        return {"t": 3.0 * s, "left": arm(1.0), "right": arm(-1.0)}
    doc = {"format": "signmotion.demonstration/v1", "name": "bench-crossing", "source": "synthetic",
           "frames": [frame(i) for i in range(n)]}
    print(post("/v1/demonstrations", json.dumps(doc).encode()))
elif cmd == "throughput":  # throughput DEMO N TIMEOUT POINTS -> "wall_seconds succeeded"
    demo, n, timeout = sys.argv[3], int(sys.argv[4]), float(sys.argv[5])
    before = count("succeeded")
    t0 = time.monotonic()
    submit(demo, n, SHORT())
    # The server is fresh, so the list's counts are exactly the jobs just submitted.
    while count("queued") + count("running") > 0:
        if time.monotonic() - t0 > timeout:
            sys.exit(f"{n} jobs not done after {timeout} s")
        time.sleep(0.05)
    wall = time.monotonic() - t0
    print(f"{wall:.3f} {count('succeeded') - before}")
elif cmd == "busy":  # busy DEMO WORKERS IDSFILE: one long job per worker, wait until all run
    demo, w, ids_file = sys.argv[3], int(sys.argv[4]), sys.argv[5]
    ids = submit(demo, w, LONG)
    open(ids_file, "a").write("\n".join(ids) + "\n")
    t0 = time.monotonic()
    while count("running") < w:
        if time.monotonic() - t0 > 60:
            sys.exit("the workers never all became busy")
        time.sleep(0.1)
elif cmd == "queue":  # queue DEMO N IDSFILE POINTS: N short jobs, left queued
    demo, n, ids_file = sys.argv[3], int(sys.argv[4]), sys.argv[5]
    ids = submit(demo, n, SHORT())
    open(ids_file, "a").write("\n".join(ids) + "\n")
    print(count("queued"))
elif cmd == "running":  # running -> number of running jobs on the (fresh) server
    print(count("running"))
elif cmd == "cancel":  # cancel IDSFILE
    for i in open(sys.argv[3]).read().split():
        call("DELETE", f"/v1/jobs/{i}")
PY
jobs() { python3 "$WORK/jobs.py" "$URL" "$@"; }

start_server() {
  local workers=$1 data port
  data=$(mktemp -d "$WORK/data.XXXX")
  # Port 0: the server picks a free port and prints "listening on http://ADDR" on stdout.
  # shellcheck disable=SC2086
  "$BIN" serve --addr 127.0.0.1:0 --data "$data" --workers "$workers" --queue-size 100000 $SERVE_ARGS \
    >"$WORK/server.out" 2>"$WORK/server.log" &
  SERVER_PID=$!
  for _ in $(seq 1 100); do
    port=$(sed -n 's|^listening on http://127\.0\.0\.1:\([0-9]*\)$|\1|p' "$WORK/server.out")
    if [ -n "$port" ]; then
      URL=http://127.0.0.1:$port
      curl -sf -o /dev/null "$URL/readyz" && return 0
    fi
    kill -0 "$SERVER_PID" 2>/dev/null || fail "server exited"
    sleep 0.2
  done
  fail "server not ready after 20 s"
}

# VmRSS (MB) and Threads of the server.
rss_mb() { awk '/^VmRSS:/ { printf "%.1f", $2 / 1024 }' "/proc/$SERVER_PID/status"; }
threads() { awk '/^Threads:/ { print $2 }' "/proc/$SERVER_PID/status"; }
# Samples the server every 0.2 s into $WORK/samples ("rss_kb threads") until killed.
start_sampler() {
  : >"$WORK/samples"
  (while kill -0 "$SERVER_PID" 2>/dev/null; do
     awk '/^VmRSS:/ { r = $2 } /^Threads:/ { t = $2 } END { print r, t }' "/proc/$SERVER_PID/status" >>"$WORK/samples" 2>/dev/null || true
     sleep 0.2
   done) &
  SAMPLER_PID=$!
}
stop_sampler() { kill "$SAMPLER_PID" 2>/dev/null || true; wait "$SAMPLER_PID" 2>/dev/null || true; SAMPLER_PID=; }

# wrk's "Latency Distribution" percentile in milliseconds.
wrk_pct() {
  awk -v p="$1%" '$1 == p {
    v = $2; u = v; sub(/[0-9.]+/, "", u); sub(/[a-z]+$/, "", v);
    if (u == "us") v /= 1000; else if (u == "s") v *= 1000; else if (u == "m") v *= 60000;
    printf "%.2f", v }' "$2"
}

load() { cut -d' ' -f1-3 /proc/loadavg; }

# ------------------------------------------------------------------------------ A. throughput, 1 worker
declare -A RATE RSS
throughput() {
  local w=$1 demo out wall ok rate
  demo=$(jobs demo "$WORK/demo.json")
  # One job first, untimed: the robot model is built on the first job's use.
  jobs throughput "$demo" 1 "$JOB_TIMEOUT" "$SHORT_POINTS" >/dev/null || fail "warm-up job failed"
  out=$(jobs throughput "$demo" "$JOBS" "$JOB_TIMEOUT" "$SHORT_POINTS") || fail "throughput run failed"
  read -r wall ok <<<"$out"
  [ "$ok" -eq "$JOBS" ] || fail "only $ok of $JOBS jobs succeeded"
  rate=$(awk -v n="$JOBS" -v s="$wall" 'BEGIN { printf "%.2f", n / s }')
  RATE[$w]=$rate
  log "$w worker(s): $JOBS jobs in $wall s = $rate jobs/s (load average $(load))"
}

log "--- 1 worker; load average $(load)"
start_server 1
sleep 2
RSS[idle1]=$(rss_mb)
throughput 1
stop_server

# ------------------------------------------------------------------------------ A, B, C with 2 workers
log "--- 2 workers; load average $(load)"
start_server 2
sleep 2
RSS[idle]=$(rss_mb)
THREADS_IDLE=$(threads)
log "idle at start: RSS ${RSS[idle]} MB, $THREADS_IDLE threads"
throughput 2
sleep 2
RSS[after_jobs]=$(rss_mb)
log "idle after the short jobs: RSS ${RSS[after_jobs]} MB"

demo=$(jobs demo "$WORK/demo.json")
long_demo=$(jobs crossing 400)
: >"$WORK/ids"
jobs busy "$long_demo" 2 "$WORK/ids" || fail "could not make both workers busy"
curl -sf -o /dev/null "$URL/v1/signs" || fail "GET /v1/signs failed"
ROWS=()
start_sampler
printf 'function delay()\n  return %d\nend\n' "$PACE_MS" >"$WORK/pace.lua"
runs=()
for C in $CONNECTIONS_LIST; do runs+=("$C:0"); done
[ "$PACE_MS" = 0 ] || runs+=("$PACED_CONNECTIONS:$PACE_MS")
for run in "${runs[@]}"; do
  C=${run%%:*}; pace=${run#*:}
  t=$WRK_THREADS; [ "$t" -le "$C" ] || t=$C
  out=$WORK/wrk-$C-$pace.txt
  script=(); [ "$pace" = 0 ] || script=(-s "$WORK/pace.lua")
  wrk -t"$t" -c"$C" -d"${DURATION}s" --latency "${script[@]}" "$URL/v1/signs" >"$out" 2>&1 \
    || { cat "$out" >&2; fail "wrk failed"; }
  busy=$(jobs running)
  p50=$(wrk_pct 50 "$out")
  p99=$(wrk_pct 99 "$out")
  rps=$(awk '/^Requests\/sec:/ { printf "%.0f", $2 }' "$out")
  errors=$(awk '/Non-2xx or 3xx responses:/ || /Socket errors:/' "$out" | paste -sd' ')
  mode=back-to-back; [ "$pace" = 0 ] || mode="$pace ms pause"
  log "GET /v1/signs at $C connections ($mode): p50 $p50 ms, p99 $p99 ms, $rps req/s, busy workers after: $busy/2 ${errors:+($errors)} (load average $(load))"
  [ "$busy" -ge 2 ] || log "warning: not both workers were busy at the end of the wrk run"
  ROWS+=("$(printf '| %11s | %14s | %8s | %8s | %7s | %8s | %s |' "$C" "$mode" "$p50" "$p99" "$rps" "$busy/2" "${errors:-none}")")
done
stop_sampler
PEAK_RSS=$(awk '$1 > m { m = $1 } END { printf "%.1f", m / 1024 }' "$WORK/samples")
PEAK_THREADS=$(awk '$2 > m { m = $2 } END { print m }' "$WORK/samples")
sleep 2
RSS[after_load]=$(rss_mb)
log "after the wrk runs: RSS ${RSS[after_load]} MB (peak ${PEAK_RSS} MB, ${PEAK_THREADS} threads at peak)"

queued=$(jobs queue "$demo" "$QUEUED" "$WORK/ids" "$SHORT_POINTS") || fail "could not queue $QUEUED jobs"
sleep 1
RSS[queued]=$(rss_mb)
busy=$(jobs running)
log "$queued jobs queued (workers busy: $busy/2): RSS ${RSS[queued]} MB"
jobs cancel "$WORK/ids"
sleep 3
RSS[end]=$(rss_mb)
log "all cancelled, idle: RSS ${RSS[end]} MB, $(threads) threads"
stop_server

# ------------------------------------------------------------------------------ report
speedup=$(awk -v a="${RATE[1]}" -v b="${RATE[2]}" 'BEGIN { printf "%.2f", b / a }')
echo
echo "signmotion load benchmark: sign '$SIGN', $(nproc) CPU(s), load average at the end $(load)"
echo
echo "Throughput: $JOBS jobs of points $SHORT_POINTS submitted at once"
echo "| workers | jobs/s |"
echo "| ------- | ------ |"
echo "| 1 | ${RATE[1]} |"
echo "| 2 | ${RATE[2]} |"
echo "2 workers vs 1: ${speedup}x (goal >= 1.9x)"
echo
echo "GET /v1/signs by wrk ($WRK_THREADS threads, ${DURATION} s per row), both workers busy on long jobs"
echo "| connections | requests       | p50 (ms) | p99 (ms) |   req/s | busy end | errors |"
echo "| ----------- | -------------- | -------- | -------- | ------- | -------- | ------ |"
printf '%s\n' "${ROWS[@]}"
echo "goal: p99 <= 5 ms at 50 connections"
echo
echo "RSS (VmRSS, MB)"
echo "| when | MB |"
echo "| ---- | -- |"
echo "| idle at start (1 worker) | ${RSS[idle1]} |"
echo "| idle at start (2 workers) | ${RSS[idle]} |"
echo "| idle after $JOBS short jobs | ${RSS[after_jobs]} |"
echo "| peak during the wrk runs ($PEAK_THREADS threads at most) | $PEAK_RSS |"
echo "| after the wrk runs (2 long jobs running) | ${RSS[after_load]} |"
echo "| $QUEUED jobs queued (2 long jobs running) | ${RSS[queued]} |"
echo "| idle again, every job cancelled | ${RSS[end]} |"
echo "goals: <= 50 MB idle, <= 150 MB with 1000 queued jobs"

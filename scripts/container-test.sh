#!/usr/bin/env bash
# End-to-end test of the container image, for machines that reach Debian's package archive but no
# image registry:
#   1. installs docker.io / debootstrap / curl if missing and starts dockerd if it is not running;
#   2. builds a minimal Debian base image with debootstrap + `docker import` (cached between runs);
#   3. builds the release binary on the host and the image from the Dockerfile's `prebuilt` target,
#      with the local base passed as RUNTIME_IMAGE;
#   4. checks that the image refuses to start without an API key (it listens on 0.0.0.0), then
#      starts the container with a key (SIGNMOTION_API_KEYS) and a named volume on /data and waits
#      for its HEALTHCHECK to say healthy;
#   5. checks the web page is served (built into the binary), then runs one job through the API
#      with curl: a write without the key is refused (401), then with
#      it: POST a demonstration from assets/signs, POST a job, poll it until it is done, GET the
#      trajectory (JSON and CSV);
#   6. stops the container (SIGTERM; checks that it exits by itself, not killed after the grace
#      period), starts it again and checks the demonstration, the job and the same trajectory are
#      still served from the volume;
#   7. prints the time of every step, and cleans up (container, volume, image; the base image stays
#      cached unless --clean-all; dockerd is stopped if this script started it).
# With --from-source, step 3 instead builds the Dockerfile's default target (the multi-stage build
# from source) with a local Rust builder image made from this host's toolchain and cargo cache
# (offline), to check that path too; it needs BuildKit and takes a full release build.
#
# Usage: scripts/container-test.sh [--base-only] [--from-source] [--rebuild-base] [--keep] [--clean-all]
#   --base-only     stop after step 2 (checks docker + debootstrap + import)
#   --from-source   build the image from source in a local Rust image instead of copying the binary
#   --no-job        skip the retargeting job (step 5 and the job checks of 6), for a build whose
#                   engine cannot run jobs yet; the demonstration and the restart are still checked
#   --rebuild-base  rebuild the base image even when it is cached
#   --keep          leave the container, volume and image running for inspection
#   --clean-all     also remove the base image at the end
# Environment: SUITE (Debian release of the base; default: this host's, so the host-built binary's
# glibc matches), BASE_IMAGE, IMAGE, PORT (host port, default 18080), SIGN (dictionary entry to
# retarget, default "more"), SIGNMOTION_BIN (use this binary instead of building one),
# JOB_TIMEOUT (s, default 900), HEALTH_TIMEOUT (s, default 90), API_KEY (the container's key;
# default a fresh one per run).
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
BASE_ONLY=0 FROM_SOURCE=0 NO_JOB=0 REBUILD_BASE=0 KEEP=0 CLEAN_ALL=0
for arg in "$@"; do
  case "$arg" in
    --base-only) BASE_ONLY=1 ;;
    --from-source) FROM_SOURCE=1 ;;
    --no-job) NO_JOB=1 ;;
    --rebuild-base) REBUILD_BASE=1 ;;
    --keep) KEEP=1 ;;
    --clean-all) CLEAN_ALL=1 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "unknown argument: $arg (see --help)" >&2; exit 2 ;;
  esac
done

host_codename() { (. /etc/os-release 2>/dev/null && [ "${ID:-}" = debian ] && echo "${VERSION_CODENAME:-}") || true; }
SUITE=${SUITE:-$(host_codename)}
SUITE=${SUITE:-bookworm}
BASE_IMAGE=${BASE_IMAGE:-signmotion-base:$SUITE}
RUST_IMAGE=${RUST_IMAGE:-signmotion-rust:local-$SUITE}
IMAGE=${IMAGE:-signmotion:container-test}
NAME=signmotion-ct-$$
VOLUME=signmotion-ct-data-$$
PORT=${PORT:-18080}
SIGN=${SIGN:-more}
JOB_TIMEOUT=${JOB_TIMEOUT:-900}
HEALTH_TIMEOUT=${HEALTH_TIMEOUT:-90}
API_KEY=${API_KEY:-container-test-$$-$RANDOM}
URL=http://127.0.0.1:$PORT
WORK=$(mktemp -d /tmp/signmotion-ct.XXXXXX)
DOCKERD_PID=
STARTED=$(date +%s.%N)
LAST=$STARTED
TIMINGS=()

log() { printf '[container-test] %s\n' "$*" >&2; }
fail() { log "FAIL: $*"; exit 1; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }
lap() {
  local now; now=$(date +%s.%N)
  TIMINGS+=("$(printf '%-44s %7s s' "$1" "$(elapsed "$LAST" "$now")")")
  log "done: $1 ($(elapsed "$LAST" "$now") s)"
  LAST=$now
}
summary() {
  local now; now=$(date +%s.%N)
  echo
  echo "container test timings"
  printf '  %s\n' "${TIMINGS[@]}"
  printf '  %-44s %7s s\n' "total" "$(elapsed "$STARTED" "$now")"
}

cleanup() {
  local rc=$?
  set +e
  if [ "$rc" -ne 0 ] && docker inspect "$NAME" >/dev/null 2>&1; then
    log "container logs (last 40 lines):"
    docker logs --tail 40 "$NAME" 2>&1 | sed 's/^/    /' >&2
  fi
  if [ "$KEEP" = 1 ]; then
    log "kept: container $NAME ($URL), volume $VOLUME, image $IMAGE"
  else
    docker rm -f "$NAME" >/dev/null 2>&1
    docker volume rm "$VOLUME" >/dev/null 2>&1
    docker image rm "$IMAGE" >/dev/null 2>&1
    [ "$CLEAN_ALL" = 1 ] && docker image rm "$BASE_IMAGE" "$RUST_IMAGE" >/dev/null 2>&1
  fi
  rm -rf "$WORK"
  if [ -n "$DOCKERD_PID" ] && [ "$KEEP" != 1 ]; then
    log "stopping the dockerd this script started (pid $DOCKERD_PID)"
    kill "$DOCKERD_PID" 2>/dev/null && wait "$DOCKERD_PID" 2>/dev/null
  fi
  [ "$rc" -eq 0 ] || log "failed (exit $rc)"
  exit "$rc"
}
trap cleanup EXIT

# ------------------------------------------------------------------------------ 1. tools, dockerd
APT_UPDATED=0
apt_install() {
  [ "$(id -u)" = 0 ] || fail "need root to apt-get install $*"
  if [ "$APT_UPDATED" = 0 ]; then apt-get update -qq; APT_UPDATED=1; fi
  log "installing $*"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@" >/dev/null
}
need=()
command -v dockerd >/dev/null || need+=(docker.io)
command -v docker >/dev/null || need+=(docker.io)
command -v debootstrap >/dev/null || need+=(debootstrap)
command -v curl >/dev/null || need+=(curl)
command -v python3 >/dev/null || need+=(python3)
if [ "${#need[@]}" -gt 0 ]; then
  mapfile -t need < <(printf '%s\n' "${need[@]}" | sort -u)
  apt_install "${need[@]}"
fi

if ! docker info >/dev/null 2>&1; then
  log "starting dockerd (log: $WORK/dockerd.log)"
  dockerd >"$WORK/dockerd.log" 2>&1 &
  DOCKERD_PID=$!
  for _ in $(seq 1 60); do
    docker info >/dev/null 2>&1 && break
    kill -0 "$DOCKERD_PID" 2>/dev/null || { tail -20 "$WORK/dockerd.log" >&2; fail "dockerd exited"; }
    sleep 0.5
  done
  docker info >/dev/null 2>&1 || { tail -20 "$WORK/dockerd.log" >&2; fail "dockerd did not come up in 30 s"; }
fi
log "docker server $(docker version --format '{{.Server.Version}}'), storage $(docker info --format '{{.Driver}}')"
lap "tools and dockerd"

# ------------------------------------------------------------------------------ 2. base image
# The Debian mirror apt already uses on this machine (debootstrap's default when none is found).
apt_mirror() {
  {
    grep -h -E '^URIs:' /etc/apt/sources.list.d/*.sources 2>/dev/null | awk '{ print $2 }'
    grep -h -E '^deb ' /etc/apt/sources.list 2>/dev/null | awk '{ print $2 }'
  } | grep -v security | grep -E '/debian/?$' | head -1 || true
}

if docker image inspect "$BASE_IMAGE" >/dev/null 2>&1 && [ "$REBUILD_BASE" = 0 ]; then
  log "reusing base image $BASE_IMAGE (--rebuild-base to make it again)"
  lap "base image (cached)"
else
  rootfs=$WORK/rootfs
  mirror=$(apt_mirror)
  log "debootstrap --variant=minbase $SUITE ${mirror:-(default mirror)}"
  debootstrap --variant=minbase "$SUITE" "$rootfs" ${mirror:+"$mirror"} >"$WORK/debootstrap.log" 2>&1 \
    || { tail -20 "$WORK/debootstrap.log" >&2; fail "debootstrap failed"; }
  lap "debootstrap $SUITE minbase"
  # Nothing the image needs at run time: package caches and lists, documentation, translations.
  rm -rf "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/cache/apt/*.bin "$rootfs"/var/lib/apt/lists/* \
    "$rootfs"/usr/share/doc/* "$rootfs"/usr/share/man/* "$rootfs"/usr/share/info/* \
    "$rootfs"/var/log/*.log "$rootfs"/var/cache/debconf/*-old
  find "$rootfs/usr/share/locale" -mindepth 1 -maxdepth 1 -type d -exec rm -rf {} +
  tar --numeric-owner -C "$rootfs" -c . \
    | docker import --change 'CMD ["/bin/bash"]' --message "debootstrap --variant=minbase $SUITE" - "$BASE_IMAGE" >/dev/null
  rm -rf "$rootfs"
  lap "docker import base image"
fi
log "base image $BASE_IMAGE: $(docker image inspect -f '{{.Size}}' "$BASE_IMAGE" | awk '{ printf "%.1f MB", $1 / 1e6 }')"
docker run --rm "$BASE_IMAGE" /bin/sh -c 'test -f /etc/debian_version' || fail "base image does not run"
if [ "$BASE_ONLY" = 1 ]; then summary; exit 0; fi

# ------------------------------------------------------------------------------ 3. binary and image
# A docker client that builds with BuildKit (which builds only the stages the target needs).
buildkit_build() {
  if docker buildx version >/dev/null 2>&1; then
    docker buildx build --load "$@"
  elif [ -x /usr/bin/docker ] && /usr/bin/docker version --format '{{.Client.Version}}' 2>/dev/null | grep -q '^20\.'; then
    DOCKER_BUILDKIT=1 /usr/bin/docker build "$@"  # Debian's docker.io 20.10 has BuildKit built in
  else
    fail "--from-source needs BuildKit: a docker client with buildx, or docker.io 20.10"
  fi
}

# A Rust builder image without a registry: Debian minbase + gcc + this host's toolchain + its cargo
# cache (the crates of Cargo.lock), building offline.
build_rust_image() {
  if docker image inspect "$RUST_IMAGE" >/dev/null 2>&1 && [ "$REBUILD_BASE" = 0 ]; then
    log "reusing Rust builder image $RUST_IMAGE"; return
  fi
  local rootfs=$WORK/rust-rootfs mirror sysroot cargo_home
  command -v rustc >/dev/null || fail "--from-source needs rustc on the host"
  sysroot=$(rustc --print sysroot)
  cargo_home=${CARGO_HOME:-$HOME/.cargo}
  mirror=$(apt_mirror)
  log "debootstrap --variant=minbase --include=gcc,libc6-dev $SUITE (Rust builder)"
  debootstrap --variant=minbase --include=gcc,libc6-dev "$SUITE" "$rootfs" ${mirror:+"$mirror"} \
    >"$WORK/debootstrap-rust.log" 2>&1 || { tail -20 "$WORK/debootstrap-rust.log" >&2; fail "debootstrap failed"; }
  mkdir -p "$rootfs/usr/local/rust" "$rootfs/usr/local/cargo/registry"
  cp -a "$sysroot/bin" "$sysroot/lib" "$rootfs/usr/local/rust/"
  cp -a "$cargo_home/registry/index" "$cargo_home/registry/cache" "$rootfs/usr/local/cargo/registry/"
  rm -rf "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/lib/apt/lists/* "$rootfs"/usr/share/doc/*
  tar --numeric-owner -C "$rootfs" -c . | docker import \
    --change 'ENV PATH=/usr/local/rust/bin:/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin' \
    --change 'ENV CARGO_HOME=/usr/local/cargo' --change 'ENV CARGO_NET_OFFLINE=true' \
    --message "local Rust builder ($(rustc --version))" - "$RUST_IMAGE" >/dev/null
  rm -rf "$rootfs"
}

if [ "$FROM_SOURCE" = 1 ]; then
  build_rust_image
  lap "Rust builder image"
  buildkit_build --build-arg "RUST_IMAGE=$RUST_IMAGE" --build-arg "RUNTIME_IMAGE=$BASE_IMAGE" \
    -t "$IMAGE" "$ROOT" >"$WORK/build.log" 2>&1 \
    || { tail -40 "$WORK/build.log" >&2; fail "docker build (from source) failed"; }
  lap "docker build (from source, release)"
else
  if [ -n "${SIGNMOTION_BIN:-}" ]; then
    BIN=$SIGNMOTION_BIN
  else
    log "cargo build --release --bin signmotion"
    (cd "$ROOT" && cargo build --release --locked --bin signmotion) >&2
    target_dir=$(cd "$ROOT" && cargo metadata --format-version 1 --no-deps \
      | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
    BIN=$target_dir/release/signmotion
  fi
  [ -x "$BIN" ] || fail "no executable binary at $BIN"
  "$BIN" --version >/dev/null || fail "$BIN --version failed"
  lap "host release binary"

  # A small build context: the Dockerfile and the binary (the web page is built into it), not the
  # repository's build products.
  # The plain `docker build` (legacy builder too) works: the prebuilt target precedes the builder.
  mkdir -p "$WORK/ctx"
  cp "$BIN" "$WORK/ctx/signmotion"
  docker build --target prebuilt --build-arg "RUNTIME_IMAGE=$BASE_IMAGE" --build-arg BINARY=signmotion \
    -f "$ROOT/Dockerfile" -t "$IMAGE" "$WORK/ctx" >"$WORK/build.log" 2>&1 \
    || { tail -30 "$WORK/build.log" >&2; fail "docker build failed"; }
  lap "docker build (prebuilt target)"
fi
log "image $IMAGE: $(docker image inspect -f '{{.Size}}' "$IMAGE" | awk '{ printf "%.1f MB", $1 / 1e6 }'), user $(docker image inspect -f '{{.Config.User}}' "$IMAGE")"

# ------------------------------------------------------------------------------ 4. start, healthy
wait_healthy() {
  local deadline=$(( $(date +%s) + HEALTH_TIMEOUT )) status
  while :; do
    status=$(docker inspect -f '{{.State.Status}}/{{if .State.Health}}{{.State.Health.Status}}{{else}}none{{end}}' "$NAME")
    case "$status" in
      running/healthy) return 0 ;;
      running/none) fail "the image has no HEALTHCHECK" ;;
      running/*) ;;
      *) fail "container is $status" ;;
    esac
    [ "$(date +%s)" -lt "$deadline" ] || fail "not healthy after ${HEALTH_TIMEOUT} s ($status)"
    sleep 0.5
  done
}

# Without a key the image's 0.0.0.0 listener is refused at start, with a message saying what to do.
set +e
refused=$(docker run --rm "$IMAGE" 2>&1)
refused_code=$?
set -e
[ "$refused_code" != 0 ] || fail "the image started without an API key"
grep -q -- "--allow-anonymous" <<<"$refused" || fail "no hint in the refusal: $refused"
log "without a key: refused (exit $refused_code): $(grep -o 'refusing to listen on [^:]*:[0-9]* without an API key' <<<"$refused")"

docker volume create "$VOLUME" >/dev/null
docker run -d --name "$NAME" -p "127.0.0.1:$PORT:8080" -v "$VOLUME:/data" \
  -e "SIGNMOTION_API_KEYS=$API_KEY" "$IMAGE" >/dev/null
wait_healthy
lap "refused without a key; start with one, wait healthy"

# ------------------------------------------------------------------------------ 5. one job via the API
# request METHOD PATH [curl args...]: body in $WORK/body, headers in $WORK/headers, prints the status.
request() {
  local method=$1 path=$2; shift 2
  curl -sS -X "$method" -o "$WORK/body" -D "$WORK/headers" -w '%{http_code}' "$@" "$URL$path"
}
expect() {
  local want=$1 got=$2 what=$3
  [ "$got" = "$want" ] || { head -c 600 "$WORK/body" >&2; echo >&2; fail "$what: HTTP $got, expected $want"; }
}
location_id() {
  local loc
  loc=$(tr -d '\r' <"$WORK/headers" | awk 'tolower($1) == "location:" { print $2 }' | tail -1)
  [ -n "$loc" ] || fail "no Location header"
  echo "${loc##*/}"
}
json_field() { python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); print(d.get(sys.argv[2], ""))' "$WORK/body" "$1"; }

# The web page, built into the binary: the image has no copy of static/.
code=$(request GET /)
expect 200 "$code" "GET / (the web page)"
grep -qi '^content-type: text/html' "$WORK/headers" || fail "GET /: not text/html"

sign_file=$ROOT/assets/signs/$SIGN.json
[ -f "$sign_file" ] || fail "no sign $sign_file"
python3 -c 'import json, sys; json.dump(json.load(open(sys.argv[1]))["demonstration"], open(sys.argv[2], "w"))' \
  "$sign_file" "$WORK/demo.json"

code=$(request POST /v1/demonstrations -H 'Content-Type: application/json' --data-binary "@$WORK/demo.json")
expect 401 "$code" "POST /v1/demonstrations without the key"
code=$(request POST /v1/demonstrations -H "Authorization: Bearer $API_KEY" \
  -H 'Content-Type: application/json' --data-binary "@$WORK/demo.json")
expect 201 "$code" "POST /v1/demonstrations"
DEMO_ID=$(location_id)
if [ "$NO_JOB" = 1 ]; then
  log "demonstration $DEMO_ID ($SIGN); job steps SKIPPED (--no-job)"
  lap "POST demonstration"
else
  code=$(request POST /v1/jobs -H "Authorization: Bearer $API_KEY" -H 'Content-Type: application/json' \
    --data-binary "{\"demonstration_id\": \"$DEMO_ID\"}")
  expect 202 "$code" "POST /v1/jobs"
  JOB_ID=$(location_id)
  log "demonstration $DEMO_ID ($SIGN), job $JOB_ID"
  lap "POST demonstration and job"

  deadline=$(( $(date +%s) + JOB_TIMEOUT ))
  while :; do
    code=$(request GET "/v1/jobs/$JOB_ID")
    expect 200 "$code" "GET /v1/jobs/$JOB_ID"
    status=$(json_field status)
    case "$status" in
      succeeded) break ;;
      failed|cancelled) head -c 1000 "$WORK/body" >&2; echo >&2; fail "job ended $status" ;;
      queued|running) ;;
      *) head -c 600 "$WORK/body" >&2; echo >&2; fail "unexpected job status '$status'" ;;
    esac
    [ "$(date +%s)" -lt "$deadline" ] || fail "job not done after ${JOB_TIMEOUT} s (status $status)"
    sleep 1
  done
  lap "job runs to succeeded"

  code=$(request GET "/v1/jobs/$JOB_ID/trajectory" -H 'Accept: application/json')
  expect 200 "$code" "GET trajectory (JSON)"
  python3 -c 'import json, sys; json.load(open(sys.argv[1]))' "$WORK/body" || fail "trajectory is not JSON"
  cp "$WORK/body" "$WORK/trajectory.json"
  code=$(request GET "/v1/jobs/$JOB_ID/trajectory" -H 'Accept: text/csv')
  expect 200 "$code" "GET trajectory (CSV)"
  rows=$(($(wc -l <"$WORK/body") - 1))
  [ "$rows" -gt 0 ] || fail "CSV trajectory has no rows"
  # A header (time, then one column per joint) and rows of the same width, all numbers.
  awk -F, 'NR == 1 { n = NF; if (n < 2) exit 1; next }
           NF != n { exit 1 }
           { for (i = 1; i <= NF; i++) if ($i !~ /^-?[0-9.]+([eE][-+]?[0-9]+)?$/) exit 1 }' "$WORK/body" \
    || { head -3 "$WORK/body" >&2; fail "CSV trajectory is not a table of numbers under a header"; }
  log "trajectory: $(wc -c <"$WORK/trajectory.json") bytes of JSON, $rows CSV rows"
  lap "GET trajectory (JSON, CSV)"
fi

# ------------------------------------------------------------------------------ 6. restart, data kept
t0=$(date +%s.%N)
docker stop -t 30 "$NAME" >/dev/null
stop_s=$(elapsed "$t0" "$(date +%s.%N)")
exit_code=$(docker inspect -f '{{.State.ExitCode}}' "$NAME")
log "stop took $stop_s s, exit code $exit_code"
[ "$exit_code" = 0 ] || fail "the server did not exit cleanly on SIGTERM (exit code $exit_code)"
awk -v s="$stop_s" 'BEGIN { exit !(s < 10) }' || fail "SIGTERM took $stop_s s (Docker's default grace is 10 s)"
docker start "$NAME" >/dev/null
wait_healthy
lap "SIGTERM stop, start, wait healthy"

code=$(request GET "/v1/demonstrations/$DEMO_ID")
expect 200 "$code" "GET /v1/demonstrations/$DEMO_ID after restart"
if [ "$NO_JOB" = 0 ]; then
  code=$(request GET "/v1/jobs/$JOB_ID")
  expect 200 "$code" "GET /v1/jobs/$JOB_ID after restart"
  [ "$(json_field status)" = succeeded ] || fail "job status after restart: $(json_field status)"
  code=$(request GET "/v1/jobs/$JOB_ID/trajectory" -H 'Accept: application/json')
  expect 200 "$code" "GET trajectory after restart"
  cmp -s "$WORK/body" "$WORK/trajectory.json" || fail "trajectory after restart differs from before"
fi
code=$(request GET "/v1/signs/$SIGN")
expect 200 "$code" "GET /v1/signs/$SIGN"
lap "data still there after restart"

summary
if [ "$NO_JOB" = 1 ]; then
  echo "PASS (without the job steps, --no-job): container test ($IMAGE on $BASE_IMAGE)"
else
  echo "PASS: container test ($IMAGE on $BASE_IMAGE)"
fi

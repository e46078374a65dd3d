# signmotion service image.
#
# Two ways to get the binary in, one runtime:
#   docker build -t signmotion .                       # from source, in a Rust builder image (default)
#   docker build --target prebuilt \
#     --build-arg BINARY=target/release/signmotion -t signmotion .   # copy a binary built on the host
# Base images are build arguments, so a locally made base works where no image registry is
# reachable (scripts/container-test.sh builds one with debootstrap and passes it as RUNTIME_IMAGE).
# The host binary must be built for the runtime's glibc or older (same Debian release is safest).
#
# The stages are ordered so that the prebuilt target never needs the Rust image, even with the legacy
# builder (which builds every stage before its target). The default, from-source build therefore
# needs BuildKit (the default builder since Docker 23; DOCKER_BUILDKIT=1 with docker.io 20.10), or
# the legacy builder would also try to COPY the prebuilt binary.

ARG RUST_IMAGE=rust:1-slim-bookworm
ARG RUNTIME_IMAGE=debian:bookworm-slim

# ---------------------------------------------------------------------------- runtime base
FROM ${RUNTIME_IMAGE} AS runtime-base
# An unprivileged user owning the data folder; nothing else is installed (the binary needs only
# glibc and libgcc, present in every Debian base; SQLite is compiled in).
RUN groupadd --system --gid 10001 signmotion \
 && useradd --system --uid 10001 --gid signmotion --home-dir /data --no-create-home \
      --shell /usr/sbin/nologin signmotion \
 && mkdir -p /data \
 && chown signmotion:signmotion /data
# 0.0.0.0: every interface of the container, so that a published port (`-p`) reaches the service;
# which host addresses then reach it is up to `-p` (`-p 8080:8080` is every interface of the host,
# `-p 127.0.0.1:8080:8080` this host only). The web page is built into the binary.
ENV SIGNMOTION_ADDR=0.0.0.0:8080 \
    SIGNMOTION_DATA=/data \
    SIGNMOTION_HEALTHCHECK_URL=http://127.0.0.1:8080/readyz
VOLUME ["/data"]
EXPOSE 8080
# Slim images have no curl: the binary probes its own readiness (SIGNMOTION_HEALTHCHECK_URL).
HEALTHCHECK --interval=5s --timeout=3s --start-period=10s --retries=3 \
    CMD ["signmotion", "healthcheck"]
# The server drains in-flight requests, ends event streams and re-queues running jobs on SIGTERM.
STOPSIGNAL SIGTERM
WORKDIR /data
USER signmotion:signmotion
ENTRYPOINT ["signmotion"]
# Listening on 0.0.0.0 without an API key is refused at start: give keys
# (`docker run -e SIGNMOTION_API_KEYS=KEY1,KEY2`, or SIGNMOTION_API_KEYS_FILE with a mounted file), or
# `-e SIGNMOTION_ALLOW_ANONYMOUS=1` to serve without keys on purpose.
CMD ["serve", "--addr", "0.0.0.0:8080", "--data", "/data"]

# ---------------------------------------------------------------------------- prebuilt binary
FROM runtime-base AS prebuilt
ARG BINARY=target/release/signmotion
# (No COPY --chmod: the legacy builder lacks it; cargo leaves the binary executable.)
COPY ${BINARY} /usr/local/bin/signmotion
RUN ["signmotion", "--version"]

# ---------------------------------------------------------------------------- build from source
FROM ${RUST_IMAGE} AS builder
WORKDIR /src
COPY . .
RUN cargo build --release --locked --bin signmotion \
 && install -m 0755 target/release/signmotion /usr/local/bin/signmotion

# ---------------------------------------------------------------------------- default: from source
FROM runtime-base AS runtime
COPY --from=builder /usr/local/bin/signmotion /usr/local/bin/signmotion
RUN ["signmotion", "--version"]

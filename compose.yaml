# signmotion for a team, in one command:
#
#   docker compose up -d --build
#
# builds the image from this folder (the Dockerfile's default target, from source), and runs it with
# its database on the named volume `signmotion-data` (kept by `docker compose down`; `down -v`
# deletes it), its API keys from `keys.txt` beside this file (one key per line; `#` comments), on
# port 8080 of the host (SIGNMOTION_PORT=9090 docker compose up -d for another), and its health
# check (`docker compose ps` shows healthy). The container runs as uid 10001: keys.txt must be
# readable by it (chmod 644 keys.txt, or chown 10001 keys.txt && chmod 400 keys.txt). Keys are read
# at start: after editing keys.txt, `docker compose restart`.
name: signmotion

services:
  signmotion:
    build:
      context: .
      target: runtime
    image: signmotion:latest
    # Published on every interface of the host (what a team's shared instance is for): anyone who
    # reaches the port reads everything, and writes need a key. "127.0.0.1:${SIGNMOTION_PORT:-8080}:8080"
    # keeps it to this host.
    ports:
      - "${SIGNMOTION_PORT:-8080}:8080"
    volumes:
      - signmotion-data:/data
    secrets:
      - signmotion-keys
    environment:
      SIGNMOTION_API_KEYS_FILE: /run/secrets/signmotion-keys
      # Worker threads for jobs (default: the container's cores).
      # SIGNMOTION_WORKERS: "2"
    healthcheck:
      test: ["CMD", "signmotion", "healthcheck", "--url", "http://127.0.0.1:8080/readyz"]
      interval: 5s
      timeout: 3s
      start_period: 10s
      retries: 3
    # SIGTERM re-queues running jobs and the process ends within a few seconds.
    stop_signal: SIGTERM
    stop_grace_period: 10s
    restart: unless-stopped

volumes:
  signmotion-data:

secrets:
  signmotion-keys:
    file: ./keys.txt

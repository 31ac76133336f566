# One modalfold daemon for a workstation or a single host.
#
#   mkdir -p deploy/secrets && umask 077 && openssl rand -hex 32 > deploy/secrets/modalfold-token
#   sudo chown 10001:10001 deploy/secrets/modalfold-token   # the container's user reads it
#   docker compose -f deploy/compose.yaml up -d --build
#   modalfold health --server 127.0.0.1:50051 --token-file deploy/secrets/modalfold-token
#
# deploy/secrets/ is git-ignored and kept out of the image build context.
name: modalfold

services:
  modalfoldd:
    image: modalfold:${MODALFOLD_TAG:-dev}
    build:
      context: ..
      dockerfile: deploy/Dockerfile
    # Appended to the image's ENTRYPOINT, which already sets --listen 0.0.0.0:50051
    # and --data-dir /var/lib/modalfold.
    command:
      - --workers
      - "2"
      - --max-sessions
      - "8"
      - --max-vertices
      - "20000"
      - --max-memory
      - 1536M
      - --max-queued-jobs
      - "16"
      - --session-ttl
      - 24h
      - --log-level
      - info
      - --auth-token-file
      - /run/secrets/modalfold_token
    # Loopback only: the token travels in plaintext until --tls-cert/--tls-key are set.
    ports:
      - "127.0.0.1:50051:50051"
    volumes:
      - modalfold-data:/var/lib/modalfold
    secrets:
      - modalfold_token
    healthcheck:
      test: ["CMD", "modalfold", "health", "--server", "127.0.0.1:50051",
             "--token-file", "/run/secrets/modalfold_token"]
      interval: 30s
      timeout: 5s
      retries: 3
      start_period: 30s
    init: true
    stop_signal: SIGTERM
    stop_grace_period: 30s
    restart: unless-stopped
    read_only: true
    tmpfs:
      - /tmp
    cap_drop:
      - ALL
    security_opt:
      - no-new-privileges:true

volumes:
  modalfold-data: {}

secrets:
  modalfold_token:
    file: ${MODALFOLD_TOKEN_FILE:-./secrets/modalfold-token}

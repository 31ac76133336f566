# One modalfold daemon for a workstation or a single host, with TLS and a token.
#
#   bash deploy/make-secrets.sh                        # deploy/secrets/: token, TLS, CA
#   sudo chown 10001:10001 deploy/secrets/token deploy/secrets/tls.key   # the container's user
#   docker compose -f deploy/compose.yaml up -d --build
#   modalfold health --server 127.0.0.1:50051 --tls-ca deploy/secrets/ca.crt \
#     --token-file deploy/secrets/token
#   modalfold sessions list --server 127.0.0.1:50051 --tls-ca deploy/secrets/ca.crt \
#     --token-file deploy/secrets/token
#
# deploy/secrets/ is git-ignored and kept out of the image build context.
name: modalfold

services:
  modalfoldd:
    image: modalfold:${MODALFOLD_TAG:-dev}
    build:
      context: ..
      dockerfile: deploy/Dockerfile
    # Appended to the image's ENTRYPOINT, which already sets --listen 0.0.0.0:50051,
    # --health-listen 127.0.0.1:50052 (inside the container only), --data-dir /var/lib/modalfold, and the token and TLS files of /run/secrets/modalfold/
    # (mounted below from deploy/secrets/).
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
    # Loopback only by choice: with TLS and a token the port may be published more widely.
    ports:
      - "127.0.0.1:50051:50051"
    volumes:
      - modalfold-data:/var/lib/modalfold
    secrets:
      - source: modalfold_token
        target: /run/secrets/modalfold/token
      - source: modalfold_tls_cert
        target: /run/secrets/modalfold/tls.crt
      - source: modalfold_tls_key
        target: /run/secrets/modalfold/tls.key
      - source: modalfold_ca
        target: /run/secrets/modalfold/ca.crt
    healthcheck:
      # The health port of the ENTRYPOINT: health alone, plaintext, no token.
      test: ["CMD", "modalfold", "health", "--server", "127.0.0.1:50052"]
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

# Written by deploy/make-secrets.sh (MODALFOLD_SECRETS: another directory of the same files).
secrets:
  modalfold_token:
    file: ${MODALFOLD_SECRETS:-./secrets}/token
  modalfold_tls_cert:
    file: ${MODALFOLD_SECRETS:-./secrets}/tls.crt
  modalfold_tls_key:
    file: ${MODALFOLD_SECRETS:-./secrets}/tls.key
  modalfold_ca:
    file: ${MODALFOLD_SECRETS:-./secrets}/ca.crt

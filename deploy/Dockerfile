# modalfold container image: the daemon (modalfoldd) and the CLI (modalfold).
#
# Build from the repository root (the context must be the whole checkout):
#   docker build -f deploy/Dockerfile -t modalfold:dev .
# deploy/Dockerfile.dockerignore keeps build trees, .git and secrets out of the
# context (BuildKit, the default builder, reads it; the legacy builder does not).
#
# The builder stage runs the same two scripts as CI (.ci/run), so the image is built
# with CI's packages and CI's CMake options; tests/deploy checks that they stay so.

# ---------------------------------------------------------------------------------
FROM debian:bookworm AS builder

WORKDIR /src
# Dependencies first: this layer is reused until the package list changes.
COPY deploy/install-deps.sh deploy/install-deps.sh
RUN bash deploy/install-deps.sh && rm -rf /var/lib/apt/lists/*

COPY . .
RUN bash deploy/build.sh build

# ---------------------------------------------------------------------------------
FROM debian:bookworm-slim AS runtime

# Shared libraries the two binaries link against, as Debian bookworm runtime
# packages (the -dev packages of deploy/install-deps.sh without headers and tools).
RUN apt-get update -q \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
      libgrpc++1.51 libgrpc29 libprotobuf32 \
      libcholmod3 libsuitesparseconfig5 libopenblas0-pthread \
      libspdlog1.10 libfmt9 libpng16-16 libgomp1 \
 && rm -rf /var/lib/apt/lists/*

# Fixed ids so volumes, Kubernetes securityContext and file ownership agree.
RUN groupadd --gid 10001 modalfold \
 && useradd --uid 10001 --gid 10001 --no-create-home --home-dir /var/lib/modalfold \
      --shell /usr/sbin/nologin modalfold \
 && install -d -o 10001 -g 10001 -m 0750 /var/lib/modalfold

COPY --from=builder /src/build/server/modalfoldd /src/build/client/modalfold /usr/local/bin/

# Fail the image build, not the first start, when a runtime library is missing above.
RUN ! ldd /usr/local/bin/modalfoldd /usr/local/bin/modalfold | grep 'not found'

# Numeric, so that Kubernetes can verify runAsNonRoot without a user database.
USER 10001:10001
EXPOSE 50051
VOLUME /var/lib/modalfold

# TLS and a token by default: the daemon reads them from /run/secrets/modalfold/, the
# files of deploy/make-secrets.sh (token, tls.crt, tls.key, ca.crt), e.g.
#   bash deploy/make-secrets.sh && sudo chown -R 10001:10001 deploy/secrets
#   docker run -v "$PWD/deploy/secrets:/run/secrets/modalfold:ro" -p 127.0.0.1:50051:50051 modalfold:dev
# Without them it does not start. The HEALTHCHECK asks the health port, inside the
# container only (--health-listen 127.0.0.1:50052: health alone, plaintext, no token).
HEALTHCHECK --interval=30s --timeout=5s --start-period=30s --retries=3 \
  CMD ["modalfold", "health", "--server", "127.0.0.1:50052"]

# Container defaults; further flags (--workers, --auth-tokens, ...) are appended
# by `docker run IMAGE ...` or compose's `command:`. Kubernetes replaces the whole
# command line from its ConfigMap (deploy/k8s/statefulset.yaml).
ENTRYPOINT ["modalfoldd", "--listen", "0.0.0.0:50051", "--health-listen", "127.0.0.1:50052", \
            "--data-dir", "/var/lib/modalfold", \
            "--auth-token-file", "/run/secrets/modalfold/token", \
            "--tls-cert", "/run/secrets/modalfold/tls.crt", "--tls-key", "/run/secrets/modalfold/tls.key"]

# The daemon's command line, one key per flag (key = flag name without "--").
# statefulset.yaml turns each key into "--KEY VALUE"; tests/deploy checks that every
# key is a flag modalfoldd knows and starts the daemon with exactly these flags.
# Pods read these at start: after an edit, `kubectl -n modalfold rollout restart
# statefulset/modalfoldd`.
apiVersion: v1
kind: ConfigMap
metadata:
  name: modalfoldd-flags
  labels:
    app.kubernetes.io/name: modalfoldd
    app.kubernetes.io/part-of: modalfold
data:
  listen: "0.0.0.0:50051"
  # Health alone, plaintext and without a token (requests up to 4 KiB): for the probes and
  # for Envoy's health checks, which hold no token. On the pod's address for Envoy.
  health-listen: "0.0.0.0:50052"
  data-dir: /var/lib/modalfold
  # One job per core of the pod's CPU limit (statefulset.yaml).
  workers: "2"
  max-sessions: "8"
  max-vertices: "20000"
  # The computations' memory budget (docs/operations.md): the pod's 2 GiB limit less room
  # for the sessions, gRPC's buffers and the allocator.
  max-memory: 1536M
  max-queued-jobs: "16"
  session-ttl: 24h
  log-level: info
  # The Secrets of deploy/kustomization.yaml, projected into one directory.
  auth-token-file: /run/secrets/modalfold/token
  tls-cert: /run/secrets/modalfold/tls.crt
  tls-key: /run/secrets/modalfold/tls.key

# modalfoldd replicas. A StatefulSet, because each replica owns the sessions stored
# on its own volume: modalfoldd-N always gets data-modalfoldd-N back and reloads its
# sessions from it when it restarts. Sessions are not replicated between replicas.
#
# Scaling: the replica count must match the endpoint list of deploy/envoy/envoy.yaml
# (tests/deploy checks it). Changing it moves part of the session-id hash ring to
# other replicas, whose volumes lack those sessions; see deploy/README.md.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: modalfoldd
  labels:
    app.kubernetes.io/name: modalfoldd
    app.kubernetes.io/part-of: modalfold
spec:
  serviceName: modalfoldd-headless
  replicas: 3
  # Replicas are independent shards: start and replace them in parallel.
  podManagementPolicy: Parallel
  updateStrategy:
    type: RollingUpdate
  # Keep the volumes on scale-down so that scaling back up brings the sessions back.
  persistentVolumeClaimRetentionPolicy:
    whenDeleted: Retain
    whenScaled: Retain
  selector:
    matchLabels:
      app.kubernetes.io/name: modalfoldd
  template:
    metadata:
      labels:
        app.kubernetes.io/name: modalfoldd
        app.kubernetes.io/part-of: modalfold
    spec:
      automountServiceAccountToken: false
      # SIGTERM starts the daemon's graceful shutdown; SIGKILL follows after this.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        fsGroupChangePolicy: OnRootMismatch
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: modalfoldd
          image: modalfold:dev
          imagePullPolicy: IfNotPresent
          # The whole command line comes from the ConfigMap (configmap.yaml).
          command: ["modalfoldd"]
          args:
            - --listen
            - $(MODALFOLD_LISTEN)
            - --health-listen
            - $(MODALFOLD_HEALTH_LISTEN)
            - --data-dir
            - $(MODALFOLD_DATA_DIR)
            - --workers
            - $(MODALFOLD_WORKERS)
            - --max-sessions
            - $(MODALFOLD_MAX_SESSIONS)
            - --max-vertices
            - $(MODALFOLD_MAX_VERTICES)
            - --max-memory
            - $(MODALFOLD_MAX_MEMORY)
            - --max-queued-jobs
            - $(MODALFOLD_MAX_QUEUED_JOBS)
            - --session-ttl
            - $(MODALFOLD_SESSION_TTL)
            - --log-level
            - $(MODALFOLD_LOG_LEVEL)
            - --auth-token-file
            - $(MODALFOLD_AUTH_TOKEN_FILE)
            - --tls-cert
            - $(MODALFOLD_TLS_CERT)
            - --tls-key
            - $(MODALFOLD_TLS_KEY)
          env:
            - name: MODALFOLD_LISTEN
              valueFrom: {configMapKeyRef: {name: modalfoldd-flags, key: listen}}
            - name: MODALFOLD_HEALTH_LISTEN
              valueFrom: {configMapKeyRef: {name: modalfoldd-flags, key: health-listen}}
            - name: MODALFOLD_DATA_DIR
              valueFrom: {configMapKeyRef: {name: modalfoldd-flags, key: data-dir}}
            - name: MODALFOLD_WORKERS
              valueFrom: {configMapKeyRef: {name: modalfoldd-flags, key: workers}}
            - name: MODALFOLD_MAX_SESSIONS
              valueFrom: {configMapKeyRef: {name: modalfoldd-flags, key: max-sessions}}
            - name: MODALFOLD_MAX_VERTICES
              valueFrom: {configMapKeyRef: {name: modalfoldd-flags, key: max-vertices}}
            - name: MODALFOLD_MAX_MEMORY
              valueFrom: {configMapKeyRef: {name: modalfoldd-flags, key: max-memory}}
            - name: MODALFOLD_MAX_QUEUED_JOBS
              valueFrom: {configMapKeyRef: {name: modalfoldd-flags, key: max-queued-jobs}}
            - name: MODALFOLD_SESSION_TTL
              valueFrom: {configMapKeyRef: {name: modalfoldd-flags, key: session-ttl}}
            - name: MODALFOLD_LOG_LEVEL
              valueFrom: {configMapKeyRef: {name: modalfoldd-flags, key: log-level}}
            - name: MODALFOLD_AUTH_TOKEN_FILE
              valueFrom: {configMapKeyRef: {name: modalfoldd-flags, key: auth-token-file}}
            - name: MODALFOLD_TLS_CERT
              valueFrom: {configMapKeyRef: {name: modalfoldd-flags, key: tls-cert}}
            - name: MODALFOLD_TLS_KEY
              valueFrom: {configMapKeyRef: {name: modalfoldd-flags, key: tls-key}}
            # OpenMP and OpenBLAS size their thread pools from the node's cores, not from
            # the CPU limit; with one thread each, `workers` jobs fill the limit exactly.
            - name: OMP_NUM_THREADS
              value: "1"
            - name: OPENBLAS_NUM_THREADS
              value: "1"
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: health
              containerPort: 50052
              protocol: TCP
          # The probes run the image's CLI against the health port (--health-listen): health
          # alone, plaintext, no token. The main port serves TLS and wants a token for
          # every call, health included.
          startupProbe:
            # Reloading many sessions from the volume may take a while after a restart.
            exec:
              command: ["modalfold", "health", "--server", "127.0.0.1:50052"]
            periodSeconds: 5
            timeoutSeconds: 5
            failureThreshold: 36
          livenessProbe:
            exec:
              command: ["modalfold", "health", "--server", "127.0.0.1:50052"]
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          readinessProbe:
            exec:
              command: ["modalfold", "health", "--server", "127.0.0.1:50052",
                        "--service", "modalfold.v1.ModalFold"]
            periodSeconds: 5
            timeoutSeconds: 3
            failureThreshold: 2
          # Starting point: 2 cores / 2 GiB per replica, meant to be sized from the
          # benchmark figures in the project's closing notes; those figures were not yet
          # written when this was set, so revisit it with them (deploy/README.md,
          # "Sizing"). Requests equal limits (Guaranteed QoS): the node reserves all
          # that a replica may use, so a busy neighbour cannot starve its solver.
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
            limits:
              cpu: "2"
              memory: 2Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: data
              mountPath: /var/lib/modalfold
            - name: secrets
              mountPath: /run/secrets/modalfold
              readOnly: true
            - name: tmp
              mountPath: /tmp
      volumes:
        # token, tls.crt, tls.key, ca.crt in one directory, from the two Secrets that
        # deploy/kustomization.yaml generates from deploy/make-secrets.sh's files.
        - name: secrets
          projected:
            # Owned by root, group fsGroup (10001): group-readable only.
            defaultMode: 0440
            sources:
              - secret:
                  name: modalfoldd-token
              - secret:
                  name: modalfold-tls
        - name: tmp
          emptyDir:
            medium: Memory
            sizeLimit: 64Mi
  volumeClaimTemplates:
    - metadata:
        name: data
        labels:
          app.kubernetes.io/name: modalfoldd
          app.kubernetes.io/part-of: modalfold
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests:
            storage: 10Gi

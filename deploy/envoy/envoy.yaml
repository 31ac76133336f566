# Envoy in front of the modalfoldd replicas: every call that carries the gRPC metadata
# key x-modalfold-session is sent to the replica owning that session, chosen by a
# consistent hash (ring hash) of the session id. Clients connect to Envoy exactly as
# they would to one daemon (TLS, port 50051, a bearer token): Envoy terminates TLS with the
# certificate of deploy/make-secrets.sh and opens TLS again to the daemons, checking that
# they present a certificate of the same CA for a pod name of the headless Service. The
# token passes through; the daemons check it.
#
# Files (Kubernetes mounts the Secret modalfold-tls there): /etc/envoy-tls/tls.crt,
# tls.key, ca.crt. Outside Kubernetes put deploy/secrets/ there, or edit the paths.
#
# Placement caveat, see deploy/README.md "Scale-out": a call without the header
# (Health, reflection, and CreateSession unless the client sends the id it wants in
# the header) carries no hash and goes to a random replica.
#
# Runs as deploy/envoy/deployment.yaml in Kubernetes; the endpoints below are the
# StatefulSet's stable pod names (deploy/k8s/), one per replica. tests/deploy checks
# that they match the replica count, the headless Service and the namespace.
admin:
  address:
    socket_address: {address: 127.0.0.1, port_value: 9901}

static_resources:
  listeners:
    - name: modalfold_grpc
      address:
        socket_address: {address: 0.0.0.0, port_value: 50051}
      filter_chains:
        - transport_socket:
            name: envoy.transport_sockets.tls
            typed_config:
              "@type": type.googleapis.com/envoy.extensions.transport_sockets.tls.v3.DownstreamTlsContext
              common_tls_context:
                alpn_protocols: ["h2"]
                tls_certificates:
                  - certificate_chain: {filename: /etc/envoy-tls/tls.crt}
                    private_key: {filename: /etc/envoy-tls/tls.key}
          filters:
            - name: envoy.filters.network.http_connection_manager
              typed_config:
                "@type": type.googleapis.com/envoy.extensions.filters.network.http_connection_manager.v3.HttpConnectionManager
                stat_prefix: modalfold_grpc
                codec_type: AUTO
                # A queued job's stream may stay quiet for a long time; the client's
                # deadline, not Envoy, decides when it has waited enough.
                stream_idle_timeout: 3600s
                access_log:
                  - name: envoy.access_loggers.stdout
                    typed_config:
                      "@type": type.googleapis.com/envoy.extensions.access_loggers.stream.v3.StdoutAccessLog
                      log_format:
                        text_format_source:
                          inline_string: "[%START_TIME%] %REQ(:PATH)% session=%REQ(X-MODALFOLD-SESSION)% upstream=%UPSTREAM_HOST% grpc-status=%GRPC_STATUS% %DURATION%ms\n"
                route_config:
                  name: modalfold
                  virtual_hosts:
                    - name: modalfold
                      domains: ["*"]
                      routes:
                        - match:
                            prefix: "/"
                            grpc: {}
                          route:
                            cluster: modalfoldd
                            # Streaming calls run as long as their job: no route timeout;
                            # the client's grpc-timeout (its deadline) applies as sent.
                            timeout: 0s
                            max_stream_duration:
                              grpc_timeout_header_max: 0s
                            hash_policy:
                              - header:
                                  header_name: x-modalfold-session
                http_filters:
                  - name: envoy.filters.http.router
                    typed_config:
                      "@type": type.googleapis.com/envoy.extensions.filters.http.router.v3.Router

  clusters:
    - name: modalfoldd
      type: STRICT_DNS
      dns_lookup_family: V4_ONLY
      connect_timeout: 2s
      lb_policy: RING_HASH
      ring_hash_lb_config:
        minimum_ring_size: 1024
      common_lb_config:
        # Hash on the pod's DNS name, not its IP: a restarted pod has a new IP but
        # keeps its place on the ring, so its sessions come back to it.
        consistent_hashing_lb_config:
          use_hostname_for_hashing: true
        # Sessions live on one replica only. Moving an unhealthy replica's sessions to
        # a neighbour would only turn UNAVAILABLE into NOT_FOUND (or, for a retried
        # CreateSession, into a second copy of the id on another replica). A threshold
        # of 100% keeps every host on the ring: calls to a dead replica fail fast with
        # UNAVAILABLE, which clients retry with backoff until it is back. The health
        # checks below still drive Envoy's stats and the admin view.
        healthy_panic_threshold:
          value: 100.0
      typed_extension_protocol_options:
        envoy.extensions.upstreams.http.v3.HttpProtocolOptions:
          "@type": type.googleapis.com/envoy.extensions.upstreams.http.v3.HttpProtocolOptions
          # HTTP/2 over TLS to the daemons. No connection_keepalive: gRPC servers close
          # connections that ping more often than every 5 minutes without calls.
          explicit_http_config:
            http2_protocol_options: {}
      # The daemons serve TLS only (and refuse plaintext): verify them against the CA.
      # Health checks go elsewhere: see transport_socket_matches below.
      transport_socket:
        name: envoy.transport_sockets.tls
        typed_config:
          "@type": type.googleapis.com/envoy.extensions.transport_sockets.tls.v3.UpstreamTlsContext
          common_tls_context:
            alpn_protocols: ["h2"]
            validation_context:
              trusted_ca: {filename: /etc/envoy-tls/ca.crt}
              match_typed_subject_alt_names:
                - san_type: DNS
                  matcher: {suffix: ".modalfoldd-headless.modalfold.svc.cluster.local"}
      # Health checks ask each daemon's health port (--health-listen 0.0.0.0:50052 in
      # deploy/k8s/configmap.yaml): health alone, plaintext, no token, which Envoy does not
      # hold. The main port wants a token for every call, health included.
      transport_socket_matches:
        - name: health-plaintext
          match: {modalfold-health: plaintext}
          transport_socket:
            name: envoy.transport_sockets.raw_buffer
            typed_config:
              "@type": type.googleapis.com/envoy.extensions.transport_sockets.raw_buffer.v3.RawBuffer
      health_checks:
        - timeout: 2s
          interval: 5s
          unhealthy_threshold: 2
          healthy_threshold: 1
          transport_socket_match_criteria: {modalfold-health: plaintext}
          grpc_health_check:
            service_name: modalfold.v1.ModalFold
      load_assignment:
        cluster_name: modalfoldd
        endpoints:
          - lb_endpoints:
              - endpoint:
                  address:
                    socket_address:
                      address: modalfoldd-0.modalfoldd-headless.modalfold.svc.cluster.local
                      port_value: 50051
                  health_check_config: {port_value: 50052}
              - endpoint:
                  address:
                    socket_address:
                      address: modalfoldd-1.modalfoldd-headless.modalfold.svc.cluster.local
                      port_value: 50051
                  health_check_config: {port_value: 50052}
              - endpoint:
                  address:
                    socket_address:
                      address: modalfoldd-2.modalfoldd-headless.modalfold.svc.cluster.local
                      port_value: 50051
                  health_check_config: {port_value: 50052}

# Headless: gives each replica a stable DNS name,
#   modalfoldd-<ordinal>.modalfoldd-headless.modalfold.svc.cluster.local,
# which deploy/envoy/envoy.yaml lists as its upstream hosts. Not-ready pods stay in
# DNS so that Envoy keeps a restarting replica on its hash ring (its sessions answer
# UNAVAILABLE until it is back, instead of being sent to a replica that lacks them).
apiVersion: v1
kind: Service
metadata:
  name: modalfoldd-headless
  labels:
    app.kubernetes.io/name: modalfoldd
    app.kubernetes.io/part-of: modalfold
spec:
  clusterIP: None
  publishNotReadyAddresses: true
  selector:
    app.kubernetes.io/name: modalfoldd
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
---
# What clients connect to: modalfold.modalfold.svc.cluster.local:50051, over TLS (Envoy
# presents the certificate of deploy/make-secrets.sh; clients pass --tls-ca ca.crt). It fronts the
# Envoy pods (deploy/envoy/), which send every call of a session to the replica that
# holds it. Pointing it straight at the daemon pods is only correct with replicas: 1.
apiVersion: v1
kind: Service
metadata:
  name: modalfold
  labels:
    app.kubernetes.io/name: modalfold-envoy
    app.kubernetes.io/part-of: modalfold
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: modalfold-envoy
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP

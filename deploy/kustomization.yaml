# kubectl apply -k deploy      (after `bash deploy/make-secrets.sh`)
#
# The whole deployment (deploy/k8s, which includes deploy/envoy) plus its Secrets, made from
# the files deploy/make-secrets.sh writes to deploy/secrets/ (git-ignored). No manifest holds
# a secret: without those files this kustomization does not render at all.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: modalfold
resources:
  - k8s
secretGenerator:
  # Mounted with modalfold-tls into /run/secrets/modalfold of every daemon.
  - name: modalfoldd-token
    files:
      - token=secrets/token
  # The daemons' and Envoy's certificate (one certificate names both) and the CA that
  # signed it, which Envoy and the probes trust.
  - name: modalfold-tls
    type: kubernetes.io/tls
    files:
      - tls.crt=secrets/tls.crt
      - tls.key=secrets/tls.key
      - ca.crt=secrets/ca.crt

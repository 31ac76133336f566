# Daemon replicas, their Services and flags, and the Envoy front (deploy/envoy/).
# Applied through deploy/kustomization.yaml (`kubectl apply -k deploy`), which adds the
# Secrets these reference (modalfoldd-token, modalfold-tls) from deploy/make-secrets.sh.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: modalfold
resources:
  - namespace.yaml
  - configmap.yaml
  - statefulset.yaml
  - services.yaml
  - pdb.yaml
  - ../envoy
# Point at the registry that holds the image built from deploy/Dockerfile, e.g.
#   kustomize edit set image modalfold=registry.example.org/modalfold:0.1.0
images:
  - name: modalfold
    newTag: dev

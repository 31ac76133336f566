#!/usr/bin/env bash
# Generates the secrets every shipped setup runs with, at deploy time (never committed):
#
#   DIR/token            bearer token, 256 random bits (hex)  -> --auth-token-file
#   DIR/ca.crt, ca.key   a private certificate authority (clients trust ca.crt)
#   DIR/tls.crt, tls.key the daemon's certificate, signed by that CA -> --tls-cert/--tls-key
#
# Usage: bash deploy/make-secrets.sh [--force] [DIR]      (DIR defaults to deploy/secrets)
#
# The certificate names localhost, 127.0.0.1, the Compose service (modalfoldd), the
# Kubernetes Services (modalfold, modalfold.modalfold.svc[.cluster.local]) and every
# StatefulSet pod (*.modalfoldd-headless.modalfold.svc.cluster.local); add names with
# MODALFOLD_TLS_SANS="DNS:fold.example.org,IP:10.0.0.5". Existing secrets are kept
# unless --force is given (rotating them logs every client out). Needs openssl
# (deploy/install-deps.sh installs it).
set -euo pipefail

force=0
if [ "${1:-}" = "--force" ]; then
  force=1
  shift
fi
dir="${1:-$(dirname "$0")/secrets}"
# Days a certificate stays valid: about two years, then run this again with --force.
days=825

command -v openssl >/dev/null || { echo "make-secrets: openssl not found (deploy/install-deps.sh)" >&2; exit 2; }
if [ -e "$dir/token" ] && [ "$force" -ne 1 ]; then
  echo "make-secrets: $dir already holds secrets; keeping them (--force replaces them)" >&2
  exit 0
fi

umask 077
mkdir -p "$dir"
work="$(mktemp -d "$dir/.make-secrets.XXXXXX")"
trap 'rm -rf "$work"' EXIT

openssl rand -hex 32 > "$work/token"

openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days "$days" -subj "/CN=modalfold private CA" \
  -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign" \
  -keyout "$work/ca.key" -out "$work/ca.crt" 2>/dev/null

sans="DNS:localhost,IP:127.0.0.1,DNS:modalfoldd,DNS:modalfold,DNS:modalfold.modalfold.svc"
sans="$sans,DNS:modalfold.modalfold.svc.cluster.local,DNS:*.modalfoldd-headless.modalfold.svc.cluster.local"
if [ -n "${MODALFOLD_TLS_SANS:-}" ]; then sans="$sans,$MODALFOLD_TLS_SANS"; fi
cat > "$work/server.ext" <<EXT
basicConstraints=critical,CA:FALSE
keyUsage=critical,digitalSignature,keyEncipherment
extendedKeyUsage=serverAuth
subjectAltName=$sans
EXT
openssl req -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -subj "/CN=modalfoldd" \
  -keyout "$work/tls.key" -out "$work/server.csr" 2>/dev/null
openssl x509 -req -in "$work/server.csr" -CA "$work/ca.crt" -CAkey "$work/ca.key" \
  -CAcreateserial -days "$days" -extfile "$work/server.ext" -out "$work/tls.crt" 2>/dev/null
openssl verify -CAfile "$work/ca.crt" "$work/tls.crt" >/dev/null

# The daemon's user reads the token and key; the certificates are public.
chmod 600 "$work/token" "$work/tls.key" "$work/ca.key"
chmod 644 "$work/tls.crt" "$work/ca.crt"
for file in token ca.crt ca.key tls.crt tls.key; do mv -f "$work/$file" "$dir/$file"; done
echo "make-secrets: wrote $dir/{token,ca.crt,ca.key,tls.crt,tls.key}"

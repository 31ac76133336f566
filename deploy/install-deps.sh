#!/usr/bin/env bash
# Installs every Debian package modalfold needs to build, test and run.
# Used by README.md, .ci/run and deploy/Dockerfile alike: one list, one place.
# Idempotent and non-interactive.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libeigen3-dev libspectra-dev
  libsuitesparse-dev libopenblas-dev
  libprotobuf-dev protobuf-compiler
  libgrpc++-dev protobuf-compiler-grpc
  libspdlog-dev libfmt-dev
  libgtest-dev
  libcli11-dev nlohmann-json3-dev libpng-dev
  python3 python3-yaml
  openssl  # the TLS tests generate their certificates with it
  # tests/grpc calls the daemon through server reflection as a generic gRPC client would,
  # with none of our generated code; the Python client (client/python) uses the same gRPC and
  # protobuf runtimes for its stubs (grpc_python_plugin comes with protobuf-compiler-grpc), and
  # numpy for its arrays (grpcurl, the usual generic tool, is not packaged by Debian).
  python3-grpcio python3-protobuf python3-numpy
  # The report's browser test: a real Chromium, driven through its DevTools protocol.
  chromium python3-websocket
  # deploy/sanitize.sh and deploy/fuzz.sh: clang with its sanitizer and libFuzzer runtimes
  # (libclang-rt-dev) and its OpenMP runtime (libomp-dev: clang's -fopenmp links libomp)
  clang libclang-rt-dev libomp-dev
  # The style check (ctest style_clang_format, deploy/format-check.sh) against .clang-format:
  # Debian's clang-format, the same release as its clang.
  clang-format
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"

#!/usr/bin/env bash
# ThreadSanitizer run of the service's tests (server and client areas: the daemon's worker
# pool, job runner, session store, streaming calls and the client against it). Configures
# its own tree with MODALFOLD_TSAN=ON, so it never mixes with the normal build, builds the
# tests there and runs them; any data race reported by TSAN fails the run.
#
# Usage: bash deploy/tsan.sh [BUILD_DIR]
#   BUILD_DIR  build tree, relative to the repository root or absolute (default: build-tsan)
# Needs the packages of deploy/install-deps.sh. Not a CI step (README.md says why). The tree is
# built at -O1, what TSAN's documentation recommends (here 23 CPU-minutes against 26 at -O3).
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${1:-build-tsan}"

cd "${repo_root}"
cmake -S . -B "${build_dir}" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
  -DMODALFOLD_WERROR=ON -DMODALFOLD_TSAN=ON -DMODALFOLD_BUILD_BENCHMARKS=OFF -DMODALFOLD_TEST_AREAS="server;client"
cmake --build "${build_dir}" -j2

# halt_on_error: the first race fails its test. Debian's gRPC, Abseil, protobuf and spdlog
# are not instrumented: ignore_noninstrumented_modules drops the memory accesses their code
# makes through TSAN's interceptors (memcpy, new/delete), whose synchronisation TSAN cannot
# see, and deploy/tsan.supp names the few library frames that still show (each a library
# internal, never a modalfold frame). Debian's libgomp is not instrumented either, so its
# thread pool would make TSAN report the core's parallel assembly falsely; one OpenMP
# thread keeps the core sequential (no test depends on the thread count).
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 ignore_noninstrumented_modules=1 suppressions=${repo_root}/deploy/tsan.supp ${TSAN_OPTIONS:-}"
export OMP_NUM_THREADS=1
ctest --test-dir "${build_dir}" --output-on-failure -j2

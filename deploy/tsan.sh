#!/usr/bin/env bash
# ThreadSanitizer runs of the service's concurrency, in a tree of their own (MODALFOLD_TSAN=ON,
# built at -O1 as TSAN's documentation recommends), so they never mix with the normal build.
#
# Usage: bash deploy/tsan.sh [--runtime] [BUILD_DIR]
#   --runtime  only the server's runtime (worker pool, job runner, event queue, durable
#              files: server_runtime_test, which links neither core nor gRPC). Minutes, and
#              every frame it runs is instrumented, so reports are deterministic: the CI step
#              (README's test command).
#   (default)  the server and client test areas whole: the daemon's streaming calls, session
#              store and the client against it, over Debian's uninstrumented gRPC. About 23
#              CPU-minutes to build; a manual check (README.md says why it is not in CI).
#   BUILD_DIR  build tree, relative to the repository root or absolute (default: build-tsan,
#              build-tsan-runtime with --runtime)
# Needs the packages of deploy/install-deps.sh. Any data race reported fails the run.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
runtime_only=0
if [[ "${1:-}" == "--runtime" ]]; then
  runtime_only=1
  shift
fi
if (( runtime_only )); then
  build_dir="${1:-build-tsan-runtime}"
  test_areas="server"
else
  build_dir="${1:-build-tsan}"
  test_areas="server;client"
fi

cd "${repo_root}"
cmake -S . -B "${build_dir}" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
  -DMODALFOLD_WERROR=ON -DMODALFOLD_TSAN=ON -DMODALFOLD_BUILD_BENCHMARKS=OFF -DMODALFOLD_TEST_AREAS="${test_areas}"
if (( runtime_only )); then
  cmake --build "${build_dir}" -j2 --target server_runtime_test
else
  cmake --build "${build_dir}" -j2
fi

# halt_on_error: the first race fails its test. Debian's gRPC, Abseil, protobuf and spdlog
# are not instrumented: ignore_noninstrumented_modules drops the memory accesses their code
# makes through TSAN's interceptors (memcpy, new/delete), whose synchronisation TSAN cannot
# see, and deploy/tsan.supp names the few library frames that still show (each a library
# internal, never a modalfold frame). Debian's libgomp is not instrumented either, so its
# thread pool would make TSAN report the core's parallel assembly falsely; one OpenMP
# thread keeps the core sequential (no test depends on the thread count).
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 ignore_noninstrumented_modules=1 suppressions=${repo_root}/deploy/tsan.supp ${TSAN_OPTIONS:-}"
export OMP_NUM_THREADS=1
if (( runtime_only )); then
  # The one binary this mode builds (the tree also knows server_test, not built here).
  "${build_dir}/tests/server/server_runtime_test"
else
  ctest --test-dir "${build_dir}" --output-on-failure -j2
fi

#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer: test areas of the normal build, built
# instrumented in a tree of their own (deploy/sanitizer-build.sh: clang, -O1 -g, every UB
# report fatal) and run there. Any report fails its test, so it fails the run.
#
# Usage: bash deploy/sanitize.sh [BUILD_DIR]
#   BUILD_DIR  build tree, relative to the repository root or absolute (default build-asan);
#              it also holds the fuzz targets, which deploy/fuzz.sh can run from it
# Every test area of the normal build but install: its check builds a consumer project
# against the installed static libraries with the consumer's own flags, which cannot link
# instrumented objects (a packaging check, run by the normal build). The libraries of every
# layer are built instrumented, for the fuzz targets too.
# Needs the packages of deploy/install-deps.sh.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${1:-build-asan}"
cd "${repo_root}"

[[ "${build_dir}" = /* ]] || build_dir="${repo_root}/${build_dir}"
read -r load_at_start _ < /proc/loadavg
scope="${build_dir#"${repo_root}"/}"

# shellcheck source=deploy/sanitizer-build.sh
source "${repo_root}/deploy/sanitizer-build.sh"
configure_sanitizer_tree "${build_dir}" -UMODALFOLD_TEST_AREAS -DMODALFOLD_TEST_AREAS_SKIPPED=install
# Each step timed by bash (wall, and user + sys of every process it ran: the CPU figure does
# not depend on what else the machine runs); sanitize_report.py writes both into
# docs/reliability.md.
TIMEFORMAT='%R %U %S'
{ time cmake --build "${build_dir}" -j2 2>&1 | tee "${build_dir}/sanitize-build.log"; } 2> "${build_dir}/sanitize-build.time"

# Debian's gRPC, protobuf, Abseil, CHOLMOD and OpenBLAS are not instrumented. ASan needs no
# help with them (it intercepts their allocations and checks every access our code makes);
# the suppression files name only frames inside those libraries, each with its reason.
export ASAN_OPTIONS="detect_leaks=1:check_initialization_order=1:strict_init_order=1:detect_odr_violation=1${ASAN_OPTIONS:+:${ASAN_OPTIONS}}"
export LSAN_OPTIONS="suppressions=${repo_root}/deploy/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:${LSAN_OPTIONS}}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=${repo_root}/deploy/ubsan.supp${UBSAN_OPTIONS:+:${UBSAN_OPTIONS}}"
# The tests' wall-clock bounds (their eventually() timeouts, client deadlines, elapsed-time
# bounds, server limits that must leave the work room: tests/support/time_scale.h) stretched by
# this factor: the instrumented code runs far slower than the normal build's. Measured on the
# 2-core machine at a load of 4-5, the server's computing tests took 23-34 times as long here
# as in the normal build (AStalledReader's 600-step fold: 3.5 s against 183 s); every bound
# keeps the margin it has in the normal build on top of the factor. A bound only waits that
# long when its test fails (the deadlines a test expects to pass are not scaled).
export MODALFOLD_TEST_TIME_SCALE="${MODALFOLD_TEST_TIME_SCALE:-30}"

# The only tests not run here, each because what it measures is not the program's under ASan:
#  * Admission.HostileRequestsAreRefused… (the hostile catalogue) caps the daemon's address
#    space with RLIMIT_AS (3 GiB); ASan reserves terabytes of shadow address space at start,
#    so the capped daemon cannot start at all; so does Admission.TheDefaultBudgetCounts…
#    (the default budget under the same cap).
#  * the tests that compare a process's peak RSS with a bound or with the server's estimate
#    of it (MemoryEstimate.*WithinTheEstimate, AuthBeforeBody.OverPlaintext...,
#    HealthPortMemory.ConcurrentOversizedRequests..., RestartMemory.*, soak_short's RSS
#    growth from the middle of its run to the end): ASan's redzones, freed-memory
#    quarantine and shadow pages are resident memory the bounds rightly do not count (a 60x60
#    solve: 312 MB of growth under ASan against the 79 MB estimate).
#  * RemoteClient.SameModesAsEmbedded asks a daemon process and an in-process server for bit-
#    identical modes. Under ASan, with other tests beside it, the daemon rarely returns one
#    fixed other result (the same numbers in the CI run of 2026-12-24 16:33 UTC and in a
#    reproduction: 1 of 150 runs beside two contact_test loops, then 0 of 1,690 more): its three
#    in-plane rigid eigenvalues 1.42e-14, 7.518e-12, 1.0800e-11 against 1.35e-12, 7.546e-12,
#    1.0900e-11, and mode 7's near-zero components, in their last bits. Those eigenvalues come
#    from a Rayleigh-Ritz step on the built rigid motions (core/modes/in_plane_rigid_modes.cpp:
#    Eigen only, no CHOLMOD or OpenBLAS arithmetic), so one of its inputs (the in-plane
#    stiffness, the rigid motions, the lumped mass) differed by round-off. Ruled out (runs
#    whose modes stayed bit-identical, docs/reliability.md): a thread count (both processes
#    run the job on 1 thread, OpenBLAS leased to 1, with Eigen's 2 OpenMP threads and the same
#    MXCSR, traced; OMP_NUM_THREADS and OMP_DYNAMIC change nothing), OpenBLAS's kernels (three
#    OPENBLAS_CORETYPEs give the same bits), alignment and heap layout (ASan redzones 16-2048,
#    no quarantine, fake stack frames) and uninitialised heap reads (any malloc fill byte). The
#    cause is not known; the normal build's run, which has never failed, keeps the test gating
#    there.
# Every other test runs, the wall-clock-bound ones under the time scale above.
not_under_asan='^(Admission\.HostileRequestsAreRefused[A-Za-z]*|RemoteClient\.SameModesAsEmbedded|Admission\.TheDefaultBudgetCounts[A-Za-z]*|MemoryEstimate\.[A-Za-z0-9]*WithinTheEstimate|AuthBeforeBody\.OverPlaintext[A-Za-z]*|HealthPortMemory\.ConcurrentOversized[A-Za-z]*|RestartMemory\.[A-Za-z]*|soak_short)$'
rm -f "${build_dir}/sanitize-ctest.time"
set +e
{ time ctest --test-dir "${build_dir}" --output-on-failure -j2 -E "${not_under_asan}" 2>&1 |
    tee "${build_dir}/sanitize-ctest.log"; } 2> "${build_dir}/sanitize-ctest.time"
ctest_status=$?
set -e
python3 "${repo_root}/deploy/sanitize_report.py" "${repo_root}/docs/reliability.md" "${scope}" \
  "${build_dir}/sanitize-build.log" "${build_dir}/sanitize-build.time" \
  "${build_dir}/sanitize-ctest.log" "${build_dir}/sanitize-ctest.time" "${load_at_start}"
exit "${ctest_status}"

#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer: test areas of the normal build, built
# instrumented in a tree of their own (deploy/sanitizer-build.sh: clang, -O1 -g, every UB
# report fatal) and run there. Any report fails its test, so it fails the run.
#
# Usage: bash deploy/sanitize.sh [--all] [BUILD_DIR]
#   (default)  the areas of default_areas below: every reader of files and scenes, the
#              element energies and the sheet model; the libraries of every layer are built
#              instrumented too, for the fuzz targets
#   --all      every test area of the normal build but install (see below): a CI step
#   BUILD_DIR  build tree, relative to the repository root or absolute (default build-asan);
#              it also holds the fuzz targets, which deploy/fuzz.sh can run from it
# Needs the packages of deploy/install-deps.sh.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
all_areas=0
if [[ "${1:-}" == "--all" ]]; then
  all_areas=1
  shift
fi
build_dir="${1:-build-asan}"
cd "${repo_root}"

# The default areas: the quick ones (mesh and scene have run clean under ASan + UBSan;
# energy and model are still to be run). The solver,
# modes, folding, contact, design, server and client areas wait for --all until the whole
# suite's instrumented run time is measured on idle cores (at -O1 with coverage a test can
# take 30 times its normal time, and CI's budget is 45 minutes).
readonly default_areas="mesh;energy;model;scene"

[[ "${build_dir}" = /* ]] || build_dir="${repo_root}/${build_dir}"
read -r load_at_start _ < /proc/loadavg
scope="${build_dir#"${repo_root}"/}"
(( all_areas )) && scope="--all ${scope}"

# shellcheck source=deploy/sanitizer-build.sh
source "${repo_root}/deploy/sanitizer-build.sh"
if (( all_areas )); then
  # Every area but install: its check builds a consumer project against the installed static
  # libraries with the consumer's own flags, which cannot link instrumented objects (it is a
  # packaging check, run by the normal build).
  configure_sanitizer_tree "${build_dir}" -UMODALFOLD_TEST_AREAS -DMODALFOLD_TEST_AREAS_SKIPPED=install
else
  configure_sanitizer_tree "${build_dir}" -DMODALFOLD_TEST_AREAS="${default_areas}" -DMODALFOLD_TEST_AREAS_SKIPPED=
fi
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

# The only tests not run here, each because what it measures is not the program's under ASan:
#  * Admission.HostileRequestsAreRefused… (the hostile catalogue) caps the daemon's address
#    space with RLIMIT_AS (3 GiB); ASan reserves terabytes of shadow address space at start,
#    so the capped daemon cannot start at all.
#  * MemoryEstimate.ModesOfA40x40SheetStayWithinTheEstimate and
#    MemoryEstimate.ASessionsSheetStaysWithinTheEstimate compare the peak RSS of a computation
#    with the server's estimate of it; ASan's redzones, freed-memory quarantine and shadow
#    pages are resident memory the estimate rightly does not count.
not_under_asan='^(Admission\.HostileRequestsAreRefused[A-Za-z]*|MemoryEstimate\.ModesOfA40x40SheetStayWithinTheEstimate|MemoryEstimate\.ASessionsSheetStaysWithinTheEstimate)$'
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

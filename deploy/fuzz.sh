#!/usr/bin/env bash
# Builds every libFuzzer target of tests/fuzz (clang, -fsanitize=fuzzer,address,undefined;
# deploy/sanitizer-build.sh) and runs each for SECONDS from its seeds in
# tests/fuzz/corpus/<target>/, two at a time (the machine's two cores). Any crash, leak, UB
# report, per-input timeout or input over the memory limit fails the run; the input that
# caused it is kept in BUILD_DIR/fuzz/<target>/artifacts/. The figures of the run (executions,
# coverage, corpus, crashes) replace the table between the markers in docs/reliability.md.
#
# Usage: bash deploy/fuzz.sh [SECONDS] [BUILD_DIR]
#   SECONDS    per target (default 30: the CI step)
#   BUILD_DIR  build tree, relative to the repository root or absolute (default build-fuzz;
#              CI passes build-asan, the tree deploy/sanitize.sh has just built, since both
#              scripts configure it the same way and the objects are the same)
#   FUZZ_TARGETS  (environment) a space-separated subset of the targets to build and run; the
#                 table keeps the other targets' rows from their last run
# A long run, as docs/reliability.md reports it: nice -n 19 bash deploy/fuzz.sh 600
# Needs the packages of deploy/install-deps.sh.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-30}"
build_dir="${2:-build-fuzz}"
cd "${repo_root}"
[[ "${build_dir}" = /* ]] || build_dir="${repo_root}/${build_dir}"

# Each target reads bytes from outside the process: files, the wire, a data dir (see the
# comment at the top of each tests/fuzz/<target>_fuzz.cpp).
targets=(obj_reader ply_reader scene_json wire_requests session_file job_file glb_inspect client_wire
         http2_request_meter)
if [[ -n "${FUZZ_TARGETS:-}" ]]; then
  read -r -a targets <<< "${FUZZ_TARGETS}"
fi
# One input may take at most this long (a hang is a bug) and the process at most this much
# memory (a reader that allocates what a header claims is a bug); both fail the run.
readonly input_timeout_seconds=10
readonly rss_limit_mb=2048

# shellcheck source=deploy/sanitizer-build.sh
source "${repo_root}/deploy/sanitizer-build.sh"
configure_sanitizer_tree "${build_dir}"
cmake --build "${build_dir}" -j2 --target "${targets[@]/#/fuzz_}"

# The stored-file targets write a data dir per input, and the daemon's durable writes fsync
# each file and its directory: on a disk that is most of an execution (the job_file target ran
# 4 inputs a second). In memory (tmpfs) fsync costs nothing and the code run is the same.
if [[ -z "${TMPDIR:-}" && -d /dev/shm && -w /dev/shm ]]; then
  export TMPDIR=/dev/shm
fi

# Leaks are reported (libFuzzer's -detect_leaks, on by default); a UB report aborts (built
# with -fno-sanitize-recover=undefined) and prints its stack.
export ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=1"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-}:print_stacktrace=1"

run_target() {
  local target="$1" work="${build_dir}/fuzz/$1"
  rm -rf "${work}/artifacts"
  mkdir -p "${work}/corpus" "${work}/artifacts"
  # New inputs go to the work corpus (first directory); the seeds in the repository are read only.
  # Timed (wall, user, sys): on a shared machine the executions per CPU-second, not per
  # second of wall time, say what a target costs.
  local TIMEFORMAT='%R %U %S'
  set +e
  { time "${build_dir}/tests/fuzz/fuzz_${target}" -max_total_time="${seconds}" -timeout="${input_timeout_seconds}" \
    -rss_limit_mb="${rss_limit_mb}" -print_final_stats=1 -artifact_prefix="${work}/artifacts/" \
    "${work}/corpus" "tests/fuzz/corpus/${target}" > "${work}/log" 2>&1; } 2> "${work}/time"
  echo $? > "${work}/exit_code"
  set -e
}

for (( i = 0; i < ${#targets[@]}; i += 2 )); do
  for target in "${targets[@]:i:2}"; do
    echo "fuzz: ${target} for ${seconds} s"
    run_target "${target}" &
  done
  wait
done

python3 "${repo_root}/deploy/fuzz_report.py" "${build_dir}/fuzz" "${seconds}" "${repo_root}/docs/reliability.md" "${targets[@]}"

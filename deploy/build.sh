#!/usr/bin/env bash
# Configures and builds modalfold with the options CI uses. This is the one place
# those options live: .ci/run and deploy/Dockerfile both call this script, so the
# image holds the very binaries that CI tested.
#
# Usage: bash deploy/build.sh [BUILD_DIR]
#   BUILD_DIR  build tree, relative to the repository root or absolute (default: build)
# Needs the packages of deploy/install-deps.sh.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${1:-build}"

cd "${repo_root}"
# A unity build (CMake batches of a target's sources compiled as one file): the headers and
# Eigen templates our small files share are then parsed and instantiated once per batch. A
# cold build took 1,082 CPU-s (user + sys) against about 1,820 s summed over the steps of a
# file-by-file one (the last fresh-clone CI run, docs/reliability.md); that pays for the
# sanitizer step's contact and folding tests.
# The sources keep to the rules this needs (style_unity_names). While iterating on a few
# files, a tree of your own without -DCMAKE_UNITY_BUILD=ON rebuilds less per change.
cmake -S . -B "${build_dir}" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMODALFOLD_WERROR=ON -DCMAKE_UNITY_BUILD=ON
cmake --build "${build_dir}" -j2

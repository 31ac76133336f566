#!/usr/bin/env bash
# Checks that every C++ source of the repository matches .clang-format (run by ctest as
# style_clang_format). With --fix it formats them instead.
#   deploy/format-check.sh [--fix] [REPO]
set -euo pipefail

fix=0
if [[ "${1:-}" == "--fix" ]]; then
  fix=1
  shift
fi
repo="$(cd "${1:-$(dirname "$0")/..}" && pwd)"
cd "$repo"

if ! command -v clang-format > /dev/null; then
  echo "format-check: clang-format not found (deploy/install-deps.sh installs it)" >&2
  exit 2
fi

# Tracked files when this is a git checkout, so build trees and worktrees are never read.
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  mapfile -t files < <(git ls-files -- '*.cpp' '*.h' '*.cc')
else
  mapfile -t files < <(find core scene server client tests bench -name '*.cpp' -o -name '*.h' -o -name '*.cc' | sort)
fi

if ((fix)); then
  printf '%s\0' "${files[@]}" | xargs -0 clang-format -i
  exit 0
fi
report="$(mktemp)"
trap 'rm -f "$report"' EXIT
if ! printf '%s\0' "${files[@]}" | xargs -0 clang-format --dry-run --Werror 2> "$report"; then
  grep -oE '^[^:[:space:]]+\.(cpp|h|cc):[0-9]+:[0-9]+: error' "$report" | cut -d: -f1 | sort -u | head -50 >&2
  echo "format-check: the files above differ from .clang-format; run deploy/format-check.sh --fix" >&2
  exit 1
fi
echo "format-check: ${#files[@]} files match .clang-format"

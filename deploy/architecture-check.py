#!/usr/bin/env python3
"""Checks that docs/architecture.md maps the whole code (run by ctest as style_architecture_map).

Every tracked source file under core/, scene/, server/, client/ and bench/ must be named in
docs/architecture.md (by its name without the ending: `sheet` names sheet.h and sheet.cpp),
and no tracked file may cite the model notes kept outside the repository (by their file name
or by a relative path up into the shared folder): docs/model.md is the one in the repository.

    deploy/architecture-check.py [REPO]

Exits 1 and lists what is missing or cited.
"""

import os
import re
import subprocess
import sys

MAPPED_FOLDERS = ("core", "scene", "server", "client", "bench")
SOURCE_ENDINGS = (".cpp", ".cc", ".h", ".py")
MAP = "docs/architecture.md"
# Spelled in two pieces so that this file does not match itself.
OUTSIDE_NOTES = re.compile("MODEL" + r"\.md|\.\./" + "shared")


def tracked(repo, *paths):
    return subprocess.run(
        ["git", "-C", repo, "ls-files", "--", *paths], check=True, capture_output=True, text=True
    ).stdout.split()


def main():
    repo = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    with open(os.path.join(repo, MAP), encoding="utf-8") as f:
        words = set(re.findall(r"[A-Za-z0-9_]+", f.read()))
    problems = []
    sources = [p for p in tracked(repo, *MAPPED_FOLDERS) if p.endswith(SOURCE_ENDINGS)]
    for path in sources:
        stem = os.path.splitext(os.path.basename(path))[0]
        if stem != "__init__" and stem not in words:
            problems.append(f"{path}: not named in {MAP}")
    for path in tracked(repo):
        full = os.path.join(repo, path)
        if os.path.islink(full) or not os.path.isfile(full):
            continue
        with open(full, encoding="utf-8", errors="replace") as f:
            for number, line in enumerate(f, 1):
                if OUTSIDE_NOTES.search(line):
                    problems.append(f"{path}:{number}: cites model notes outside the repository")
    for problem in problems:
        print(problem, file=sys.stderr)
    if problems:
        print(f"architecture-check: {len(problems)} problems; name each file in {MAP}, "
              "cite docs/model.md", file=sys.stderr)
        return 1
    print(f"architecture-check: {len(sources)} source files named in {MAP}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

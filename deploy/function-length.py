#!/usr/bin/env python3
"""Checks that no C++ function in the production code is longer than the limit (run by ctest as
style_function_length).

A function's length is the lines of its body, from the line of its opening brace to the line of
its closing brace. The scan matches braces after removing comments, string and character
literals and preprocessor lines; a brace at namespace or class scope whose head ends like a
function signature (a closing parenthesis, then qualifiers, a trailing return type or a
constructor's initialiser list) opens a function body. Lambdas and local classes count towards
the function that holds them.

    deploy/function-length.py [--max-lines N] [--list] [REPO]

Exits 1 and lists every longer function when there is one (2 when the scanner fails its own
self-test on a sample with known lengths); --list prints every function with its length,
longest first.
"""

import argparse
import os
import re
import subprocess
import sys

# The issue #27 rule: a function longer than this is split into named steps.
DEFAULT_MAX_LINES = 80
# Benches and tests are left out: a bench case and a test body read best as one script.
SCANNED_FOLDERS = ("core", "scene", "server", "client")
SOURCE_ENDINGS = (".cpp", ".cc", ".h")

SCOPE_KEYWORDS = re.compile(r"\b(namespace|class|struct|union|enum|extern)\b")
FUNCTION_HEAD_END = re.compile(
    r"\)\s*((const|volatile|noexcept|override|final|mutable|&&|&)\s*|noexcept\s*\([^()]*\)\s*"
    r"|->[^;{}]*)*$"
)
INITIALISER_LIST = re.compile(r"\)\s*(noexcept\s*)?:(?!:)")
MEMBER_BRACE = re.compile(r"[\w>]\s*$")


def strip_code(text):
    """Returns the text with comments, literals and preprocessor lines blanked, newlines kept."""
    out = []
    i, n = 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c == "#":
            # A preprocessor directive, with its backslash continuations.
            while i < n and not (text[i] == "\n" and text[i - 1] != "\\"):
                i += 1
            continue
        if c == "\n":
            out.append(c)
            line_start = True
            i += 1
            continue
        if c in " \t":
            out.append(c)
            i += 1
            continue
        line_start = False
        if text.startswith("//", i):
            while i < n and text[i] != "\n":
                i += 1
            continue
        if text.startswith("/*", i):
            end = text.find("*/", i + 2)
            end = n if end < 0 else end + 2
            out.append("\n" * text.count("\n", i, end))
            i = end
            continue
        raw = re.match(r'R"([^(\s]*)\(', text[i:])
        if raw and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            end = text.find(")" + raw.group(1) + '"', i)
            end = n if end < 0 else end + len(raw.group(1)) + 2
            out.append('""' + "\n" * text.count("\n", i, end))
            i = end
            continue
        if c in "\"'":
            # A digit separator (1'000) is not a character literal.
            if c == "'" and i > 0 and text[i - 1].isalnum() and i + 1 < n and text[i + 1].isalnum():
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
            continue
        out.append(c)
        i += 1
    return "".join(out)


def functions_in(text):
    """Yields (first line of the signature, body lines, signature) for every function body."""
    code = strip_code(text)
    stack = []  # per open brace: "scope", "function" or "other"
    head_start = 0  # where the text before the next brace at scope level starts
    line = 1
    open_line = []  # per open brace: its line, where its head starts at scope level, where it is
    for i, c in enumerate(code):
        if c == "\n":
            line += 1
        at_scope = all(kind == "scope" for kind in stack)
        if c == ";" and at_scope:
            head_start = i + 1
        elif c == "{":
            if at_scope:
                head = code[head_start:i]
                flat = " ".join(head.split())
                if SCOPE_KEYWORDS.search(flat) and "(" not in flat:
                    kind = "scope"
                elif FUNCTION_HEAD_END.search(flat) or (
                    # In an initialiser list, a brace right after a name initialises a member.
                    INITIALISER_LIST.search(flat) and not MEMBER_BRACE.search(flat)
                ):
                    kind = "function"
                else:
                    kind = "other"
            else:
                kind = "other"
            stack.append(kind)
            open_line.append((line, head_start if at_scope else None, i))
            if kind == "scope":
                head_start = i + 1
        elif c == "}" and stack:
            kind = stack.pop()
            start_line, start, brace = open_line.pop()
            if kind == "function":
                head = code[start:brace]
                leading = len(head) - len(head.lstrip())
                sig_line = start_line - head.count("\n", leading)
                yield sig_line, line - start_line + 1, " ".join(head.split())
            if all(k == "scope" for k in stack) and kind != "other":
                head_start = i + 1


def self_test():
    """The scanner on a sample whose functions' lengths are known; returns the failures."""
    body = "\n".join(f"  x += {i};  // {{ not a brace" for i in range(79))
    sample = f"""#include <vector>
namespace n {{
namespace {{
struct S {{
  int f() const {{ return 1; }}
  S() : a_(1), b_{{2}} {{
  }}
  int a_, b_;
}};
}}  // namespace
/* int fake() {{ */
template <class T>
int long_one(T x) {{
{body}
  auto lambda = [](int y) {{ return y; }};
  return lambda(x);
}}
int g(int v = {{}}) noexcept {{ const char* s = "}}"; return v; }}
}}  // namespace n
"""
    found = {sig.split("(")[0].split()[-1]: length for _, length, sig in functions_in(sample)}
    expected = {"f": 1, "S": 2, "long_one": 83, "g": 1}
    return [] if found == expected else [f"self-test: found {found}, expected {expected}"]


def tracked_sources(repo):
    try:
        listed = subprocess.run(
            ["git", "-C", repo, "ls-files", "--", *SCANNED_FOLDERS],
            check=True,
            capture_output=True,
            text=True,
        ).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        listed = []
        for folder in SCANNED_FOLDERS:
            for root, _, names in os.walk(os.path.join(repo, folder)):
                listed += [os.path.relpath(os.path.join(root, n), repo) for n in names]
    return sorted(p for p in listed if p.endswith(SOURCE_ENDINGS))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-lines", type=int, default=DEFAULT_MAX_LINES)
    parser.add_argument("--list", action="store_true", help="print every function, longest first")
    parser.add_argument("repo", nargs="?", default=os.path.join(os.path.dirname(__file__), ".."))
    args = parser.parse_args()
    repo = os.path.abspath(args.repo)

    failures = self_test()
    if failures:
        print("\n".join(failures), file=sys.stderr)
        return 2
    found = []
    files = tracked_sources(repo)
    for path in files:
        with open(os.path.join(repo, path), encoding="utf-8", errors="replace") as f:
            for sig_line, length, signature in functions_in(f.read()):
                found.append((length, path, sig_line, signature))
    found.sort(key=lambda row: (-row[0], row[1], row[2]))

    if args.list:
        for length, path, sig_line, signature in found:
            print(f"{length:5d} {path}:{sig_line} {signature[:100]}")
        return 0
    long = [row for row in found if row[0] > args.max_lines]
    for length, path, sig_line, signature in long:
        print(f"{path}:{sig_line}: {length} lines: {signature[:100]}", file=sys.stderr)
    if long:
        print(
            f"function-length: {len(long)} functions over {args.max_lines} lines; "
            "split them into named steps",
            file=sys.stderr,
        )
        return 1
    print(f"function-length: {len(found)} functions in {len(files)} files, none over "
          f"{args.max_lines} lines")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Names that would collide in the sanitizer tree's unity build (deploy/sanitizer-build.sh).

A unity build compiles a target's .cpp files in batches, each batch as one file, so what one
file defines in an anonymous namespace (or as a file-scope `static`) is visible to the files
after it in its batch: two files that give one name to two things then fail to compile there,
or worse, an overload of one file is chosen by a call of another. Batches change whenever a
file is added, so the rule is checked per group of files that may share a target: every
folder under tests/ (one test executable per area), core (one library), scene, server, and
each folder of client/ and bench/tradeoff (the benchmarks are one file each). No two files of
a group may define the same internal name (a type alias written alike in both is allowed: it
declares the same thing twice, which C++ permits); no namespace-scope import from another
library (using grpc::StatusCode) may reach a file that uses that name; and no test file may
use `N::` unqualified where a file of its folder opens a nested namespace of that name
(modalfold::server::testing) that the file does not include.

Usage: deploy/unity-names.py [REPO]   exit 1 and one line per collision if there are any;
       deploy/unity-names.py --self-test   checks the scanner on samples first.
"""

import re
import sys
from collections import defaultdict
from pathlib import Path

WHOLE_FOLDER_GROUPS = ("core", "scene", "server")
# Files protoc generates are in the build tree, never here; these folders' targets are one
# file each.
SINGLE_FILE_TARGETS = ("tests/fuzz",)

IDENT = r"[A-Za-z_]\w*"
# Libraries whose names a using-declaration may bring in over one of ours (grpc::StatusCode
# over modalfold's StatusCode); our own detail namespaces hold the names the files mean.
EXTERNAL_NAMESPACES = {"std", "grpc", "google", "nlohmann", "Eigen", "spdlog", "fmt", "absl",
                       "CLI"}
KEYWORDS = {"if", "for", "while", "switch", "return", "sizeof", "alignof", "decltype",
            "operator", "static_assert", "noexcept", "requires"}


def strip_comments_and_literals(text):
    """The text with comments, string and character literals blanked (newlines kept)."""
    pattern = re.compile(r'//[^\n]*|/\*.*?\*/|R"(\w*)\(.*?\)\1"|"(?:\\.|[^"\\\n])*"|'
                         r"'(?:\\.|[^'\\\n])*'", re.S)

    def blank(match):
        return re.sub(r"[^\n]", " ", match.group(0))

    return pattern.sub(blank, text)


def declared_name(statement):
    """The name a namespace-scope declaration introduces, or None (using-declarations etc.)."""
    s = " ".join(statement.split())
    if not s or s.startswith("#"):
        return None
    if re.match(r"(template\s*<.*?>\s*)?(struct|class|union|enum(\s+class|\s+struct)?)\s", s):
        m = re.match(r"(?:template\s*<.*?>\s*)?(?:struct|class|union|enum(?:\s+class|\s+struct)?)"
                     r"\s+(?:\[\[.*?\]\]\s*)?(" + IDENT + ")", s)
        return m.group(1) if m else None
    if s.startswith("using "):
        m = re.match(r"using\s+(" + IDENT + r")\s*=", s)
        return m.group(1) if m else None
    if s.startswith(("namespace ", "extern ", "friend ", "typedef ")):
        return None
    if re.match(r"[A-Z][A-Z0-9_]*\s*\(", s):  # a macro's use (TEST, TEST_F, ...), not a name
        return None
    head = s.split("=", 1)[0]
    paren = head.find("(")
    if paren >= 0:  # a function (or a variable initialised by a constructor call)
        if re.search(r"::\s*~?" + IDENT + r"\s*$", head[:paren]):
            return None  # a member defined out of its class: the class's name qualifies it
        names = re.findall(IDENT, head[:paren])
        names = [n for n in names if n not in KEYWORDS]
        return names[-1] if names else None
    head = re.sub(r"\[.*$", "", head.split("{", 1)[0])  # arrays, brace initialisers
    if re.search(r"::\s*" + IDENT + r"\s*$", head):
        return None  # a static data member defined out of its class
    names = re.findall(IDENT, head)
    return names[-1] if len(names) >= 2 else None


def internal_names(text, imports=None):
    """Names defined in anonymous namespaces or as file-scope statics, with their lines; the
    using-declarations and -directives at namespace scope go to `imports` (name, target)."""
    code = strip_comments_and_literals(text)
    found = []
    imports = [] if imports is None else imports
    # Each open brace: ("anon" | "named" | "other"); a statement starts after ; { or }.
    stack = []
    statement_start = 0
    i = 0
    while i < len(code):
        c = code[i]
        if c in "{;}":
            statement = code[statement_start:i]
            at_namespace_scope = all(kind != "other" for kind in stack)
            in_anonymous = "anon" in stack
            if at_namespace_scope and c == ";":
                imported = re.fullmatch(r"using\s+((?:::)?(?:\w+::)+)(\w+)", " ".join(statement.split()))
                if imported:
                    imports.append((imported.group(2), imported.group(1) + imported.group(2)))
                directive = re.fullmatch(r"using\s+namespace\s+([\w:]+)", " ".join(statement.split()))
                if directive and not directive.group(1).endswith("literals"):
                    imports.append(("namespace " + directive.group(1), None))
            if at_namespace_scope and c != "}":
                s = " ".join(statement.split())
                is_static = re.match(r"(inline\s+)?static\s", s) is not None
                if (in_anonymous or is_static) and not s.startswith("namespace"):
                    name = declared_name(re.sub(r"^(inline\s+)?static\s+", "", s))
                    if name:
                        line = (code.count("\n", 0, statement_start) + 1
                                + len(statement) - len(statement.lstrip("\n")))
                        alias = s if s.startswith("using ") else None
                        found.append((name, line, alias))
            if c == "{":
                s = " ".join(statement.split())
                if re.fullmatch(r"namespace", s) or re.fullmatch(r"(inline\s+)?namespace", s):
                    stack.append("anon")
                elif re.match(r"(inline\s+)?namespace\s+[\w:]+$", s) or s == 'extern "C"':
                    stack.append("named")
                else:
                    stack.append("other")
            elif c == "}" and stack:
                stack.pop()
            statement_start = i + 1
        elif c == "#" and code[statement_start:i].strip() == "":
            end = code.find("\n", i)  # preprocessor line: not part of a statement
            i = len(code) if end < 0 else end
            statement_start = i
            continue
        i += 1
    return found


def group_of(path, repo):
    rel = path.relative_to(repo).as_posix()
    parts = rel.split("/")
    if parts[0] == "tests":
        if any(rel.startswith(t + "/") for t in SINGLE_FILE_TARGETS):
            return None
        return "/".join(parts[:2])
    if parts[0] in WHOLE_FOLDER_GROUPS:
        return parts[0]
    if parts[0] == "client":
        return "/".join(parts[:-1])
    if parts[0] == "bench" and len(parts) > 2:
        return "/".join(parts[:2])
    return None


def collisions(repo):
    by_group = defaultdict(lambda: defaultdict(list))
    imports_of = defaultdict(dict)  # group -> file -> [(name, target)]
    words_of = defaultdict(dict)  # group -> file -> unqualified identifiers used
    for path in sorted(repo.rglob("*.cpp")):
        if any(part.startswith("build") or part.startswith(".") for part in path.relative_to(repo).parts):
            continue
        group = group_of(path, repo)
        if group is None:
            continue
        text = path.read_text(encoding="utf-8", errors="replace")
        rel = path.relative_to(repo).as_posix()
        imports = []
        for name, line, alias in internal_names(text, imports):
            by_group[group][name].append((rel, line, alias))
        imports_of[group][rel] = imports
        # Unqualified names used as a type or a scope (followed by ::, < or a declared name):
        # where another file's import would change their meaning or make them ambiguous.
        words_of[group][rel] = set(re.findall(r"(?<![\w.>:])(" + IDENT + r")(?=::|\s*<|\s+[A-Za-z_&*])",
                                              strip_comments_and_literals(text)))
    problems = []
    for group, names in sorted(by_group.items()):
        for name, places in sorted(names.items()):
            files = sorted({f for f, _, _ in places})
            aliases = {a for _, _, a in places}
            if len(aliases) == 1 and None not in aliases:
                continue  # one type alias, written alike everywhere
            if len(files) > 1:
                where = ", ".join(f"{f}:{min(l for g, l, _ in places if g == f)}" for f in files)
                problems.append(f"{group}: '{name}' is defined in {len(files)} files: {where}")
    problems += import_collisions(imports_of, words_of)
    problems += namespace_shadows(repo)
    return problems


def opened_namespaces(code):
    """Each named namespace the code opens (full path), with the code inside it:
    [(path, body)]; `namespace a::b {` and nested `namespace a { namespace b {` alike."""
    opened = []
    stack = []  # per open brace: the namespace path it opened, or None
    for m in re.finditer(r"\bnamespace\s+([\w:]+)\s*\{|[{}]", code):
        if m.group(1):
            outer = next((p for p in reversed(stack) if p), "")
            path = f"{outer}::{m.group(1)}" if outer else m.group(1)
            stack.append(path)
            opened.append((path, m.end()))
        elif m.group(0) == "{":
            stack.append(next((p for p in reversed(stack) if p), None))
        elif stack:
            stack.pop()
    return opened


def namespace_shadows(repo):
    """In a unity batch a namespace one file opens (modalfold::server::testing) is seen by the
    files after it: inside modalfold::server, their `testing::` then means it, not the
    modalfold::testing they include. Flags a file that uses such a name unqualified without
    including (or being) a file that opens the nested namespace."""
    problems = []
    for folder in sorted({p.parent for p in repo.glob("tests/*/*.cpp")}):
        files = {p: strip_comments_and_literals(p.read_text(encoding="utf-8", errors="replace"))
                 for p in sorted(folder.glob("*.cpp")) + sorted(folder.glob("*.h"))}
        declared = defaultdict(set)  # namespace path -> files that open it
        for path, code in files.items():
            for name, _ in opened_namespaces(code):
                declared[name].add(path.name)
        opened_by_header = defaultdict(set)  # any test header: a file including it sees its namespaces
        for header in repo.glob("tests/**/*.h"):
            for name, _ in opened_namespaces(strip_comments_and_literals(header.read_text(
                    encoding="utf-8", errors="replace"))):
                opened_by_header[name].add(header.name)
        for path, code in files.items():
            if path.suffix != ".cpp":
                continue
            included = set(re.findall(r'#include\s+"(?:[\w/]+/)?([\w.]+)"', path.read_text(
                encoding="utf-8", errors="replace"))) | {path.name}
            for enclosing, start in opened_namespaces(code):
                for used in sorted(set(re.findall(r"(?<![\w:])(\w+)::", code[start:]))):
                    nested = f"{enclosing}::{used}"
                    if nested in declared and not ((declared[nested] | opened_by_header[nested]) & included):
                        problems.append(
                            f"{path.relative_to(repo).as_posix()}: '{used}::' inside {enclosing} "
                            f"can mean {nested} (opened by {', '.join(sorted(declared[nested]))}) "
                            f"in a unity batch; write the namespace in full")
                        break
    return sorted(set(problems))


def import_collisions(imports_of, words_of):
    """A using-declaration or -directive of one file reaches the files after it in its batch:
    it may make another file's unqualified use of the same name mean something else."""
    problems = []
    for group, files in sorted(imports_of.items()):
        if len(files) < 2:
            continue
        for rel, imports in sorted(files.items()):
            for name, target in imports:
                if target is not None and target.lstrip(":").split("::")[0] not in EXTERNAL_NAMESPACES:
                    continue  # our own helper namespaces: other files' uses mean the same thing
                if target is None:
                    problems.append(f"{group}: '{name}' at namespace scope in {rel} reaches the "
                                    "other files of its batch")
                    continue
                for other, other_imports in sorted(files.items()):
                    if other == rel or name not in words_of[group][other]:
                        continue
                    if (name, target) not in other_imports:
                        problems.append(f"{group}: 'using {target}' in {rel} would change what "
                                        f"'{name}' means in {other}")
    return problems


def self_test():
    sample = """
#include "x.h"
namespace modalfold {
namespace {
constexpr double kTolerance = 1e-9;  // a comment { with a brace
const std::array<int, 3> kOrder{1, 2, 3};
struct Fixture : ::testing::Test { int member = 0; void SetUp() override { int local = 1; } };
Vec3 corner(int i) { if (i) { return {}; } return {}; }
template <typename T>
T twice(T x) { return 2 * x; }
using Matrix = Eigen::MatrixXd;
using mesh_detail::at_line;
enum class Kind { kA, kB };
const char* kText = "namespace { int fake; }";
}  // namespace
static int file_static(int a) { return a; }
int public_function() { return 0; }
TEST(Suite, Name) { constexpr int kLocal = 3; }
namespace {
std::map<int, int>* Fixture::runs_ = nullptr;
int Fixture::count() const { return 0; }
}  // namespace
}  // namespace modalfold
"""
    names = sorted(n for n, _, _ in internal_names(sample))
    expected = sorted(["kTolerance", "kOrder", "Fixture", "corner", "twice", "Matrix", "Kind",
                       "kText", "file_static"])
    if names != expected:
        print(f"unity-names self-test failed: found {names}, expected {expected}")
        return False
    importing, using = "namespace m {\nusing grpc::StatusCode;\n}", "auto c = StatusCode::kOk;"
    imports = []
    internal_names(importing, imports)
    words = set(re.findall(r"(?<![\w.>:])(" + IDENT + r")(?=::)", using))
    found = import_collisions({"g": {"a.cpp": imports, "b.cpp": []}},
                              {"g": {"a.cpp": set(), "b.cpp": words}})
    if len(found) != 1:
        print(f"unity-names self-test failed: the imported StatusCode gave {found}")
        return False
    return True


def main(argv):
    if argv[1:2] == ["--self-test"]:
        if not self_test():
            return 1
        argv = argv[:1] + argv[2:]
    repo = Path(argv[1] if len(argv) > 1 else Path(__file__).resolve().parent.parent)
    problems = collisions(repo)
    for problem in problems:
        print(problem)
    if problems:
        print(f"{len(problems)} names would collide or change meaning in a unity batch "
              "(deploy/unity-names.py says why)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

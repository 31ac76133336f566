#!/usr/bin/env python3
"""Figures of a deploy/fuzz.sh run: one row per target, printed and written into
docs/reliability.md between the fuzz markers (rows of targets this run did not run are kept,
each row saying how long and when its target ran). Exits 1 if any target failed (a crash,
leak, UB report, timeout or out-of-memory input: libFuzzer's exit code is not 0, or it left
an artifact).

Usage: fuzz_report.py WORK_DIR SECONDS REPORT_MD TARGET...
WORK_DIR/<target>/ holds log, exit_code, corpus/ and artifacts/ as fuzz.sh leaves them."""

import datetime
import pathlib
import re
import sys

BEGIN = "<!-- fuzz:begin -->"
END = "<!-- fuzz:end -->"
STATUS_LINE = re.compile(r"cov: (\d+) ft: (\d+)")
FAILURES = ("crash-", "leak-", "timeout-", "oom-")
CPU_COLUMNS = ["CPU s", "exec per CPU-s"]
CPU_AT = 5  # where CPU_COLUMNS stand in COLUMNS
COLUMNS = ["target", "seconds asked", "run", "executions", "exec/s", *CPU_COLUMNS, "coverage (edges)",
           "features", "inputs added to the seeds (count / bytes)", "peak RSS [MB]", "crashes, leaks, UB"]


def stat(log: str, name: str) -> str:
    found = re.search(r"stat::%s:\s+(\d+)" % name, log)
    return found.group(1) if found else "?"


def cpu_seconds(path: pathlib.Path) -> float:
    """user + sys of the target's process, from bash's `time` ("REAL USER SYS"); 0 if unknown."""
    try:
        _, user, system = (float(x) for x in path.read_text().split()[-3:])
    except (OSError, ValueError):
        return 0.0
    return user + system


def row(work: pathlib.Path, target: str, seconds: str, stamp: str) -> tuple[str, bool]:
    directory = work / target
    log = (directory / "log").read_text(errors="replace")
    exit_code = (directory / "exit_code").read_text().strip()
    coverage = STATUS_LINE.findall(log)
    edges, features = coverage[-1] if coverage else ("?", "?")
    inputs = [p for p in (directory / "corpus").iterdir() if p.is_file()]
    corpus_bytes = sum(p.stat().st_size for p in inputs)
    # slow-unit-* files only note an input over -report_slow_units; they are not failures.
    artifacts = sorted(p.name for p in (directory / "artifacts").iterdir() if p.name.startswith(FAILURES))
    failed = exit_code != "0" or bool(artifacts)
    outcome = "0" if not failed else "%d (%s; exit %s)" % (len(artifacts), ", ".join(artifacts) or "none kept", exit_code)
    executions = stat(log, "number_of_executed_units")
    cpu = cpu_seconds(directory / "time")
    per_cpu_second = "%.0f" % (int(executions) / cpu) if cpu and executions.isdigit() else "?"
    cells = [target, seconds, stamp, executions, stat(log, "average_exec_per_sec"),
             "%.1f" % cpu if cpu else "?", per_cpu_second, edges, features, "%d / %d B" % (len(inputs), corpus_bytes), stat(log, "peak_rss_mb"), outcome]
    return "| " + " | ".join(cells) + " |", failed


def main() -> int:
    work, seconds, report = pathlib.Path(sys.argv[1]), sys.argv[2], pathlib.Path(sys.argv[3])
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    rows, failures = {}, []
    for target in sys.argv[4:]:
        rows[target], failed = row(work, target, seconds, stamp)
        if failed:
            failures.append(target)
    text = report.read_text() if report.exists() else "# Reliability\n"
    if BEGIN in text and END in text:
        head, rest = text.split(BEGIN, 1)
        old, tail = rest.split(END, 1)
        for line in old.splitlines():  # earlier rows of targets not run now
            cells = [c.strip() for c in line.strip("|").split("|")]
            if line.startswith("| ") and cells[0] not in rows and cells[0] not in ("target", "---"):
                if len(cells) == len(COLUMNS) - len(CPU_COLUMNS):  # a row from before CPU time was kept
                    cells[CPU_AT:CPU_AT] = ["?"] * len(CPU_COLUMNS)
                rows[cells[0]] = "| " + " | ".join(cells) + " |"
    else:
        head, tail = text.rstrip("\n") + "\n\n", "\n"
    table = "\n".join([
        BEGIN,
        "| " + " | ".join(COLUMNS) + " |",
        "|" + "---|" * len(COLUMNS),
        *[rows[t] for t in sorted(rows)],
        END,
    ])
    print(table)
    text = head + table + tail
    report.write_text(text)
    if failures:
        print("fuzz: FAILED: %s (inputs in %s/<target>/artifacts, output in .../log)" % (", ".join(failures), work))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

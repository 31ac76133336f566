#!/usr/bin/env python3
"""Figures of a deploy/sanitize.sh run, printed and written into docs/reliability.md between
the sanitize markers: what ran, the build's and the tests' wall and CPU time (user + sys of
every process, which a loaded machine does not inflate), how many build steps ran (all of them:
a cold tree), and the tests' outcome with the names of any that failed.

Usage: sanitize_report.py REPORT_MD SCOPE BUILD_LOG BUILD_TIME CTEST_LOG CTEST_TIME LOAD
BUILD_TIME and CTEST_TIME hold bash's `time` as "REAL USER SYS" (TIMEFORMAT='%R %U %S');
LOAD is the 1-minute load average when the run began."""

import datetime
import os
import pathlib
import re
import sys

BEGIN = "<!-- sanitize:begin -->"
END = "<!-- sanitize:end -->"
NINJA_STEP = re.compile(r"^\[(\d+)/(\d+)\]", re.MULTILINE)
CTEST_SUMMARY = re.compile(r"^\d+% tests passed, (\d+) tests? failed out of (\d+)", re.MULTILINE)
CTEST_FAILED = re.compile(r"^\s+\d+ - (\S+) \((\w+)\)", re.MULTILINE)


def timing(path: pathlib.Path) -> tuple[float, float]:
    """(wall, user + sys) seconds."""
    real, user, system = (float(x) for x in path.read_text().split()[-3:])
    return real, user + system


def minutes(seconds: float) -> str:
    return "%.0f s (%.1f min)" % (seconds, seconds / 60)


def main() -> int:
    report, scope = pathlib.Path(sys.argv[1]), sys.argv[2]
    build_log, build_time = pathlib.Path(sys.argv[3]), pathlib.Path(sys.argv[4])
    ctest_log, ctest_time, load = pathlib.Path(sys.argv[5]), pathlib.Path(sys.argv[6]), sys.argv[7]
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    steps = NINJA_STEP.findall(build_log.read_text(errors="replace"))
    build_steps = "%s of %s build steps" % steps[-1] if steps else "nothing to build"
    build_wall, build_cpu = timing(build_time)
    tests = ctest_log.read_text(errors="replace")
    summary = CTEST_SUMMARY.search(tests)
    ctest_wall, ctest_cpu = timing(ctest_time) if ctest_time.exists() else (0.0, 0.0)
    if summary:
        outcome = "%s of %s tests failed" % summary.groups()
        failed = ["%s (%s)" % f for f in CTEST_FAILED.findall(tests.split("The following tests FAILED:")[-1])] \
            if "The following tests FAILED:" in tests else []
        if failed:
            outcome += ": " + ", ".join(failed)
    else:
        outcome = "ctest did not finish (no summary in its log)"
    text = (
        "Last run %s: `deploy/sanitize.sh %s` on %d hardware threads, 1-minute load average %s at "
        "its start.\n\n"
        "| step | wall | CPU (user + sys) |\n|---|---|---|\n"
        "| build the sanitizer tree (%s) | %s | %s |\n"
        "| ctest in it | %s | %s |\n\n"
        "Tests: %s.\n"
        % (stamp, scope, os.cpu_count() or 0, load, build_steps, minutes(build_wall), minutes(build_cpu),
           minutes(ctest_wall), minutes(ctest_cpu), outcome))
    print(text)
    body = report.read_text() if report.exists() else "# Reliability\n"
    if BEGIN in body and END in body:
        head, rest = body.split(BEGIN, 1)
        _, tail = rest.split(END, 1)
        body = head + BEGIN + "\n" + text + END + tail
    else:
        body += "\n" + BEGIN + "\n" + text + END + "\n"
    report.write_text(body)
    return 0


if __name__ == "__main__":
    sys.exit(main())

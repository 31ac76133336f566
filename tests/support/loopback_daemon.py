"""modalfoldd as a child process on a free loopback port, for the Python-driven tests.

The kernel picks the port (--listen 127.0.0.1:0); it is read from the daemon's
"serving on ... (port N" log line, as tests/client/client_test_support.h does.
"""
import math
import os
import re
import signal
import subprocess
import time
from pathlib import Path

TIME_SCALE_VARIABLE = "MODALFOLD_TEST_TIME_SCALE"
MAX_TIME_SCALE = 100.0  # past this a factor is a typo, not a slow build (as time_scale.h)


def time_scale():
    """The factor of the tests' wall-clock bounds (tests/support/time_scale.h: a positive number,
    default 1; deploy/sanitize.sh sets it for the slower instrumented build)."""
    text = os.environ.get(TIME_SCALE_VARIABLE)
    if text is None:
        return 1.0
    try:
        factor = float(text)
    except ValueError:
        raise SystemExit(f"{TIME_SCALE_VARIABLE}='{text}' is not a number") from None
    if not math.isfinite(factor) or not 0.0 < factor <= MAX_TIME_SCALE:
        raise SystemExit(f"{TIME_SCALE_VARIABLE}='{text}' is not a factor in (0, {MAX_TIME_SCALE:g}]")
    return factor


def scaled(seconds):
    """A wall-clock bound in seconds, stretched by time_scale()."""
    return seconds * time_scale()


SERVING = re.compile(r"serving on .*\(port (\d+)")
# A loaded 2-core CI machine; the daemon itself starts in well under one.
START_SECONDS = scaled(30)
STOP_SECONDS = scaled(15)


def stop(process):
    """SIGTERM (the daemon's graceful exit), then SIGKILL if it has not exited in STOP_SECONDS."""
    if process is None or process.poll() is not None:
        return
    process.send_signal(signal.SIGTERM)
    try:
        process.wait(timeout=STOP_SECONDS)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


class LoopbackDaemon:
    """with LoopbackDaemon(path, scratch_dir) as daemon: ... daemon.address ..."""

    def __init__(self, program, scratch_dir, extra_flags=()):
        self.program = str(program)
        self.log_path = Path(scratch_dir) / "modalfoldd.log"
        self.argv = [self.program, "--listen", "127.0.0.1:0", "--workers", "1", *extra_flags]
        self.process = None
        self.port = None

    @property
    def address(self):
        return f"127.0.0.1:{self.port}"

    def log(self):
        return self.log_path.read_text(errors="replace") if self.log_path.exists() else ""

    def __enter__(self):
        with open(self.log_path, "wb") as log:
            self.process = subprocess.Popen(self.argv, stdin=subprocess.DEVNULL, stdout=log,
                                            stderr=subprocess.STDOUT)
        deadline = time.monotonic() + START_SECONDS
        while time.monotonic() < deadline and self.process.poll() is None:
            match = SERVING.search(self.log())
            if match:
                self.port = int(match.group(1))
                return self
            time.sleep(0.02)
        self.__exit__(None, None, None)
        raise RuntimeError(f"{self.program} did not start serving:\n{self.log()}")

    def __exit__(self, *exc):
        stop(self.process)
        return False

"""modalfoldd as a child process on a free loopback port, for the Python-driven tests.

The kernel picks the port (--listen 127.0.0.1:0); it is read from the daemon's
"serving on ... (port N" log line, as tests/client/client_test_support.h does.
"""
import re
import signal
import subprocess
import time
from pathlib import Path

SERVING = re.compile(r"serving on .*\(port (\d+)")
START_SECONDS = 30  # a loaded 2-core CI machine; the daemon itself starts in well under one
STOP_SECONDS = 15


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

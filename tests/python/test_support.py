"""Test support: modalfoldd on a loopback port of its choosing, the built CLI, small sheets.
Paths come from the environment ctest sets (tests/python/CMakeLists.txt)."""

import json
import os
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import modalfold

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "support"))
import loopback_daemon  # noqa: E402
from loopback_daemon import SERVING, START_SECONDS, scaled  # noqa: E402

DAEMON = os.environ.get("MODALFOLDD", "modalfoldd")
CLI = os.environ.get("MODALFOLD_CLI", "modalfold")
EXAMPLES = os.environ.get("MODALFOLD_EXAMPLES", "examples")


class Daemon:
    """modalfoldd with `flags` on `listen` (default: a loopback port it chooses); `address`
    once it serves. A context manager."""

    def __init__(self, *flags, listen="127.0.0.1:0"):
        self._dir = tempfile.TemporaryDirectory(prefix="modalfold-python-test-")
        self.dir = self._dir.name
        self.log_path = os.path.join(self.dir, "modalfoldd.log")
        with open(self.log_path, "wb") as log:
            self._process = subprocess.Popen([DAEMON, "--listen", listen, "--workers", "2", *flags],
                                             stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + START_SECONDS
        while True:
            match = SERVING.search(self.log())
            if match:
                self.address = f"127.0.0.1:{match.group(1)}"
                return
            if self._process.poll() is not None or time.monotonic() > deadline:
                self.stop()
                raise RuntimeError(f"modalfoldd did not start: {self.log()}")
            time.sleep(0.02)

    def log(self):
        with open(self.log_path, errors="replace") as log:
            return log.read()

    def stop(self):
        loopback_daemon.stop(self._process)
        self._dir.cleanup()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()


def free_loopback_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def run_cli(*args):
    """stdout of the modalfold CLI (embedded server); raises on a non-zero exit."""
    result = subprocess.run([CLI, *args], stdin=subprocess.DEVNULL, capture_output=True, text=True,
                            timeout=scaled(120))
    if result.returncode != 0:
        raise RuntimeError(f"modalfold {' '.join(args)} exited {result.returncode}: {result.stderr}")
    return result.stdout


def grid_sheet(nx, ny, width, height):
    """Vertices (n, 3) and counter-clockwise triangles of a flat nx x ny grid; each cell's
    diagonal alternates so that the sheet has no preferred fold direction."""
    xs, ys = np.linspace(-width / 2, width / 2, nx + 1), np.linspace(-height / 2, height / 2, ny + 1)
    vertices = np.array([[x, y, 0.0] for y in ys for x in xs])
    faces = []
    for j in range(ny):
        for i in range(nx):
            a, b = j * (nx + 1) + i, j * (nx + 1) + i + 1
            c, d = a + nx + 1, b + nx + 1
            faces += [[a, b, d], [a, d, c]] if (i + j) % 2 == 0 else [[a, b, c], [b, d, c]]
    return vertices, np.array(faces, dtype=np.int32)


def small_scene_dict(vertices, faces):
    """The proto3-JSON scene of an inline mesh with the CLI's default material, draft quality."""
    return {"name": "python_test_sheet",
            "mesh": {"inlineMesh": {"vertices": vertices.ravel().tolist(), "faces": faces.ravel().tolist()}},
            "material": {"isotropic": {"youngsModulus": 4e6, "poissonRatio": 0.2, "thickness": 0.001,
                                       "density": 500}},
            "solver": {"quality": "QUALITY_DRAFT", "threads": 1}}


def write_scene(directory, scene):
    path = os.path.join(directory, "scene.json")
    with open(path, "w", encoding="utf-8") as out:
        json.dump(scene, out)
    return path


def serve_small_sheet(nx, ny, width, height, mode_count):
    """A daemon, a client of it and a session of a grid sheet whose first `mode_count` modes
    are computed: what a test module's setUpModule needs. Stop with stop_serving."""
    daemon = Daemon()
    client = modalfold.Client(daemon.address)
    session = client.create_session(small_scene_dict(*grid_sheet(nx, ny, width, height)))
    session.modes(mode_count, shapes=False)
    return daemon, client, session


def stop_serving(daemon, client):
    client.close()
    daemon.stop()

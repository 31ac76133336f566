"""examples/python/fold_mode.py against a daemon on loopback: its frames are the fold."""

import glob
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import modalfold
from test_support import Daemon, grid_sheet, scaled, small_scene_dict, write_scene

EXAMPLE = os.environ.get("MODALFOLD_FOLD_MODE_EXAMPLE", "examples/python/fold_mode.py")
STEPS = 4
MAX_FOLD_ANGLE_DEG = 45.0
FOLD_ANGLE_TOLERANCE_DEG = 0.5  # the schedule's default


def max_fold_angle_deg(vertices, faces):
    """Largest angle between the normals of two triangles sharing an edge."""
    normals = np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    edge_faces = {}
    for f, face in enumerate(faces):
        for k in range(3):
            edge_faces.setdefault(tuple(sorted((face[k], face[(k + 1) % 3]))), []).append(f)
    pairs = np.array([fs for fs in edge_faces.values() if len(fs) == 2])
    cosines = np.clip(np.sum(normals[pairs[:, 0]] * normals[pairs[:, 1]], axis=1), -1, 1)
    return np.degrees(np.arccos(cosines)).max()


class FoldModeExample(unittest.TestCase):
    def test_frames(self):
        vertices, faces = grid_sheet(7, 5, 0.1, 0.07)
        with tempfile.TemporaryDirectory() as scratch, Daemon() as daemon:
            scene = write_scene(scratch, small_scene_dict(vertices, faces))
            out = os.path.join(scratch, "frames")
            result = subprocess.run(
                [sys.executable, EXAMPLE, scene, "--server", daemon.address, "--mode", "6",
                 "--max-fold-angle", str(MAX_FOLD_ANGLE_DEG), "--steps", str(STEPS), "--out", out],
                capture_output=True, text=True, timeout=scaled(120))
            self.assertEqual(result.returncode, 0, result.stderr)
            self.assertEqual(len(result.stdout.strip().splitlines()), 1 + STEPS, result.stdout)
            paths = sorted(glob.glob(os.path.join(out, "*.obj")))
            self.assertEqual([os.path.basename(p) for p in paths],
                             [f"step_{k:03d}.obj" for k in range(1, STEPS + 1)])
            frames = [modalfold.read_obj(p) for p in paths]

        angles = []
        for positions, frame_faces in frames:
            self.assertEqual(positions.shape, vertices.shape)
            np.testing.assert_array_equal(frame_faces, faces)
            self.assertTrue(np.all(np.isfinite(positions)))
            angles.append(max_fold_angle_deg(positions, frame_faces))
        self.assertEqual(angles, sorted(angles))
        self.assertAlmostEqual(angles[-1], MAX_FOLD_ANGLE_DEG, delta=FOLD_ANGLE_TOLERANCE_DEG)
        # A fold, not a rigid motion: edge lengths stay close to the rest ones (small strain).
        rest_lengths = np.linalg.norm(vertices[faces[:, 1]] - vertices[faces[:, 0]], axis=1)
        last, _ = frames[-1]
        lengths = np.linalg.norm(last[faces[:, 1]] - last[faces[:, 0]], axis=1)
        self.assertLess(np.max(np.abs(lengths / rest_lengths - 1)), 0.05)
        self.assertGreater(np.ptp(last[:, 2]), 0.1 * np.ptp(vertices[:, 0]))


if __name__ == "__main__":
    unittest.main()

"""Modes through the Python client agree with the C++ CLI's: eigenvalues with
`modalfold modes --json`, mode shapes with the CLI's linear extrapolation X + c u."""

import json
import os
import tempfile
import unittest

import numpy as np

import modalfold
from test_support import Daemon, grid_sheet, run_cli, small_scene_dict, write_scene

MODE_COUNT = 10
FOLD_MODE = 6         # the first flexible mode of a free sheet (not degenerate on this grid)
COEFFICIENT = 0.05    # of the linear extrapolation the shape is read back from


def setUpModule():
    global daemon, client, scratch, scene_path, session, modes
    daemon = Daemon()
    client = modalfold.Client(daemon.address)
    scratch = tempfile.TemporaryDirectory(prefix="modalfold-python-modes-")
    scene_path = write_scene(scratch.name, small_scene_dict(*grid_sheet(7, 5, 0.1, 0.07)))
    session = client.create_session(scene_path)
    modes = session.modes(MODE_COUNT)


def tearDownModule():
    client.close()
    daemon.stop()
    scratch.cleanup()


def centred(points):
    return points - points.mean(axis=0)


class Modes(unittest.TestCase):
    def test_shapes_and_counts(self):
        self.assertEqual(modes.eigenvalues.shape, (MODE_COUNT,))
        self.assertEqual(modes.shapes.shape, (MODE_COUNT, session.vertex_count, 3))
        self.assertEqual(modes.rigid_mode_count, 6)
        self.assertTrue(np.all(np.diff(modes.eigenvalues) >= 0), modes.eigenvalues)
        self.assertTrue(np.all(np.isfinite(modes.shapes)))

    def test_eigenvalues_agree_with_the_cli(self):
        cli = json.loads(run_cli("modes", scene_path, "--count", str(MODE_COUNT), "--json", "--quiet"))
        self.assertEqual(cli["rigid_mode_count"], modes.rigid_mode_count)
        rigid = modes.rigid_mode_count
        np.testing.assert_allclose(modes.eigenvalues[rigid:], cli["eigenvalues"][rigid:], rtol=1e-9)
        # Rigid modes: zero up to round-off, far below the first flexible eigenvalue.
        scale = modes.eigenvalues[rigid]
        self.assertLess(np.max(np.abs(modes.eigenvalues[:rigid])), 1e-9 * scale)
        self.assertLess(np.max(np.abs(cli["eigenvalues"][:rigid])), 1e-9 * scale)

    def test_shape_agrees_with_the_cli_linear_fold(self):
        out = os.path.join(scratch.name, "linear")
        run_cli("extrapolate", scene_path, "--mode", str(FOLD_MODE), "--method", "linear",
                "--max-coefficient", str(COEFFICIENT), "--steps", "1", "--fixed-steps", "--out", out, "--quiet")
        folded, _ = modalfold.read_obj(os.path.join(out, "step_001.obj"))
        rest = np.array(session.message.scene.mesh.inline_mesh.vertices).reshape(-1, 3)
        cli_shape = (centred(folded) - centred(rest)) / COEFFICIENT
        shape = centred(modes.shapes[FOLD_MODE])
        self.assertGreater(np.linalg.norm(shape), 0)
        np.testing.assert_allclose(shape, cli_shape, atol=1e-9 * np.abs(shape).max())

    def test_one_mode_in_strain_space(self):
        strain = session.mode(FOLD_MODE, space="strain")
        self.assertEqual(strain.ndim, 1)
        self.assertGreater(np.abs(strain).max(), 0)


if __name__ == "__main__":
    unittest.main()

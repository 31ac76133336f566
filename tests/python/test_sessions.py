"""Sessions from a scene file (mesh by relative path), a proto3-JSON dict and numpy arrays."""

import os
import unittest

import grpc
import numpy as np

import modalfold
from test_support import EXAMPLES, Daemon, grid_sheet, small_scene_dict


def setUpModule():
    global daemon, client
    daemon = Daemon()
    client = modalfold.Client(daemon.address)


def tearDownModule():
    client.close()
    daemon.stop()


class SessionInputs(unittest.TestCase):
    def test_scene_file_reads_its_mesh_relative_to_the_file(self):
        scene = os.path.join(EXAMPLES, "scenes", "square20x20.json")
        vertices, faces = modalfold.read_obj(os.path.join(EXAMPLES, "meshes", "square20x20.obj"))
        session = client.create_session(scene)
        self.assertEqual(session.summary.vertex_count, len(vertices))
        self.assertEqual(session.summary.face_count, len(faces))
        self.assertEqual(session.message.scene.name, "square20x20")
        # Sent inline: the server saw the file's coordinates.
        self.assertEqual(session.message.scene.mesh.WhichOneof("source"), "inline_mesh")
        np.testing.assert_allclose(session.summary.bounding_box_min, vertices.min(axis=0))
        session.delete()

    def test_dict_in_proto3_json(self):
        session = client.create_session({
            "mesh": {"rectangle": {"width": 0.2, "height": 0.1, "nx": 4, "ny": 3}},
            "material": {"isotropic": {"youngsModulus": 1e6, "poissonRatio": 0.3, "thickness": 0.002,
                                       "density": 800}}})
        self.assertEqual(session.summary.vertex_count, 5 * 4)
        self.assertEqual(session.summary.face_count, 2 * 4 * 3)
        self.assertAlmostEqual(session.message.scene.material.isotropic.poisson_ratio, 0.3)
        np.testing.assert_allclose(session.summary.bounding_box_max[:2], [0.1, 0.05])

    def test_numpy_arrays_with_default_material(self):
        vertices, faces = grid_sheet(3, 2, 0.06, 0.04)
        session = client.create_session(vertices=vertices, faces=faces)
        self.assertEqual(session.summary.vertex_count, len(vertices))
        self.assertEqual(session.summary.face_count, len(faces))
        inline = session.message.scene.mesh.inline_mesh
        np.testing.assert_array_equal(np.array(inline.vertices).reshape(-1, 3), vertices)
        np.testing.assert_array_equal(np.array(inline.faces).reshape(-1, 3), faces)
        self.assertAlmostEqual(session.message.scene.material.isotropic.youngs_modulus,
                               modalfold.scenes.DEFAULT_MATERIAL["youngsModulus"])

    def test_arrays_replace_the_mesh_of_a_dict(self):
        vertices, faces = grid_sheet(2, 2, 0.05, 0.05)
        scene = small_scene_dict(*grid_sheet(5, 5, 0.1, 0.1))
        session = client.create_session(scene, vertices=vertices, faces=faces)
        self.assertEqual(session.summary.vertex_count, 9)
        self.assertEqual(session.message.scene.name, "python_test_sheet")

    def test_arrays_of_the_wrong_shape_name_the_field(self):
        vertices, faces = grid_sheet(2, 2, 0.05, 0.05)
        with self.assertRaises(modalfold.ModalfoldError) as raised:
            client.create_session(vertices=vertices[:, :2], faces=faces)
        self.assertEqual(raised.exception.field, "mesh.inline_mesh.vertices")
        with self.assertRaises(modalfold.ModalfoldError) as raised:
            client.create_session(vertices=vertices, faces=faces.astype(float))
        self.assertEqual(raised.exception.field, "mesh.inline_mesh.faces")

    def test_missing_files(self):
        with self.assertRaises(modalfold.ModalfoldError) as raised:
            client.create_session("no/such/scene.json")
        self.assertEqual(raised.exception.code, grpc.StatusCode.NOT_FOUND)
        with self.assertRaises(modalfold.ModalfoldError) as raised:
            client.create_session({"mesh": {"path": "no/such/mesh.obj"}})
        self.assertEqual((raised.exception.code, raised.exception.field), (grpc.StatusCode.NOT_FOUND, "mesh.path"))

    def test_unknown_dict_field_is_refused_before_sending(self):
        with self.assertRaises(modalfold.ModalfoldError) as raised:
            client.create_session({"mesh": {"rectangle": {"width": 0.1}}, "colour": "red"})
        self.assertIn("colour", raised.exception.message)

    def test_sessions_are_listed_and_deleted(self):
        session = client.create_session(vertices=grid_sheet(2, 2, 0.05, 0.05)[0],
                                        faces=grid_sheet(2, 2, 0.05, 0.05)[1])
        self.assertIn(session.id, [s.id for s in client.sessions()])
        self.assertEqual(client.session(session.id).summary.vertex_count, 9)
        session.delete()
        self.assertNotIn(session.id, [s.id for s in client.sessions()])


if __name__ == "__main__":
    unittest.main()

"""Errors carry the gRPC status code and the request field the server named; tokens and TLS."""

import os
import subprocess
import tempfile
import threading
import unittest

import grpc

import modalfold
from modalfold.errors import field_path_of
from test_support import Daemon, free_loopback_port, grid_sheet, serve_small_sheet, small_scene_dict, stop_serving

TOKEN = "python-client-test-token"
START_DELAY_S = 0.5
PATIENT_ATTEMPTS = 9  # about 21 s of backoff in all: a daemon starting on a loaded machine


def setUpModule():
    global daemon, client, session
    daemon, client, session = serve_small_sheet(4, 3, 0.08, 0.06, 8)


def tearDownModule():
    stop_serving(daemon, client)


class ServerErrors(unittest.TestCase):
    def assert_error(self, call, code, field):
        with self.assertRaises(modalfold.ModalfoldError) as raised:
            call()
        self.assertEqual(raised.exception.code, code, raised.exception.message)
        self.assertEqual(raised.exception.field, field, raised.exception.message)
        return raised.exception

    def test_scene_field(self):
        scene = small_scene_dict(*grid_sheet(2, 2, 0.05, 0.05))
        scene["material"]["isotropic"]["poissonRatio"] = 0.7
        error = self.assert_error(lambda: client.create_session(scene), grpc.StatusCode.INVALID_ARGUMENT,
                                  "material.isotropic.poisson_ratio")
        self.assertIn("0.7", error.message)

    def test_request_fields(self):
        self.assert_error(lambda: session.modes(0), grpc.StatusCode.INVALID_ARGUMENT, "count")
        self.assert_error(lambda: list(session.extrapolate([6, 500], max_fold_angle=30)),
                          grpc.StatusCode.INVALID_ARGUMENT, "modes[1].mode")
        self.assert_error(lambda: list(session.extrapolate(6, max_fold_angle=30, steps=-1)),
                          grpc.StatusCode.INVALID_ARGUMENT, "schedule.steps")
        self.assert_error(lambda: session.mode(7, mass="none"), grpc.StatusCode.FAILED_PRECONDITION, "mode")
        self.assert_error(lambda: session.design([6, 500], sphere=((0, 0, 0), 0.01)),
                          grpc.StatusCode.INVALID_ARGUMENT, "spec.modes[1]")

    def test_unknown_session(self):
        self.assert_error(lambda: client.session("0" * 32), grpc.StatusCode.NOT_FOUND, "session_id")

    def test_client_side_choice(self):
        self.assert_error(lambda: session.modes(4, mass="heavy"), grpc.StatusCode.INVALID_ARGUMENT, "mass")

    def test_unreachable_server(self):
        with modalfold.Client("127.0.0.1:1", timeout=5) as nowhere:
            error = self.assert_error(lambda: nowhere.sessions(), grpc.StatusCode.UNAVAILABLE, None)
        self.assertIn("127.0.0.1:1", error.message)

    def test_messages_without_a_field(self):
        self.assertIsNone(field_path_of(grpc.StatusCode.ABORTED, "numerical failure: line search"))
        self.assertIsNone(field_path_of(grpc.StatusCode.INVALID_ARGUMENT, "scene dict: bad JSON"))
        self.assertEqual(field_path_of(grpc.StatusCode.INVALID_ARGUMENT, "boundary.pins[0].vertex: 900 out of range"),
                         "boundary.pins[0].vertex")


class Retries(unittest.TestCase):
    def test_idempotent_calls_wait_for_a_starting_server(self):
        port = free_loopback_port()
        started = []
        # The daemon comes up while the client is backing off (0.2 s, 0.4 s, ... up to 5 s).
        starter = threading.Timer(START_DELAY_S, lambda: started.append(Daemon(listen=f"127.0.0.1:{port}")))
        with modalfold.Client(f"127.0.0.1:{port}", retry_attempts=PATIENT_ATTEMPTS) as early:
            with self.assertRaises(modalfold.ModalfoldError) as raised:
                early.create_session(small_scene_dict(*grid_sheet(2, 2, 0.05, 0.05)))
            self.assertEqual(raised.exception.code, grpc.StatusCode.UNAVAILABLE)  # never repeated
            starter.start()
            try:
                self.assertEqual(early.sessions(), [])
            finally:
                starter.join()
                for daemon_started in started:
                    daemon_started.stop()


class Authentication(unittest.TestCase):
    def test_token(self):
        with tempfile.TemporaryDirectory() as scratch:
            token_file = os.path.join(scratch, "token")
            with open(token_file, "w") as out:
                out.write(TOKEN + "\n")
            with Daemon("--auth-token-file", token_file) as secured:
                scene = small_scene_dict(*grid_sheet(2, 2, 0.05, 0.05))
                for token in (None, "wrong-token"):
                    with modalfold.Client(secured.address, token=token) as stranger:
                        with self.assertRaises(modalfold.ModalfoldError) as raised:
                            stranger.create_session(scene)
                        self.assertEqual(raised.exception.code, grpc.StatusCode.UNAUTHENTICATED)
                with modalfold.Client(secured.address, token=TOKEN) as member:
                    session = member.create_session(scene)
                    self.assertEqual(session.modes(7, shapes=False).rigid_mode_count, 6)
                    self.assertEqual(len(list(session.extrapolate(6, max_coefficient=0.01, steps=1))), 1)

    def test_tls(self):
        with tempfile.TemporaryDirectory() as scratch:
            key, cert = os.path.join(scratch, "key.pem"), os.path.join(scratch, "cert.pem")
            # A throw-away self-signed certificate for the loopback address.
            subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", key,
                            "-out", cert, "-days", "1", "-subj", "/CN=localhost",
                            "-addext", "subjectAltName=IP:127.0.0.1,DNS:localhost"],
                           check=True, capture_output=True, timeout=60)
            with Daemon("--tls-cert", cert, "--tls-key", key) as secured:
                with modalfold.Client(secured.address, tls_ca=cert) as trusted:
                    session = trusted.create_session(small_scene_dict(*grid_sheet(2, 2, 0.05, 0.05)))
                    self.assertEqual(session.vertex_count, 9)
                with modalfold.Client(secured.address, timeout=5) as plaintext:
                    with self.assertRaises(modalfold.ModalfoldError) as raised:
                        plaintext.sessions()
                    self.assertEqual(raised.exception.code, grpc.StatusCode.UNAVAILABLE)


if __name__ == "__main__":
    unittest.main()

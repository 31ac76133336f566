"""Extrapolation steps as they stream, and design jobs watched and cancelled."""

import time
import unittest

import numpy as np

from test_support import serve_small_sheet, stop_serving

FOLD_MODE = 6
MAX_FOLD_ANGLE_DEG = 45.0
FOLD_ANGLE_TOLERANCE_DEG = 0.5  # the schedule's default
STEPS = 6
# A design job that runs far longer than the test needs to cancel it (~20 ms an iteration).
LONG_DESIGN_ITERATIONS = 500


def setUpModule():
    global daemon, client, session
    daemon, client, session = serve_small_sheet(7, 5, 0.1, 0.07, 10)


def tearDownModule():
    stop_serving(daemon, client)


class Extrapolation(unittest.TestCase):
    def test_steps_stream_with_positions(self):
        run = session.extrapolate(FOLD_MODE, max_fold_angle=MAX_FOLD_ANGLE_DEG, steps=STEPS, fixed_steps=True)
        steps = list(run)
        self.assertEqual([s.step for s in steps], list(range(1, STEPS + 1)))
        self.assertIsNotNone(run.summary)
        self.assertTrue(run.summary.completed, run.summary.failure)
        self.assertEqual(run.summary.steps, STEPS)
        for step in steps:
            self.assertEqual(step.positions.shape, (session.vertex_count, 3))
            self.assertTrue(np.all(np.isfinite(step.positions)))
            self.assertTrue(step.converged)
        self.assertAlmostEqual(steps[-1].max_fold_angle_deg, MAX_FOLD_ANGLE_DEG, delta=FOLD_ANGLE_TOLERANCE_DEG)
        angles = [s.max_fold_angle_deg for s in steps]
        self.assertEqual(angles, sorted(angles))
        # Positions are centred; folding lifts the sheet out of its plane more at each step.
        heights = [np.ptp(s.positions[:, 2]) for s in steps]
        self.assertEqual(heights, sorted(heights))
        np.testing.assert_allclose(steps[-1].positions.mean(axis=0), 0, atol=1e-12)

    def test_positions_every_other_step_and_the_last(self):
        steps = list(session.extrapolate(FOLD_MODE, max_fold_angle=30, steps=5, fixed_steps=True,
                                         positions_every=2))
        self.assertEqual([s.step for s in steps if s.positions is not None], [2, 4, 5])

    def test_leaving_the_loop_cancels_the_stream(self):
        run = session.extrapolate({FOLD_MODE: 1.0, FOLD_MODE + 1: 0.5}, max_fold_angle=60,
                                  steps=40, fixed_steps=True)
        received = []
        for step in run:
            received.append(step.step)
            run.cancel()
        self.assertEqual(received, [1])
        self.assertIsNone(run.summary)
        # The session still serves after the cancelled call.
        self.assertEqual(len(list(session.extrapolate(FOLD_MODE, max_coefficient=0.01, steps=1,
                                                      fixed_steps=True))), 1)


class Design(unittest.TestCase):
    def test_design_runs_to_its_iteration_limit(self):
        job = session.design([6, 7], sphere=((0, 0, 0.02), 0.01), initial_coefficients=[0.1, 0.05],
                             max_iterations=4)
        iterations = list(job)
        self.assertEqual(job.state, "SUCCEEDED")
        self.assertEqual([i.iteration for i in iterations], list(range(len(job.job.history))))
        self.assertEqual(iterations[-1].coefficients.shape, (2,))
        self.assertLess(iterations[-1].objective, iterations[0].objective)
        self.assertEqual(len(job.result.coefficients), 2)
        self.assertEqual(client.job(job.id).state, "SUCCEEDED")

    def test_cancel_stops_a_running_job(self):
        job = session.design([6, 7], box=((-0.02, -0.02, -0.01), (0.02, 0.02, 0.01)),
                             initial_coefficients=[0.1, 0.05], max_iterations=LONG_DESIGN_ITERATIONS)
        started = time.monotonic()
        seen = []
        for iteration in job:
            seen.append(iteration.iteration)
            if len(seen) == 2:
                self.assertEqual(job.cancel().id, job.id)
        self.assertEqual(job.state, "CANCELLED")
        self.assertTrue(job.done)
        self.assertEqual(job.result.stop_reason, "cancelled")
        self.assertLess(len(job.job.history), LONG_DESIGN_ITERATIONS)
        self.assertEqual(seen, list(range(len(seen))))
        self.assertLess(time.monotonic() - started, 60)


if __name__ == "__main__":
    unittest.main()

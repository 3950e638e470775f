#!/usr/bin/env python3
"""SC node in free-run with the "not attracted" profile: one output per pose tick with the latest
command, v_sc = 0 while the user does not command, zero and NO_INPUT once the command is older than input_timeout."""

import os
import sys
import unittest

import numpy as np
import rospy
import rostest
from test_sc import GOOD_GOALS, X0, Graph

from hybrid_sa.protocol.params import load_defaults
from hybrid_sa.protocol.status import SCStatus

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
from statuses import StatusRecorder  # noqa: E402


class ScFreeRunTest(unittest.TestCase):
    def test_latest_command_per_tick_zero_without_command_and_when_stale(self):
        status = StatusRecorder(["/sc/status"])
        g = Graph("", free_run=True)
        g.wait_connected()
        status.wait_connected()
        g.set_goals(GOOD_GOALS, ["box0", "box1"])

        u = np.array([0.1, -0.05, 0.0])
        g.tick(X0, u)  # the command, then ticks that only carry the pose
        p_last = 0.5
        for _ in range(10):
            _, v, _, p, _ = g.tick(X0, None)
            self.assertGreater(np.linalg.norm(v - u), 0.0)  # assisted
            self.assertGreater(float(v @ u), 0.0)
            self.assertGreater(p[1], p_last)  # each tick is one more update with the latest command
            p_last = p[1]

        _, v, _, _, _ = g.tick(X0, np.zeros(3))
        np.testing.assert_array_equal(v, np.zeros(3))  # not attracted: no command, no motion
        _, v, _, _, _ = g.tick(X0, None)
        np.testing.assert_array_equal(v, np.zeros(3))

        g.tick(X0, u)
        limit = load_defaults("sc")["input_timeout"]
        fresh_until = None
        for k in range(1, 31):  # ticks of 1/60 s: the command lives input_timeout (0.25 s), not longer
            stamp, v, _, _, _ = g.tick(X0, None)
            if k / 60.0 < limit - 1e-3:
                self.assertGreater(np.linalg.norm(v), 0.0, "tick %d after the command" % k)
                fresh_until = stamp
            elif k / 60.0 > limit + 1e-3:
                np.testing.assert_array_equal(v, np.zeros(3), "tick %d after the command" % k)
        stale = status.wait_for("/sc/status", SCStatus.NO_INPUT)
        self.assertGreater(stale.header.stamp, fresh_until, "NO_INPUT while the command was fresh")


if __name__ == "__main__":
    rospy.init_node("test_sc_freerun")
    rostest.rosrun("hybrid_sa", "test_sc_freerun", ScFreeRunTest)

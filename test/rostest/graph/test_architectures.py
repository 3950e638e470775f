#!/usr/bin/env python3
"""The architectures on the real graph (launch/sim.launch: PyBullet simulator and camera, OctoMap,
AprilTag goals, simulated user, SC, CA, blend, trial supervisor), lockstep, sim1_central, a user
re-aimed at box0 every tick (sim_tick, error 0). The straight line from the gripper's start
(0.40, 0) to box0 (0.95, 0.25) passes 0.116 m from the prism's axis, less than the prism's
circumradius (0.07) plus the gripper's radius (0.055): the user heads into the obstacle.

~case (one per .test, each its own graph):
  sc      the shared control alone drives the gripper into the obstacle (a contact with it);
  direct  SC to CA: no contact with the obstacle, the goal reached;
  hybrid  no contact, the goal reached, w_ca near 0 at the start, > 0.5 near the obstacle, near 0 again
          after it;
  kill_ca hybrid, the CA node killed (SIGKILL of its pid: a crash, no goodbye) while it steers around
          the obstacle: the blend's watchdog commands zero and the gripper stops within a short time,
          the simulator still ticking; no contact.
The launch runs with supervisor_required:=false, so the graph outlives the trial and this test ends it.
"""

import os
import signal
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped, TwistStamped

from hybrid_sa.msg import BlendWeights, Contact, TrialResult
from hybrid_sa.protocol.world import load_world
from hybrid_sa.ros.conversions import pose_to_position, twist_to_array

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)
from harness import node_pid  # noqa: E402,F401  (also for test_faults)

CASE = None  # set from ~case in __main__
RESULT_WAIT = 200.0  # wall s for the trial's result, a failure bound (start-up ~3 s, a trial a few s on
#                            2 cores; several times that on a loaded machine)
NEAR = 0.25  # m from the obstacle's axis (in the plane): "near the obstacle"
KILL_AT = 0.5  # kill the CA once w_ca exceeds this (it is steering around the obstacle)
STOP_WITHIN = 0.25  # s sim time after the kill by which the gripper must have stopped
STILL = 1e-3  # m: spread of the gripper positions that counts as stopped
STILL_TICKS = 20  # ticks observed after that (the simulator must keep ticking)


def planar_distance(p, q):
    return float(np.linalg.norm(np.asarray(p)[:2] - np.asarray(q)[:2]))


class ArchitecturesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        world = load_world(rospy.get_param("~world"))
        cls.obstacle = world["obstacles"][0]
        cls.start = np.array(world["robot"]["gripper_start"])
        cls.lock = harness.Events()  # the recorded messages' lock; waits wake on each of them
        cls.poses, cls.contacts, cls.weights, cls.blend_cmd, cls.ca_cmd = [], [], {}, {}, {}
        cls.result = None
        rospy.Subscriber("/ur/gripper_pose", PoseStamped, cls.on_pose, queue_size=2000)
        rospy.Subscriber("/ur/contacts", Contact, cls.on_contact, queue_size=2000)
        rospy.Subscriber("/blend/weights", BlendWeights, cls.on_weights, queue_size=2000)
        rospy.Subscriber("/blend/cmd_vel", TwistStamped, cls.on_velocity, cls.blend_cmd, queue_size=2000)
        rospy.Subscriber("/ca/cmd_vel", TwistStamped, cls.on_velocity, cls.ca_cmd, queue_size=2000)
        rospy.Subscriber("/trial/result", TrialResult, cls.on_result)

    @classmethod
    def on_pose(cls, msg):
        with cls.lock:
            cls.poses.append((msg.header.stamp.to_sec(), time.monotonic(), pose_to_position(msg)))
            cls.lock.notify_all()

    @classmethod
    def on_contact(cls, msg):
        with cls.lock:
            cls.contacts.append((msg.header.stamp.to_sec(), msg.body_a, msg.body_b))
            cls.lock.notify_all()

    @classmethod
    def on_weights(cls, msg):
        with cls.lock:
            cls.weights[msg.header.stamp.to_sec()] = msg.w_ca
            cls.lock.notify_all()

    @classmethod
    def on_velocity(cls, msg, store):
        with cls.lock:
            store[msg.header.stamp.to_sec()] = twist_to_array(msg)
            cls.lock.notify_all()

    @classmethod
    def on_result(cls, msg):
        with cls.lock:
            cls.result = msg
            cls.lock.notify_all()

    def wait_for(self, condition, timeout, what):
        """Waits on the recorded messages until condition() holds; fails naming what after timeout s wall."""
        return self.lock.wait_until(condition, timeout, what)

    def trial(self):
        """Waits for the trial's result; returns it, the poses and the obstacle contacts up to its end."""
        self.wait_for(lambda: self.result is not None, RESULT_WAIT, "/trial/result")
        r, end = self.result, self.result.header.stamp.to_sec()
        with self.lock:
            poses = [(t, p) for t, _, p in self.poses if t <= end + 1e-6]
            hits = [c for c in self.contacts if c[0] <= end + 1e-6 and self.obstacle["name"] in c[1:]]
        self.assertLess(np.linalg.norm(poses[0][1] - self.start), 0.005, "the test missed the trial's first ticks")
        print(
            "%s: %s after %.2f s sim time, %d collision(s), %d contact message(s) with %s, final distance "
            "%.3f m" % (CASE, r.reason, r.time_s, r.collisions, len(hits), self.obstacle["name"], r.final_distance_m)
        )
        return r, poses, hits

    def distance_to_obstacle(self, position):
        return planar_distance(position, self.obstacle["position"])

    def assert_around_and_there(self, r, poses, hits):
        self.assertEqual(hits, [], "the gripper touched the obstacle")
        self.assertEqual(r.collisions, 0)
        self.assertTrue(r.success, r.reason)
        # it went past the obstacle, not merely stayed away from it
        self.assertGreater(poses[-1][1][0], self.obstacle["position"][0] + self.obstacle["radius"])

    def test_architecture(self):
        getattr(self, "case_" + CASE)()

    def case_sc(self):
        r, poses, hits = self.trial()
        self.assertGreater(len(hits), 0, "the shared control alone never touched the obstacle")
        self.assertGreaterEqual(r.collisions, 1)
        self.assertFalse(r.success)  # pushed against the prism until the time-out

    def case_direct(self):
        self.assert_around_and_there(*self.trial())

    def case_hybrid(self):
        r, poses, hits = self.trial()
        self.assert_around_and_there(r, poses, hits)
        with self.lock:
            weights, ca_cmd = dict(self.weights), dict(self.ca_cmd)
        series = [
            (self.distance_to_obstacle(p), weights[t], np.any(ca_cmd[t][:2] != 0.0))
            for t, p in poses
            if t in weights and t in ca_cmd
        ]
        self.assertGreater(len(series), 0.9 * len(poses), "blend weights or v_ca missing for many ticks")
        d, w_ca, steering = (np.array(c) for c in zip(*series))
        # The first ticks may come before the CA has its map (it commands zero and says so): a stop,
        # w_ca ~1 (blend.yaml stop_angle). The weights are judged from the CA's first planar command on.
        mapless = int(np.argmax(steering))
        d, w_ca = d[mapless:], w_ca[mapless:]
        print(
            "hybrid: %d tick(s) before the CA had its map; then w_ca %.3f, max %.3f at %.3f m from the "
            "obstacle, %.3f at the end" % (mapless, w_ca[0], w_ca.max(), d[np.argmax(w_ca)], w_ca[-1])
        )
        self.assertLess(w_ca[:10].max(), 0.1, "CA weighted in from the start, far from the obstacle")
        self.assertGreater(w_ca[d < NEAR].max(), 0.5, "the weights never moved towards CA near the obstacle")
        self.assertLess(w_ca[d >= NEAR].max(initial=0.0), 0.5, "CA favoured away from the obstacle")
        passed = np.flatnonzero(d < NEAR)[-1] + 1  # first tick after the last one near the obstacle
        self.assertLess(passed, len(d), "the gripper never left the obstacle's neighbourhood")
        self.assertLess(w_ca[passed:].max(), 0.1, "the weights did not return to SC after the obstacle")

    def case_kill_ca(self):
        def steering():
            with self.lock:
                return any(
                    w > KILL_AT and t in self.ca_cmd and np.any(self.ca_cmd[t][:2] != 0.0)
                    for t, w in self.weights.items()
                )  # a stopped CA (no map yet) is not steering

        self.wait_for(steering, RESULT_WAIT, "the CA steering (w_ca > %.1f)" % KILL_AT)
        pid = node_pid("/ca")
        os.kill(pid, signal.SIGKILL)
        killed = time.monotonic()
        with self.lock:
            kill_tick = self.poses[-1][0]
            w_ca_before = max(w for t, w in self.weights.items() if t <= kill_tick)

        def ticks_after():
            with self.lock:
                return [(t, p) for t, _, p in self.poses if t >= kill_tick + STOP_WITHIN - 1e-6]

        self.wait_for(
            lambda: len(ticks_after()) >= STILL_TICKS,
            120.0,
            "%d ticks after the kill (the blend's zero never came?)" % STILL_TICKS,
        )
        with self.lock:
            poses, blend_cmd = list(self.poses), dict(self.blend_cmd)
            hits = [c for c in self.contacts if self.obstacle["name"] in c[1:]]
        before = [p for t, _, p in poses if kill_tick - 0.2 <= t <= kill_tick]
        after = ticks_after()
        moving = [(t, p) for t, _, p in poses if t > kill_tick]
        moved = [t for (t, p), (_, q) in zip(moving, moving[1:]) if np.linalg.norm(q - p) > 1e-4]
        print(
            "kill_ca: killed CA (pid %d) at tick %.3f, %.2f m from the obstacle, w_ca up to %.3f; the gripper "
            "moved for %.3f s sim time after it; %d ticks after +%.2f s in %.2f s wall since the kill"
            % (
                pid,
                kill_tick,
                self.distance_to_obstacle(before[-1]),
                w_ca_before,
                (moved[-1] - kill_tick) if moved else 0.0,
                len(after),
                STOP_WITHIN,
                time.monotonic() - killed,
            )
        )
        with self.assertRaises(ProcessLookupError):
            os.kill(pid, 0)
        self.assertLess(self.distance_to_obstacle(before[-1]), NEAR, "killed away from the obstacle")
        self.assertGreater(np.linalg.norm(before[-1] - before[0]), 0.005, "the gripper was not moving before")
        spread = np.ptp(np.array([p for _, p in after]), axis=0)
        self.assertLess(np.linalg.norm(spread), STILL, "the gripper kept moving after the CA died")
        zeros = [blend_cmd[t] for t, _ in after if t in blend_cmd]
        self.assertGreater(len(zeros), 0.9 * len(after))
        self.assertTrue(all(np.all(v == 0.0) for v in zeros), "the blend did not command zero")
        self.assertEqual(hits, [], "the gripper touched the obstacle")


if __name__ == "__main__":
    rospy.init_node("test_architectures")
    CASE = rospy.get_param("~case")
    rostest.rosrun("hybrid_sa", "test_architectures_" + CASE, ArchitecturesTest)

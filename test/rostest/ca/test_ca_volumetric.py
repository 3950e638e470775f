#!/usr/bin/env python3
"""ca_mode volumetric on a real master (ca_volumetric.test): before the 3D map zero; a wall across the way
is passed over at the user's speed; a description whose arm cannot be approximated, a map without height
information and a goal inside the inflated volume each give zero commands and the status code of the cause;
the goal-aware CA (hybrid_goal) in volumetric mode, with no way round the wall on the map, answers exactly
what the volumetric CA does, with the belief of every tick on time; every CA keeps running."""

import os
import sys
import unittest

import numpy as np
import pybullet as p
import rosnode
import rospy
import rostest
from geometry_msgs.msg import Point, PoseStamped, TwistStamped
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, PointCloud2

from hybrid_sa.msg import ClearRegion, Goal, GoalArray, GoalBelief
from hybrid_sa.protocol.params import node_defaults
from hybrid_sa.protocol.status import CAStatus
from hybrid_sa.ros.conversions import array_to_twist, make_pose, make_pose_stamped, twist_to_array
from hybrid_sa.ros.volumetric import leaves_to_cloud
from hybrid_sa.sim.robot import Robot

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)
from statuses import StatusRecorder  # noqa: E402

RES = 0.01
LO, HI = np.array([0.2, -0.4, 0.0]), np.array([1.2, 0.4, 0.5])
WALL = (0.65, 0.70, 0.14)  # x from, x to, top
GOALS = {"box0": (0.95, 0.25), "box1": (0.95, -0.25)}
CUBE = 0.07
START = np.array([0.52, 0.0, 0.12])  # in front of the wall
V_USER = np.array([0.1, 0.0, 0.0])  # straight at it


def leaves(flat=False):
    """1 cm leaves over the map: the wall and both cubes occupied, the rest free (flat: one layer only)."""
    axes = [np.arange(LO[a], HI[a], RES) + RES / 2 for a in range(3)]
    if flat:
        axes[2] = axes[2][10:11]
    x, y, z = (v.ravel() for v in np.meshgrid(*axes, indexing="ij"))
    occupied = (x >= WALL[0]) & (x <= WALL[1]) & (z <= WALL[2])
    for gx, gy in GOALS.values():
        occupied |= (np.abs(x - gx) <= CUBE / 2) & (np.abs(y - gy) <= CUBE / 2) & (z <= CUBE)
    keep = z >= 0.02
    return np.column_stack([x, y, z])[keep], np.full(keep.sum(), RES), occupied[keep]


def projected_map():
    n = np.rint((HI[:2] - LO[:2]) / RES).astype(int)
    xs = LO[0] + (np.arange(n[0]) + 0.5) * RES
    grid = np.zeros((n[1], n[0]), np.int8)
    grid[:, (xs >= WALL[0]) & (xs <= WALL[1])] = 100
    msg = OccupancyGrid()
    msg.header.frame_id = "world"
    msg.info.resolution, msg.info.width, msg.info.height = RES, int(n[0]), int(n[1])
    msg.info.origin.position.x, msg.info.origin.position.y = LO[:2]
    msg.info.origin.orientation.w = 1.0
    msg.data = grid.ravel().tolist()
    return msg


def goal_array(inside=False):
    goals = []
    for gid, (x, y) in GOALS.items():
        target = (0.675, 0.0, 0.10) if inside else (x, y, CUBE + 0.05)  # inside: in the wall
        goals.append(
            Goal(
                id=gid,
                pose=make_pose((x, y, CUBE / 2), (0, 0, 0, 1)),
                size=CUBE,
                targets=[make_pose(target, (0, 0, 0, 1))],
            )
        )
    out = GoalArray(goals=goals)
    out.header.frame_id = "world"
    return out


class CaVolumetricTest(unittest.TestCase):
    CAS = ("/ca", "/badarm/ca", "/flat/ca", "/goalin/ca", "/goal/ca")

    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_ca_volumetric")
        cls.cond = harness.Events()
        cls.out = {ns: {} for ns in cls.CAS}
        client = p.connect(p.DIRECT)
        cls.robot = Robot(client, node_defaults("ur_control").arm)
        cls.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        cls.pose_pub = rospy.Publisher("/ur/gripper_pose", PoseStamped, queue_size=10)
        cls.joint_pub = rospy.Publisher("/joint_states", JointState, queue_size=10)
        cls.user_pub = rospy.Publisher("/user/cmd_vel", TwistStamped, queue_size=10)
        cls.belief_pub = rospy.Publisher("/sc/belief", GoalBelief, queue_size=10)
        cls.map_pub = rospy.Publisher("/octomap/projected_map", OccupancyGrid, queue_size=1, latch=True)
        cls.leaves_pub = rospy.Publisher("/octomap/leaves", PointCloud2, queue_size=1, latch=True)
        cls.flat_pub = rospy.Publisher("/flat/octomap/leaves", PointCloud2, queue_size=1, latch=True)
        cls.clear_pubs = [
            rospy.Publisher(ns.replace("/ca", "") + "/ca/clear", ClearRegion, queue_size=10) for ns in cls.CAS
        ]
        cls.goal_pubs = {
            ns: rospy.Publisher(ns.replace("/ca", "") + "/goals", GoalArray, queue_size=1, latch=True) for ns in cls.CAS
        }
        subs = [
            rospy.Subscriber(ns + "/cmd_vel", TwistStamped, cls.on_output, callback_args=ns, queue_size=50)
            for ns in cls.CAS
        ]
        cls.statuses = StatusRecorder([ns + "/status" for ns in cls.CAS])
        cls.t = 1.0
        harness.wait_connected(
            [(pub, 5) for pub in (cls.pose_pub, cls.user_pub, cls.joint_pub, cls.map_pub)],
            60.0,
            "the five CAs subscribed",
        )
        harness.wait_connected(
            cls.clear_pubs + list(cls.goal_pubs.values()), 60.0, "each CA subscribed to its goals and clear squares"
        )
        harness.wait_connected(subs + cls.statuses.subs, 60.0, "this test subscribed to the CAs' commands and statuses")

    @classmethod
    def on_output(cls, msg, ns):
        with cls.cond:
            cls.out[ns].setdefault(msg.header.stamp, twist_to_array(msg))
            cls.cond.notify_all()

    def tick(self, position, v_user=V_USER):
        CaVolumetricTest.t += 1.0 / 60.0
        stamp = rospy.Time.from_sec(round(CaVolumetricTest.t, 6))
        self.robot.place(np.asarray(position, float))
        names, positions, velocities = self.robot.joint_states()
        js = JointState(name=list(names), position=positions, velocity=velocities)
        js.header.stamp = stamp
        self.clock_pub.publish(Clock(clock=stamp))
        self.pose_pub.publish(make_pose_stamped(position, (1, 0, 0, 0), stamp, "base_link"))
        self.joint_pub.publish(js)
        self.user_pub.publish(array_to_twist(v_user, stamp))
        belief = GoalBelief(ids=sorted(GOALS), probabilities=[0.9, 0.1])  # the SC's, after its v_sc of this tick
        belief.header.stamp = stamp
        self.belief_pub.publish(belief)
        return stamp

    def answers(self, stamp, timeout=30.0):
        def missing():
            return [ns for ns in self.CAS if stamp not in self.out[ns]]

        self.cond.wait_until(
            lambda: not missing(), timeout, lambda: "an answer stamped %.3f from %s" % (stamp.to_sec(), missing())
        )
        return {ns: self.out[ns][stamp] for ns in self.CAS}

    def test_1_zero_before_the_3d_map(self):
        self.map_pub.publish(projected_map())  # the planar map alone does not do: it has no height
        harness.apart(0.5)  # (the CAs say nothing on taking it)
        out = self.answers(self.tick(START))
        for ns in self.CAS:
            np.testing.assert_array_equal(out[ns], np.zeros(3))
        for ns in self.CAS:
            self.statuses.wait_for(ns + "/status", CAStatus.NO_MAP, detail="waiting for the 3D map", current=True)

    def test_2_over_the_wall_and_the_bad_inputs(self):
        for ns, pub in self.goal_pubs.items():
            pub.publish(goal_array(inside=ns == "/goalin/ca"))
        stamp = rospy.Time.from_sec(CaVolumetricTest.t)
        for pub in self.clear_pubs:
            for x, y in GOALS.values():
                region = ClearRegion(center=Point(x, y, CUBE / 2), side=CUBE + 0.06)
                region.header.frame_id, region.header.stamp = "world", stamp
                pub.publish(region)
        cloud = leaves_to_cloud(*leaves(), stamp, "world")
        self.leaves_pub.publish(cloud)
        self.flat_pub.publish(leaves_to_cloud(*leaves(flat=True), stamp, "world"))

        def built():  # the 3D cost takes a moment to build: a tick every 0.2 s until both CAs steer
            out = self.answers(self.tick(START))
            return out if np.any(out["/ca"]) and np.any(out["/goal/ca"]) else None

        out = harness.wait_until(built, 90.0, "/ca and /goal/ca commanding (the 3D cost built)", poll=0.2)
        v = out["/ca"]
        self.assertGreater(v[2], 0.03, "not up over the wall: %s" % v)
        self.assertGreater(v[0], 0.0)
        self.assertAlmostEqual(np.linalg.norm(v), np.linalg.norm(V_USER), places=9)
        for ns in ("/badarm/ca", "/flat/ca", "/goalin/ca"):
            np.testing.assert_array_equal(out[ns], np.zeros(3), err_msg=ns)
        # the wall has no gap: no way round to the goals on the map, no goal term, the volumetric CA's answer
        np.testing.assert_array_equal(out["/goal/ca"], v, err_msg="goal-aware CA without goal information")
        self.assertNotIn("BELIEF_LATE", self.statuses.names("/goal/ca/status"), "the goal-aware CA waited for a belief")
        self.statuses.wait_for("/ca/status", CAStatus.OK, current=True)
        self.statuses.wait_for(
            "/badarm/ca/status", CAStatus.ARM_MODEL_UNUSABLE, detail="cannot be approximated", current=True
        )
        self.statuses.wait_for("/flat/ca/status", CAStatus.NO_3D_MAP, detail="no height information", current=True)
        self.statuses.wait_for(
            "/goalin/ca/status", CAStatus.GOAL_IN_VOLUME, detail="inside the inflated volume", current=True
        )

    def test_3_all_still_running(self):
        out = self.answers(self.tick(START + [0.0, 0.0, 0.1]))
        self.assertTrue(np.any(out["/ca"]))
        for ns in self.CAS:
            self.assertTrue(rosnode.rosnode_ping(ns, max_count=1), ns)


if __name__ == "__main__":
    rostest.rosrun("hybrid_sa", "ca_volumetric", CaVolumetricTest)

#!/usr/bin/env python3
"""Perception on the simulated camera in every world of config/worlds/ (thesis chapter 3):

- goals: each world goal detected (its id) within 1 cm of the world file; one clear square per goal;
- map: occupied cells in the gripper's workspace (goal squares cleared) match the obstacles' true
  footprints (IoU >= 0.8); the table away from the obstacles (> 2 cells), the goals after
  clearing and the parked gripper's column are not occupied; the workspace is mostly seen free.
"""

import os
import sys
import unittest

import numpy as np
import rospy
import rostest
from nav_msgs.msg import OccupancyGrid
from std_srvs.srv import Empty

from hybrid_sa.msg import ClearRegion, GoalArray
from hybrid_sa.perception.occupancy import ProjectedMap, cell_centres, inside_footprint
from hybrid_sa.protocol import obstacle_motion
from hybrid_sa.protocol.params import load_defaults
from hybrid_sa.protocol.world import available_worlds, load_world
from hybrid_sa.ros.conversions import pose_to_position
from hybrid_sa.ros.sensors import occupancy_grid_to_array
from hybrid_sa.srv import ResetWorld

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)

FIRST = "sim1_central"  # the world perception_sim.test starts the simulator in
OCTOMAP = load_defaults("octomap")
TAGS = load_defaults("goal_detector")


def dilate(mask, cells):
    out = mask.copy()
    for _ in range(cells):
        grown = out.copy()
        grown[1:, :] |= out[:-1, :]
        grown[:-1, :] |= out[1:, :]
        grown[:, 1:] |= out[:, :-1]
        grown[:, :-1] |= out[:, 1:]
        out = grown
    return out


def evaluate_map(world, pm):
    """(IoU, stray occupied cells, parked column occupied, free fraction) of a projected map."""
    xy = cell_centres(pm)
    ws = world["robot"]["workspace"]
    in_ws = np.all((xy >= ws["min"][:2]) & (xy <= ws["max"][:2]), axis=-1)
    cleared = np.zeros(pm.grid.shape, bool)
    for g in world["goals"]:
        half = g["size"] / 2.0 + TAGS["clear_margin"]
        cleared |= np.all(np.abs(xy - g["position"][:2]) < half, axis=-1)
    truth = np.zeros(pm.grid.shape, bool)
    for o in world.get("obstacles", []):
        if not obstacle_motion.parse(o)[0].present(0.0):  # appears later (issue 33): not in the first cloud
            continue
        z = o["position"][2]
        half_height = (o["size"][2] if o["shape"] == "box" else o["height"]) / 2.0
        if z + half_height > OCTOMAP["occupancy_min_z"] and z - half_height < OCTOMAP["occupancy_max_z"]:
            truth |= inside_footprint(o, xy)
    occupied = (pm.grid == 100) & in_ws & ~cleared
    truth &= in_ws & ~cleared
    union = np.count_nonzero(occupied | truth)
    iou = np.count_nonzero(occupied & truth) / union if union else 1.0
    stray = np.count_nonzero(occupied & ~dilate(truth, 2))
    park = world["robot"]["park"]
    i, j = np.floor((np.asarray(park[:2]) - pm.origin) / pm.resolution).astype(int)
    parked = bool(pm.grid[j, i] == 100 and not truth[j, i])
    rest = in_ws & ~dilate(truth, 2) & ~cleared
    free = np.count_nonzero((pm.grid == 0) & rest) / max(1, np.count_nonzero(rest))
    return iou, stray, parked, free


class PerceptionSimTest(unittest.TestCase):
    def setUp(self):
        self.cond = harness.Events()
        self.maps, self.goals = [], []
        rospy.Subscriber("/octomap/projected_map", OccupancyGrid, self.on_message, self.maps)
        rospy.Subscriber("/goals", GoalArray, self.on_message, self.goals)

    def on_message(self, msg, store):
        with self.cond:
            store.append(msg)
            self.cond.notify_all()

    def wait_outputs(self, maps, goals, timeout, world):
        self.cond.wait_until(
            lambda: len(self.maps) > maps and len(self.goals) > goals,
            timeout,
            lambda: (
                "%s: a new projected map and goals (new maps %d, goals %d)"
                % (world, len(self.maps) - maps, len(self.goals) - goals)
            ),
        )
        return self.maps[-1], self.goals[-1]

    def clears(self, n):
        """The clear squares a new subscriber gets (latched), once n came."""
        got = []
        sub = rospy.Subscriber("/ca/clear", ClearRegion, self.cond.recorder(got))
        try:
            self.cond.wait_until(lambda: len(got) >= n, 30.0, lambda: "%d ca/clear squares (got %d)" % (n, len(got)))
        finally:
            sub.unregister()
        return got

    def check_world(self, name, grid_msg, goals_msg, report):
        world = load_world(name)
        found = {g.id: pose_to_position(g.pose) for g in goals_msg.goals}
        for g in world["goals"]:
            self.assertIn(g["id"], found, "%s: goal %s not detected" % (name, g["id"]))
            error = np.linalg.norm(found[g["id"]] - g["position"])
            report.append("%s %s: %.1f mm" % (name, g["id"], error * 1e3))
            self.assertLess(error, 0.01, "%s: %s detected %.1f mm from the world file" % (name, g["id"], error * 1e3))
        clears = self.clears(len(world["goals"]))
        self.assertEqual(len(clears), len(world["goals"]), "%s: clear squares" % name)
        grid, resolution, origin = occupancy_grid_to_array(grid_msg)
        iou, stray, parked, free = evaluate_map(world, ProjectedMap(grid, resolution, origin))
        report.append("%s map: IoU %.3f, %d stray cells, workspace %.0f%% free" % (name, iou, stray, 100 * free))
        self.assertGreaterEqual(iou, 0.8, "%s: obstacle footprint IoU %.3f" % (name, iou))
        self.assertEqual(stray, 0, "%s: %d occupied cells away from the obstacles" % (name, stray))
        self.assertFalse(parked, "%s: the parked gripper is in the map" % name)
        self.assertGreater(free, 0.9, "%s: only %.0f%% of the workspace seen free" % (name, 100 * free))

    def test_every_world(self):
        # then back to the first: every run switches world through ~reset at least once
        worlds = [FIRST] + [w for w in available_worlds() if w != FIRST] + [FIRST]
        report = []
        grid_msg, goals_msg = self.wait_outputs(0, 0, 120.0, FIRST)
        self.check_world(FIRST, grid_msg, goals_msg, report)
        reset_sim = rospy.ServiceProxy("/ur_control/reset", ResetWorld)
        reset_map = rospy.ServiceProxy("/octomap/reset", Empty)
        reset_goals = rospy.ServiceProxy("/goal_detector/reset", Empty)
        for name in worlds[1:]:
            maps, goals = len(self.maps), len(self.goals)
            reset_map()
            reset_goals()
            result = reset_sim(name)
            self.assertTrue(result.success, result.message)
            grid_msg, goals_msg = self.wait_outputs(maps, goals, 90.0, name)
            self.check_world(name, grid_msg, goals_msg, report)
        rospy.loginfo("perception_sim: %s", "; ".join(report))
        print("\n".join(report))


if __name__ == "__main__":
    rospy.init_node("test_perception_sim")
    rostest.rosrun("hybrid_sa", "test_perception_sim", PerceptionSimTest)

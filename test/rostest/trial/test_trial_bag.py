#!/usr/bin/env python3
"""scripts/run_sim end to end (the default hybrid sim_tick trial, record:=true, a results folder that
does not exist yet): exit 0 without roslaunch's "REQUIRED process" banner; the bag it prints holds one
message per tick on every per-tick topic, as many as the printed outcome, the JSON and the CSV count,
the last pose is the deciding tick (the result's stamp) and nothing moves after it; a second run of
the same trial, batched with a repeat of it (one launch, world reset between), gives bags with the
same messages per topic (the repeat's: the same per-tick counts); results:=<a file>/x exits 1 naming
the folder."""

import json
import os
import re
import subprocess
import tempfile
import unittest

import rosbag
import rospy
import rostest

from hybrid_sa.protocol.ports import free_port
from hybrid_sa.protocol.trial import read_series_csv

TICK_TOPICS = (
    "/ur/gripper_pose",
    "/tf",
    "/joint_states",
    "/user/cmd_vel",
    "/sc/cmd_vel",
    "/ca/cmd_vel",
    "/blend/cmd_vel",
    "/blend/weights",
)
OUTCOME = re.compile(r"^trial (\S+): .* \((\d+) ticks in", re.M)


def run_sim(*args):
    """One run of make sim's launcher on its own master; (exit code, stdout + stderr)."""
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % free_port())
    p = subprocess.run(
        ["rosrun", "hybrid_sa", "run_sim", "record:=true"] + list(args),
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )  # a failure bound (wall)
    return p.returncode, p.stdout + p.stderr


def bag_counts(path):
    """Messages per topic, and the stamps of the poses."""
    with rosbag.Bag(path) as bag:
        counts = {t: info.message_count for t, info in bag.get_type_and_topic_info().topics.items()}
        poses = [m.header.stamp.to_sec() for _, m, _ in bag.read_messages(topics=["/ur/gripper_pose"])]
        results = [m for _, m, _ in bag.read_messages(topics=["/trial/result"])]
    return counts, poses, results


class TrialBagTest(unittest.TestCase):
    def check_trial(self, out, name, ticks):
        """The trial's bag, JSON and CSV agree with the printed tick count; its per-topic counts."""
        counts, poses, results = bag_counts(os.path.join(out, "bags", name + ".bag"))
        with open(os.path.join(out, "series", name + ".json")) as f:
            saved = json.load(f)
        series = read_series_csv(os.path.join(out, "series", name + ".csv"))
        self.assertEqual(saved["wall"]["ticks"], ticks)
        self.assertEqual(len(series["t"]), ticks)
        for topic in TICK_TOPICS:
            self.assertEqual(
                counts.get(topic), ticks, "%s: %s messages for %d ticks" % (topic, counts.get(topic), ticks)
            )
        self.assertEqual(len(results), 1)
        self.assertAlmostEqual(poses[-1], results[0].header.stamp.to_sec(), places=6)  # the deciding tick
        self.assertAlmostEqual(poses[-1] - poses[0], saved["time_s"], places=6)
        self.assertEqual((results[0].reason, saved["reason"]), ("success", "success"))
        for topic in ("/tf_static", "/goals", "/octomap/projected_map", "/ca/costmap", "/camera/color/image_raw"):
            self.assertGreaterEqual(counts.get(topic, 0), 1, topic)  # the latched start of the trial
        for node in ("ur_control", "octomap", "sc", "ca", "blend", "sim_input"):  # what rviz on the bag shows
            self.assertGreaterEqual(counts.get("/%s/status" % node, 0), 1, "no status of %s in the bag" % node)
        return {t: n for t, n in counts.items() if not t.endswith("/status")}  # (status changes: not per tick)

    def test_bags_end_with_their_trial(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "new", "results")  # the bags folder is created where missing
            code, log = run_sim("results:=" + out)
            self.assertEqual(code, 0, log[-3000:])
            self.assertNotIn("REQUIRED process", log)
            ((name, ticks),) = OUTCOME.findall(log)
            self.assertIn("bag: %s" % os.path.join(out, "bags", name + ".bag"), log)
            first = self.check_trial(out, name, int(ticks))

            # The same trial again, first of a batch of two (one bag per trial, the world reset between).
            batch = os.path.join(tmp, "batch")
            code, log = run_sim("results:=" + batch, "trial_name:=again", "trials:=box0:0 box1:0")
            self.assertEqual(code, 0, log[-3000:])
            outcomes = OUTCOME.findall(log)
            self.assertEqual([n for n, _ in outcomes], ["again-box0-e+0", "again-box1-e+0"])
            again = self.check_trial(batch, outcomes[0][0], int(outcomes[0][1]))
            self.assertEqual(again, first, "two identical runs, different bags")
            self.check_trial(batch, outcomes[1][0], int(outcomes[1][1]))
            self.assertEqual(
                sorted(os.listdir(os.path.join(batch, "bags"))),
                [
                    "again-box0-e+0.bag",
                    "again-box0-e+0.provenance.json",
                    "again-box1-e+0.bag",
                    "again-box1-e+0.provenance.json",
                ],
            )
            sidecars = [json.load(open(os.path.join(batch, "bags", n + ".provenance.json"))) for n, _ in outcomes]
            series = json.load(open(os.path.join(batch, "series", outcomes[0][0] + ".json")))
            self.assertEqual(sidecars[0], sidecars[1], "one launch, one provenance")
            self.assertEqual(sidecars[0]["id"], series["provenance"]["id"], "bag and series disagree")

            with open(os.path.join(tmp, "a_file"), "w"):
                pass
            code, log = run_sim("results:=" + os.path.join(tmp, "a_file", "x"))
            self.assertEqual(code, 1, log[-3000:])
            self.assertRegex(log, r"run_sim: the trial could not run: .*Not a directory")


if __name__ == "__main__":
    rospy.init_node("test_trial_bag")
    rostest.rosrun("hybrid_sa", "test_trial_bag", TrialBagTest)

#!/usr/bin/env python3
"""Users' own worlds through `rosrun hybrid_sa run_sim` as `make sim` runs it (issue 30): every variant of
test/support/world_variants.py is refused before roslaunch starts (exit 2, its field named); ur_control
started directly (roslaunch without run_sim) refuses one too; goals that are never detected end the trial
as "did not run" with the reason (exit 1, an outcome JSON without series, no tick); a world given as a
path runs as a valid trial whose files carry the path's stem. Each run_sim gets a master of its own."""

import glob
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import unittest

import rospy
import rostest
import yaml

from hybrid_sa.protocol.params import config_path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
from harness import record  # noqa: E402  (test/support: the rostests' shared harness)
from world_variants import REFUSED, variant  # noqa: E402

# goals never detected: the detector looks for tags the world does not have; the wait is cut to 8 s
NO_GOALS = {
    "goal_detector": {
        "standalone_tags": [{"id": 5, "size": 0.056, "name": "box0"}, {"id": 6, "size": 0.056, "name": "box1"}]
    },
    "ur_control": {"wait_timeout": 8.0},
}


def own_master():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port, ROS_HOSTNAME="localhost")


def run_sim(*args):
    return subprocess.Popen(
        ["rosrun", "hybrid_sa", "run_sim"] + list(args),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=own_master(),
    )


def line_with(text, needle):
    return next((ln.strip() for ln in text.splitlines() if needle in ln), "")


class UserWorldsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="hybrid_sa_user_worlds_")
        with open(os.path.join(cls.tmp, "no_goals.yaml"), "w") as f:
            yaml.safe_dump(NO_GOALS, f)
        shutil.copy(config_path("worlds", "sim1_central.yaml"), os.path.join(cls.tmp, "my_world.yaml"))
        # the two launches first: the refusals run while they do
        cls.started = time.monotonic()
        cls.no_goals = run_sim(
            "arch:=none",
            "params:=" + os.path.join(cls.tmp, "no_goals.yaml"),
            "results:=" + os.path.join(cls.tmp, "no_goals"),
        )
        cls.by_path = run_sim(
            "arch:=none",
            "world:=" + os.path.join(cls.tmp, "my_world.yaml"),
            "results:=" + os.path.join(cls.tmp, "by_path"),
        )

    @classmethod
    def tearDownClass(cls):
        for proc in (cls.no_goals, cls.by_path):
            if proc.poll() is None:
                proc.kill()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_1_every_unfit_world_is_refused_before_roslaunch_naming_its_field(self):
        for name, (what, _, where) in sorted(REFUSED.items()):
            path = variant(name, self.tmp)
            start = time.monotonic()
            run = subprocess.run(
                ["rosrun", "hybrid_sa", "run_sim", "world:=" + path],
                capture_output=True,
                text=True,
                timeout=180,
                env=own_master(),
            )
            message = line_with(run.stderr, "%s: " % where)
            record(
                {
                    "kind": "world",
                    "case": what,
                    "exit": run.returncode,
                    "outcome": "refused before roslaunch",
                    "safe": run.returncode == 2 and bool(message),
                    "message": message.replace(self.tmp + "/", ""),
                    "wall_s": round(time.monotonic() - start, 1),
                }
            )
            with self.subTest(variant=name):
                self.assertEqual(run.returncode, 2, run.stdout[-1500:] + run.stderr[-1500:])
                self.assertIn("world %s: %s: " % (path, where), run.stderr)
                self.assertNotIn("roslaunch", run.stdout)  # nothing started

    def test_2_ur_control_refuses_an_unfit_world_started_directly(self):
        path = variant("on_goal", self.tmp)
        run = subprocess.run(
            ["rosrun", "hybrid_sa", "ur_control", "__name:=unfit", "_world:=" + path],
            capture_output=True,
            text=True,
            timeout=180,
        )
        output = run.stdout + run.stderr
        message = line_with(output, "obstacles[2]: post overlaps goals[0] (box0)")
        record(
            {
                "kind": "world",
                "case": "an obstacle standing on a goal, ur_control started without run_sim",
                "exit": run.returncode,
                "outcome": "refused at the node's start",
                "safe": run.returncode == 2,
                "message": message.replace(self.tmp + "/", ""),
            }
        )
        self.assertEqual(run.returncode, 2, output[-2000:])
        self.assertTrue(message, output[-2000:])

    def test_3_goals_never_detected_the_trial_did_not_run(self):
        output, _ = self.no_goals.communicate(timeout=300)
        message = line_with(output, "run_sim: trial")
        record(
            {
                "kind": "world",
                "case": "no goal detected (the detector looks for tags 5 and 6), wait_timeout 8 s",
                "exit": self.no_goals.returncode,
                "outcome": "did not run",
                "safe": self.no_goals.returncode == 1 and "did not run: perception not ready" in message,
                "message": message,
                "wall_s": round(time.monotonic() - self.started, 1),
            }
        )
        self.assertEqual(self.no_goals.returncode, 1, output[-3000:])
        self.assertIn("did not run: perception not ready within 8 s wall", message)
        self.assertIn("/goals: no goal detected", message)
        self.assertNotIn("starting anyway", output)
        [outcome] = glob.glob(os.path.join(self.tmp, "no_goals", "series", "*.json"))
        with open(outcome) as f:
            result = json.load(f)
        self.assertTrue(result["reason"].startswith("did not run: "), result["reason"])
        self.assertEqual(result["wall"]["ticks"], 0)
        self.assertEqual(glob.glob(os.path.join(self.tmp, "no_goals", "series", "*.csv")), [])

    def test_4_a_world_given_as_a_path_is_a_valid_trial_named_by_its_stem(self):
        output, _ = self.by_path.communicate(timeout=300)
        verdict = line_with(output, "trial none_my_world_sim_tick_box0_0: ")
        record(
            {
                "kind": "world",
                "case": "a world given as a path (no trial_name:=)",
                "exit": self.by_path.returncode,
                "outcome": "a valid trial",
                "safe": self.by_path.returncode == 0 and bool(verdict),
                "message": verdict,
                "wall_s": round(time.monotonic() - self.started, 1),
            }
        )
        self.assertEqual(self.by_path.returncode, 0, output[-3000:])
        self.assertTrue(verdict, output[-3000:])
        series = os.path.join(self.tmp, "by_path", "series", "none_my_world_sim_tick_box0_0")
        self.assertTrue(os.path.exists(series + ".csv") and os.path.exists(series + ".json"))


if __name__ == "__main__":
    rospy.init_node("user_worlds_test")
    rostest.rosrun("hybrid_sa", "user_worlds", UserWorldsTest)

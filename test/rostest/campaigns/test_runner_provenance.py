#!/usr/bin/env python3
"""run_experiments' provenance rules end to end on a one-trial suite (fake simulator): after a config
value of the suite changes, the rerun refuses, names the file and runs nothing; --fresh starts over
and keeps the old results under a dated name; a trials.csv without provenance (an older version) is
refused with the way out."""

import csv
import os
import shutil
import sys
import tempfile
import unittest

import rospy
import rostest

from hybrid_sa.campaigns.results import COLUMNS
from hybrid_sa.campaigns.suite import load_suite

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_runner import run  # noqa: E402  (the smoke test's way to call run_experiments)


def read(path):
    with open(path) as f:
        return f.read()


def rows_of(path):
    with open(path) as f:
        return list(csv.DictReader(f))


class RunnerProvenanceTest(unittest.TestCase):
    def test_provenance_guards_the_resume(self):
        with tempfile.TemporaryDirectory() as tmp:
            suite = os.path.join(tmp, "one.yaml")
            shutil.copy(load_suite("smoke")["path"], suite)
            with open(suite) as f:
                text = f.read().replace("name: smoke", "name: one").replace("[sc, direct, hybrid]", "[hybrid]")
            with open(suite, "w") as f:
                f.write(text)
            first = run(tmp, suite=suite)
            self.assertIn("1 trials run", first.stdout, first.stdout + first.stderr)
            out = os.path.join(tmp, "one")
            before = read(os.path.join(out, "trials.csv"))

            with open(suite, "w") as f:  # a config value changes; the trial ids stay
                f.write(text.replace("sc_profile: not_attracted", "sc_profile: always_attracted"))
            refused = run(tmp, suite=suite)
            self.assertEqual(refused.returncode, 2, refused.stdout + refused.stderr)
            self.assertIn(
                "1 row(s) of provenance %s" % rows_of(os.path.join(out, "trials.csv"))[0]["provenance"], refused.stderr
            )
            self.assertIn("%s: changed" % os.path.realpath(suite), refused.stderr)
            self.assertIn("Nothing was run", refused.stderr)
            self.assertEqual(read(os.path.join(out, "trials.csv")), before)

            fresh = run(tmp, "--fresh", suite=suite)
            self.assertEqual(fresh.returncode, 0, fresh.stdout + fresh.stderr)
            self.assertIn("1 trials run", fresh.stdout)
            [kept] = [d for d in os.listdir(tmp) if d.startswith("one.") and os.path.isdir(os.path.join(tmp, d))]
            self.assertEqual(read(os.path.join(tmp, kept, "trials.csv")), before)
            self.assertNotEqual(
                rows_of(os.path.join(out, "trials.csv"))[0]["provenance"],
                rows_of(os.path.join(tmp, kept, "trials.csv"))[0]["provenance"],
            )

            rows = rows_of(os.path.join(out, "trials.csv"))  # as an older version wrote it: no provenance
            with open(os.path.join(out, "trials.csv"), "w") as f:
                w = csv.DictWriter(f, fieldnames=[c for c in COLUMNS if c != "provenance"], extrasaction="ignore")
                w.writeheader()
                w.writerows(rows)
            old = run(tmp, suite=suite)
            self.assertEqual(old.returncode, 2, old.stdout + old.stderr)
            self.assertIn("no provenance column", old.stderr)
            self.assertIn("--fresh", old.stderr)


if __name__ == "__main__":
    rospy.init_node("test_runner_provenance")
    rostest.rosrun("hybrid_sa", "test_runner_provenance", RunnerProvenanceTest)

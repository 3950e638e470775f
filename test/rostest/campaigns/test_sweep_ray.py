#!/usr/bin/env python3
"""run_experiments sweep on Ray, end to end with the real sim.launch (config/experiments/sweep_smoke.yaml:
two points, one trial each, the user's speed swept). The local pool on the graph engine, the local pool
in-process and a two-node Ray cluster on loopback (ray.cluster_utils.Cluster, one CPU a node, so both
nodes run a point; in-process, the sweeps' default) give identical sweep.csv rows, each point's own
speed reaching the nodes (the faster user is sooner); a rerun runs nothing; SIGINT (Ctrl-C) to a sweep
of launches on the embedded Ray ends it with 130 and leaves no roslaunch, master or raylet behind."""

import csv
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import rostest

from hybrid_sa.campaigns.engines import LOOPBACK_ENV

os.environ[LOOPBACK_ENV] = "0"  # before ray is imported: the cluster's nodes on 127.0.0.1
import ray  # noqa: E402
from ray.cluster_utils import Cluster  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)

STORE = 80 * 1024**2


def sweep(out, *extra, timeout=300):
    cmd = ["rosrun", "hybrid_sa", "run_experiments", "sweep", "sweep_smoke", "--out", out, "--no-progress"] + list(
        extra
    )
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=dict(os.environ))


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


processes = harness.processes


class SweepRayTest(unittest.TestCase):
    def test_cluster_rows_equal_the_local_pools_and_a_rerun_resumes(self):
        with (
            tempfile.TemporaryDirectory() as local,
            tempfile.TemporaryDirectory() as cluster_out,
            tempfile.TemporaryDirectory() as graph,
        ):
            run = sweep(graph, "--engine", "graph", "--pool", "local", "--jobs", "2")
            self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
            expected = read(os.path.join(graph, "sweep_smoke", "sweep.csv"))
            run = sweep(local, "--pool", "local", "--jobs", "2")
            self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
            self.assertIn("inproc engine, pool: local pool, 2 worker process(es)", run.stdout)
            self.assertEqual(read(os.path.join(local, "sweep_smoke", "sweep.csv")), expected)
            self.assertEqual(
                [(r["point"], r["status"], r["reason"]) for r in expected],
                [("p000", "ok", "success"), ("p001", "ok", "success")],
            )
            slow, fast = (float(r["time_s"]) for r in expected)
            self.assertLess(fast, slow)  # sim_input/speed 0.14 vs 0.1 reached the simulated user
            cluster = Cluster(
                initialize_head=True,
                head_node_args={"num_cpus": 1, "object_store_memory": STORE, "include_dashboard": False},
            )
            try:
                cluster.add_node(num_cpus=1, object_store_memory=STORE)
                run = sweep(cluster_out, "--address", cluster.address)
                self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
                self.assertIn("2 node(s), 2 CPU(s)", run.stdout)
                out = os.path.join(cluster_out, "sweep_smoke")
                self.assertEqual(read(os.path.join(out, "sweep.csv")), expected)
                self.assertEqual(len({t["node"] for t in read(os.path.join(out, "timing.csv"))}), 2)
                for r in expected:
                    self.assertTrue(
                        os.path.exists(os.path.join(out, "points", r["point"], "series", r["trial_id"] + ".csv"))
                    )
                self.assertTrue(os.path.exists(os.path.join(out, "report.md")))
                again = sweep(cluster_out, "--address", cluster.address)
                self.assertEqual(again.returncode, 0, again.stdout + again.stderr)
                self.assertIn("0 trials run", again.stdout)
            finally:
                ray.shutdown()
                cluster.shutdown()

    def test_ctrl_c_stops_the_workers_and_their_masters(self):
        with tempfile.TemporaryDirectory() as out:
            cmd = [
                "rosrun",
                "hybrid_sa",
                "run_experiments",
                "sweep",
                "sweep_smoke",
                "--out",
                out,
                "--no-progress",
                "--jobs",
                "2",
                "--engine",
                "graph",
            ]
            proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            harness.wait_until(
                lambda: processes("hybrid_sa_sweep_") or proc.poll() is not None,
                180.0,
                "a trial of the sweep running",
                poll=0.5,
            )
            self.assertTrue(processes("hybrid_sa_sweep_"), "no trial started")
            # the nodes of a trial up (sim.launch, hybrid: 8; a node still in init_node may sit out SIGINT): each
            # with its log file; where the nodes' log files do not show (Debian 13's fresh root timed out on it),
            # 3 s after the trial started, as before (a node sitting out SIGINT is then stopped by roslaunch's
            # SIGTERM: a slower exit, still 130)
            started = time.monotonic()
            harness.wait_until(
                lambda: harness.nodes_up("hybrid_sa_sweep_", at_least=8) or time.monotonic() - started > 3.0,
                30.0,
                "a trial's nodes started",
            )
            proc.send_signal(signal.SIGINT)
            text, _ = proc.communicate(timeout=120)
            self.assertEqual(proc.returncode, 130, text)
            self.assertIn("interrupted", text)
            harness.wait_until(
                lambda: not processes("hybrid_sa_sweep_") and not processes("raylet"), 30.0, quiet=True
            )  # (exiting ones a moment more)
            self.assertEqual(processes("hybrid_sa_sweep_"), [])  # roslaunch, its master and nodes
            self.assertEqual(processes("raylet"), [])


if __name__ == "__main__":
    rostest.rosrun("hybrid_sa", "sweep_ray", SweepRayTest)

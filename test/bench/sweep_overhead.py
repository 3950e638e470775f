#!/usr/bin/env python3
"""Ray's overhead against the local pool, and wall time against workers, on both trial engines (docs/benchmarks.md).

Runs config/experiments/sweep_bench.yaml (6 trials, a batch each) on each engine (graph: a launch per
batch; inproc) with --pool local and the embedded Ray at --jobs 1 and 2, then on a two-node Ray cluster
on loopback (ray.cluster_utils, one CPU a node); prints a markdown table: the run loop's wall time (what
the runner prints: from the first submitted batch to the last row) and per trial, the whole command's
wall time (with Ray's start and the analysis), and the load average before each run. Every run's rows
must be equal.
Usage (ROS environment, as make sets it): nice -n 10 python3 test/bench/sweep_overhead.py [repeats]
"""

import csv
import os
import re
import subprocess
import sys
import tempfile
import time

from hybrid_sa.campaigns.engines import LOOPBACK_ENV

SPEC = "sweep_bench"
STORE = 80 * 1024**2


def run(out, *args):
    start = time.monotonic()
    res = subprocess.run(
        ["rosrun", "hybrid_sa", "run_experiments", "sweep", SPEC, "--out", out, "--no-progress", "--fresh"]
        + list(args),
        capture_output=True,
        text=True,
        timeout=1800,
    )
    total = time.monotonic() - start
    if res.returncode != 0:
        sys.exit("sweep %s failed:\n%s%s" % (" ".join(args), res.stdout, res.stderr))
    trials, loop = re.search(r"(\d+) trials run in ([\d.]+) s wall", res.stdout).groups()
    with open(os.path.join(out, SPEC, "sweep.csv")) as f:
        rows = [{k: v for k, v in r.items() if k != "provenance"} for r in csv.DictReader(f)]
    return int(trials), float(loop), total, rows


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 1
    os.environ[LOOPBACK_ENV] = "0"
    configs = [
        (
            pool,
            engine,
            workers,
            (["--pool", "local"] if pool == "local pool" else []) + ["--engine", engine, "--jobs", str(workers)],
        )
        for engine in ("graph", "inproc")
        for workers in (1, 2)
        for pool in ("local pool", "Ray, embedded")
    ]
    configs += [("Ray, 2-node loopback cluster", engine, 2, None) for engine in ("graph", "inproc")]
    lines = [
        "| pool | engine | workers | trials | load avg (1 min) before | run loop wall [s] | per trial [s] | "
        "whole command [s] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    reference = None
    with tempfile.TemporaryDirectory() as out:
        for _ in range(repeats):
            for name, engine, workers, args in configs:
                load = os.getloadavg()[0]
                if args is None:
                    import ray
                    from ray.cluster_utils import Cluster

                    cluster = Cluster(
                        initialize_head=True,
                        head_node_args={"num_cpus": 1, "object_store_memory": STORE, "include_dashboard": False},
                    )
                    try:
                        cluster.add_node(num_cpus=1, object_store_memory=STORE)
                        trials, loop, total, rows = run(out, "--address", cluster.address, "--engine", engine)
                    finally:
                        ray.shutdown()
                        cluster.shutdown()
                else:
                    trials, loop, total, rows = run(out, *args)
                if reference is None:
                    reference = rows
                elif rows != reference:
                    sys.exit("%s, %s, %d workers: rows differ from the first run's" % (name, engine, workers))
                lines.append(
                    "| %s | %s | %d | %d | %.1f | %.1f | %.2f | %.1f |"
                    % (name, engine, workers, trials, load, loop, loop / trials, total)
                )
                print(lines[-1], flush=True)
    print("\n".join(lines))


if __name__ == "__main__":
    main()

"""Experiment runner: analysis of a 160-trial suite, and the wall time of one trial through sim.launch.

The trial figure is one launch from nothing: roslaunch, every node's start-up, the first camera frame,
the map and the goals, then one trial. The thesis suite (target <= 10 min at --jobs 2, measured by
make experiments: docs/benchmarks.md) batches up to 10 trials per launch, so it pays that start-up
once per batch.
"""

import importlib.util
import os
import tempfile

from hybrid_sa.campaigns.report import analyse
from hybrid_sa.campaigns.results import write_trials_csv
from hybrid_sa.campaigns.runner import run_trials
from hybrid_sa.campaigns.suite import load_suite, select
from hybrid_sa.protocol.trial import write_series_csv

HERE = os.path.dirname(os.path.abspath(__file__))


def _unit_helpers():
    path = os.path.join(HERE, "..", "unit", "test_experiments.py")
    spec = importlib.util.spec_from_file_location("test_experiments_helpers", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _analysis_setup():
    helpers = _unit_helpers()
    root = tempfile.mkdtemp(prefix="bench_experiments_")
    suite = load_suite("thesis")
    out_dir = os.path.join(root, "thesis")
    os.makedirs(os.path.join(out_dir, "series"))
    rows = helpers.synthetic_rows()
    write_trials_csv(os.path.join(out_dir, "trials.csv"), rows, suite["trials"])
    import numpy as np

    rng = np.random.default_rng(0)
    for r in rows:
        write_series_csv(
            os.path.join(out_dir, "series", r["trial_id"] + ".csv"),
            helpers._synthetic_series(r["trial_id"], r["success"], rng),
        )
    return root


def benchmarks():
    root = _analysis_setup()
    yield ("experiments: analyse 160 trials (figures + report)", "< 30 s", lambda: analyse("thesis", root), 1)
    trial = select(load_suite("smoke")["trials"], {"arch": {"hybrid"}})[0]
    out = tempfile.mkdtemp(prefix="bench_trial_")
    yield (
        "experiments: one smoke trial via sim.launch (wall)",
        "reference: start-up + 1 trial (the suite runs 10 per launch)",
        lambda: run_trials([trial], out, wall_timeout=120),
        2,
    )

"""Statistics of a suite's finished rows: normalised times, paired tests, per-group summary, and the
per-trial data (series, collision split) the figures and the report read."""

import json
import math
import os
import warnings
from collections import OrderedDict, defaultdict

import numpy as np

from hybrid_sa.campaigns import findings as thesis_findings
from hybrid_sa.campaigns.suite import ARCH_ORDER, launch_extra
from hybrid_sa.protocol.trial import read_series_csv


def present_archs(rows):
    present = {r["arch"] for r in rows}
    return [a for a in ARCH_ORDER if a in present]


def unique_in_order(seq):
    return list(OrderedDict.fromkeys(seq))


def normalised_times(rows):
    """Adds time_norm: time min-max normalised per (sim, world, goal) over its architectures (Fig. 3.18)."""
    groups = defaultdict(list)
    for r in rows:
        groups[(r["sim"], r["world"], r["goal"])].append(r)
    out = []
    for r in rows:
        times = [g["time_s"] for g in groups[(r["sim"], r["world"], r["goal"])]]
        lo, hi = min(times), max(times)
        out.append(dict(r, time_norm=(r["time_s"] - lo) / (hi - lo) if hi > lo else 0.0))
    return out


def significance(rows, pairs=None):
    """Wilcoxon signed-rank tests (two-sided) of normalised times between architecture pairs.

    Paired on (sim, world, goal, error_index); all differences zero -> p = 1 (no evidence of a
    difference), fewer than one pair -> NaN. pairs: the thesis's (config/experiments/thesis_findings.yaml)
    unless given.
    """
    pairs = thesis_findings.compared_pairs() if pairs is None else pairs
    from scipy import stats

    norm = normalised_times(rows)
    by_key = {(r["arch"], r["sim"], r["world"], r["goal"], r["error_index"]): r["time_norm"] for r in norm}
    out = []
    for a, b in pairs:
        keys = sorted(k[1:] for k in by_key if k[0] == a and (b,) + k[1:] in by_key)
        x = np.array([by_key[(a,) + k] for k in keys])
        y = np.array([by_key[(b,) + k] for k in keys])
        if len(keys) == 0:
            stat, p = math.nan, math.nan
        elif np.all(x == y):
            stat, p = 0.0, 1.0
        else:
            with warnings.catch_warnings():  # zeros and small n: scipy falls back to the normal approximation
                warnings.simplefilter("ignore", UserWarning)
                res = stats.wilcoxon(x, y, alternative="two-sided")
            stat, p = float(res.statistic), float(res.pvalue)
        out.append(
            {
                "a": a,
                "b": b,
                "n": len(keys),
                "mean_a": float(np.mean(x)) if len(x) else math.nan,
                "mean_b": float(np.mean(y)) if len(y) else math.nan,
                "statistic": stat,
                "p": p,
                "test": "Wilcoxon signed-rank (two-sided), paired on sim/world/goal/error",
            }
        )
    return out


def summary(rows):
    """Per (sim, world, arch, goal): trials, successes, time-outs, mean and std time, collisions, direction changes."""
    groups = OrderedDict()
    for r in sorted(rows, key=trial_order_key):
        groups.setdefault((r["sim"], r["world"], r["arch"], r["goal"]), []).append(r)
    out = []
    for (sim, world, arch, goal), g in groups.items():
        t = np.array([r["time_s"] for r in g])
        out.append(
            {
                "sim": sim,
                "world": world,
                "arch": arch,
                "goal": goal,
                "n": len(g),
                "successes": sum(r["success"] for r in g),
                "timeouts": sum(r["reason"] == "timeout" for r in g),
                "time_mean": float(t.mean()),
                "time_std": float(t.std(ddof=0)),
                "provenance": provenance_cell(g),
                "collisions": sum(r["collisions"] for r in g),
                "colliding_trials": sum(r["collisions"] > 0 for r in g),
                "direction_changes": float(np.mean([r["direction_changes"] for r in g])),
            }
        )
    return out


def trial_order_key(r):
    return (
        r["sim"],
        r["world"],
        ARCH_ORDER.index(r["arch"]) if r["arch"] in ARCH_ORDER else 9,
        r["goal"],
        r["error_index"],
    )


def with_collision_split(rows, out_dir):
    """Rows with obstacle_collisions, gripper_obstacle_collisions (the gripper's own, what the thesis
    marks on the gripper's path, Fig. 3.5/3.7) and cube_collisions from each trial's JSON
    (collisions_by: episodes per "link group/body"), or, for a published folder without series, from its
    collisions_by.json (hybrid_sa.campaigns.publish); None where neither has the breakdown."""
    from hybrid_sa.protocol.world import load_world

    goals, out = {}, []
    published = os.path.join(out_dir, "collisions_by.json")
    if os.path.exists(published):
        with open(published) as f:
            published = json.load(f)
    else:
        published = {}
    for r in rows:
        path = os.path.join(out_dir, "series", r["trial_id"] + ".json")
        by = published.get(r["trial_id"])
        if os.path.exists(path):
            with open(path) as f:
                by = json.load(f).get("collisions_by")
        if by is None:
            out.append(dict(r, obstacle_collisions=None, gripper_obstacle_collisions=None, cube_collisions=None))
            continue
        if r["world"] not in goals:
            goals[r["world"]] = {g["id"] for g in load_world(r["world"])["goals"]}
        cubes = sum(n for pair, n in by.items() if pair.split("/", 1)[-1] in goals[r["world"]])
        gripper = sum(n for pair, n in by.items() if pair.startswith("gripper/") and pair[8:] not in goals[r["world"]])
        out.append(
            dict(
                r,
                obstacle_collisions=sum(by.values()) - cubes,
                gripper_obstacle_collisions=gripper,
                cube_collisions=cubes,
            )
        )
    return out


def protocols(suite):
    """{sim: {sim.launch argument: value}}: each experiment's launch_args over the suite's, the protocol
    hybrid_sa.campaigns.findings.compare reads a finding's by_construction against."""
    return {exp["sim"]: dict(launch_extra(suite, exp)) for exp in suite.get("experiments", [])}


def load_all_series(out_dir, rows):
    """trial_id -> series dict for the rows whose series CSV exists."""
    out = {}
    for r in rows:
        path = os.path.join(out_dir, "series", r["trial_id"] + ".csv")
        if os.path.exists(path):
            out[r["trial_id"]] = read_series_csv(path)
    return out


def row_provenances(rows):
    """{provenance id: rows} in order of first appearance."""
    counts = OrderedDict()
    for r in rows:
        counts[r.get("provenance", "")] = counts.get(r.get("provenance", ""), 0) + 1
    return counts


def provenance_cell(rows):
    return ", ".join("%s (%d)" % kv for kv in row_provenances(rows).items())

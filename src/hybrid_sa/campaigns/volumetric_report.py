"""Planar vs volumetric CA table of a `volumetric` suite run (issue 19):
`python3 -m hybrid_sa.campaigns.volumetric_report <results>/volumetric` prints it as markdown.

Per sim (z_planar / z_volumetric), world and architecture: trials, success as the trial counts it
(trial_supervisor.yaml success_radius), success within 3 cm of the target (thesis 3.6.2's threshold: the
trajectory's closest approach, from the series), mean time to 3 cm over the trials that got there,
and contact episodes split by who touched what (collisions_by of each trial's JSON: link group
"gripper" or "arm", body a goal cube or an obstacle).
"""

import csv
import json
import os
import sys

import numpy as np

from hybrid_sa.protocol.params import load_defaults
from hybrid_sa.protocol.trial import world_goal
from hybrid_sa.protocol.world import goal_target, load_world

RADIUS_3CM = 0.03


def trial_metrics(row, series_dir, pick_offset):
    """(reached within 3 cm, time of the first tick there or None, {kind: episodes}) of one trial."""
    world = load_world(row["world"])
    goals = {g["id"] for g in world["goals"]}
    target = goal_target(world_goal(world, row["goal"]), pick_offset)
    base = os.path.join(series_dir, row["trial_id"])
    with open(base + ".csv") as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(r["t"]) for r in rows])
    d = np.linalg.norm(np.array([[float(r[k]) for k in "xyz"] for r in rows]) - target, axis=1)
    within = np.flatnonzero(d <= RADIUS_3CM)
    with open(base + ".json") as f:
        by = json.load(f).get("collisions_by") or {}
    kinds = {"gripper-obstacle": 0, "arm-obstacle": 0, "goal": 0}
    for pair, n in by.items():
        group, body = pair.split("/", 1)
        kinds["goal" if body in goals else ("arm" if group == "arm" else "gripper") + "-obstacle"] += n
    return len(within) > 0, (t[within[0]] if len(within) else None), kinds


def table(out_dir):
    """Markdown table of the suite run in out_dir (trials.csv, series/)."""
    pick_offset = load_defaults("trial_supervisor")["pick_offset"]
    with open(os.path.join(out_dir, "trials.csv")) as f:
        rows = [r for r in csv.DictReader(f) if r.get("status", "ok") == "ok"]
    groups = {}
    for r in rows:
        groups.setdefault((r["world"], r["arch"], r["sim"]), []).append(r)
    lines = [
        "| world | arch | CA | trials | success (2 cm) | within 3 cm | mean time to 3 cm [s] | "
        "gripper-obstacle | arm-obstacle | goal contacts |",
        "|" + "---|" * 10,
    ]
    for (world, arch, sim), g in sorted(groups.items()):
        metrics = [trial_metrics(r, os.path.join(out_dir, "series"), pick_offset) for r in g]
        times = [m[1] for m in metrics if m[1] is not None]
        sums = {k: sum(m[2][k] for m in metrics) for k in metrics[0][2]}
        lines.append(
            "| %s | %s | %s | %d | %d | %d | %s | %d | %d | %d |"
            % (
                world,
                arch,
                sim.replace("z_", ""),
                len(g),
                sum(int(r["success"]) for r in g),
                sum(m[0] for m in metrics),
                "%.2f" % np.mean(times) if times else "–",
                sums["gripper-obstacle"],
                sums["arm-obstacle"],
                sums["goal"],
            )
        )
    return "\n".join(lines)


if __name__ == "__main__":
    print(table(sys.argv[1]))

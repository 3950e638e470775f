"""The `dynamic` suite's report (issue 33): `python3 -m hybrid_sa.campaigns.dynamic_report <results>/dynamic` prints it
as markdown.

Rows by world, map and architecture. map static is the thesis's (2.3.1: the costmap of the first cloud,
"assuming the robot is the only agent in the workspace"); live is `map:=live` (config/maps/live.yaml). For
each: trials, successes, contact episodes with a moving obstacle (one that moves, appears or is removed: the
trial's collisions_by, any link of the arm), contact episodes with anything, the smallest distance over the
trial from the grasp centre to a moving obstacle's surface while it is present (the obstacle where its
declaration puts it at the tick's time: obstacle_motion), and the mean time (a time-out counts its full
time). The live map's latency, capture to first use, is the CA's map_latency in sim time by construction
(lockstep holds the tick after a frame until the CA has its map: live_map.MapAcks); what a frame costs in
wall time is the benchmark's.
"""

import json
import os
import sys

import numpy as np
import yaml

from hybrid_sa.campaigns.analysis import load_all_series
from hybrid_sa.campaigns.results import ok_rows, read_trials_csv
from hybrid_sa.campaigns.suite import ARCH_ORDER, load_suite
from hybrid_sa.protocol import obstacle_motion
from hybrid_sa.protocol.params import CONFIG_DIR, load_defaults
from hybrid_sa.protocol.world import load_world

MAPS = ("static", "live")


def moving_obstacles(world):
    """[(name, Motion, shape)] of a world's obstacles whose presence or place depends on time; shape: ("box",
    half extents (3,)) or ("cylinder", radius, half height) (a hexagonal prism by its circumscribed cylinder)."""
    out = []
    for obstacle in world.get("obstacles", []):
        motion, problem = obstacle_motion.parse(dict(obstacle, position=np.asarray(obstacle["position"], float)))
        if problem is not None or not motion.changes:
            continue
        if obstacle.get("shape") == "box":
            shape = ("box", np.asarray(obstacle["size"], float) / 2)
        elif obstacle.get("shape") in ("hexagonal_prism", "cylinder"):
            shape = ("cylinder", float(obstacle["radius"]), float(obstacle["height"]) / 2)
        else:
            raise ValueError(
                "dynamic_report: moving obstacle %r is a %s: no distance to it here"
                % (obstacle.get("name"), obstacle.get("shape"))
            )
        out.append((obstacle["name"], motion, shape))
    return out


def surface_distance(points, centres, shape):
    """(n,) distances [m] from points (n, 3) to a shape placed at centres (n, 3) (0 inside)."""
    d = points - centres
    if shape[0] == "box":
        return np.linalg.norm(np.maximum(np.abs(d) - shape[1], 0.0), axis=1)
    _kind, radius, half_height = shape
    return np.hypot(
        np.maximum(np.hypot(d[:, 0], d[:, 1]) - radius, 0.0), np.maximum(np.abs(d[:, 2]) - half_height, 0.0)
    )


def min_clearance(series, moving):
    """[m] the smallest distance from the grasp centre (x, y, z of the series) to the surface of a moving
    obstacle while it is present, or NaN when none is present at any tick."""
    t = series["t"]
    grasp = np.stack([series["x"], series["y"], series["z"]], axis=1)
    best = np.inf
    for _name, motion, shape in moving:
        present = np.array([motion.present(s) for s in t])
        if present.any():
            centres = np.array([motion.position(s) for s in t[present]])
            best = min(best, float(surface_distance(grasp[present], centres, shape).min()))
    return best if np.isfinite(best) else np.nan


def trial_rows(out_dir, suite):
    """One dict per finished trial: world, map, arch, success, time_s, moving_contacts, contacts,
    min_clearance_m."""
    maps = {t.trial_id: dict(t.launch_extra).get("map", "static") for t in suite["trials"]}
    rows = ok_rows(read_trials_csv(os.path.join(out_dir, "trials.csv")))
    series = load_all_series(out_dir, rows)
    worlds, out = {}, []
    for r in rows:
        if r["world"] not in worlds:
            worlds[r["world"]] = moving_obstacles(load_world(r["world"]))
        moving = worlds[r["world"]]
        with open(os.path.join(out_dir, "series", r["trial_id"] + ".json")) as f:
            by = json.load(f).get("collisions_by", {})
        names = {name for name, _m, _s in moving}
        out.append(
            {
                "world": r["world"],
                "map": maps.get(r["trial_id"], "static"),
                "arch": r["arch"],
                "success": r["success"] in ("1", "True", True),
                "time_s": float(r["time_s"]),
                "moving_contacts": sum(n for pair, n in by.items() if pair.split("/", 1)[-1] in names),
                "contacts": int(r["collisions"]),
                "min_clearance_m": min_clearance(series[r["trial_id"]], moving) if r["trial_id"] in series else np.nan,
            }
        )
    return out


def table(rows):
    """Markdown rows grouped by world, map, architecture."""
    keys = sorted(
        {(r["world"], r["map"], r["arch"]) for r in rows},
        key=lambda k: (
            k[0],
            MAPS.index(k[1]) if k[1] in MAPS else 9,
            ARCH_ORDER.index(k[2]) if k[2] in ARCH_ORDER else 99,
        ),
    )
    lines = [
        "| world | map | architecture | trials | successes | contacts with a moving obstacle | contacts (all) "
        "| least clearance to it [m] | mean time [s] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for world, map_, arch in keys:
        group = [r for r in rows if (r["world"], r["map"], r["arch"]) == (world, map_, arch)]
        clear = [r["min_clearance_m"] for r in group if np.isfinite(r["min_clearance_m"])]
        lines.append(
            "| %s | %s | %s | %d | %d | %d | %d | %s | %.2f |"
            % (
                world,
                map_,
                arch,
                len(group),
                sum(r["success"] for r in group),
                sum(r["moving_contacts"] for r in group),
                sum(r["contacts"] for r in group),
                "%.3f" % min(clear) if clear else "-",
                np.mean([r["time_s"] for r in group]),
            )
        )
    return "\n".join(lines)


def cost_of_the_static_map(rows):
    """One line: successes and moving-obstacle contacts summed over architectures and worlds, per map."""
    parts = []
    for map_ in MAPS:
        group = [r for r in rows if r["map"] == map_]
        if group:
            parts.append(
                "%s map %d of %d successes, %d contact episode(s) with a moving obstacle"
                % (map_, sum(r["success"] for r in group), len(group), sum(r["moving_contacts"] for r in group))
            )
    return "; ".join(parts) + "."


def report(out_dir, suite_name="dynamic"):
    rows = trial_rows(out_dir, load_suite(suite_name))
    with open(os.path.join(CONFIG_DIR, "maps", "live.yaml")) as f:
        rate = yaml.safe_load(f)["ur_control"]["camera"]["rate"]
    latency = load_defaults("ca")["map_latency"]
    return "\n".join(
        [
            "What each column is: hybrid_sa.campaigns.dynamic_report's docstring.\n",
            "## Over everything\n",
            cost_of_the_static_map(rows) + " Live map: a frame every %.3f s of sim time, used from %.3f s after its "
            "capture (the CA's map_latency, by construction); its wall time per frame: docs/benchmarks.md.\n"
            % (1.0 / rate, latency),
            "## By world, map and architecture\n",
            table(rows),
            "",
        ]
    )


if __name__ == "__main__":
    print(report(sys.argv[1]))

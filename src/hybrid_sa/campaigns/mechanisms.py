"""Why a trial failed, read from its per-tick series (ROS-free; the report of run_experiments).

A failed trial is put into one class by where it ended, relative to its world's obstacles and goals:
- `wrong goal`: it ended nearer (in the plane) to the other goal's target than to its own;
- `z short`: within the success radius of its target in the plane, but not in 3D (nothing raised the
  gripper enough in time: thesis 3.4/3.5, "the gripper wasn't close enough to the target");
- `overshot`: it was within the success radius in the plane at some tick (not in 3D: else it had
  succeeded), or it ended beyond the goals' row (x past the target's by more than the radius): it
  went on past the goal (a held command, the gripper still too low when it passed);
- `stopped in front` / `moving in front`: it never got past the obstacles' front face and, over its
  last STILL_WINDOW seconds, moved slower / faster than STILL_SPEED (stuck against, or sliding and
  oscillating in front of, the obstacles: thesis 3.4, "a conflict between the two nodes");
- `between obstacles`: it ended inside the obstacles' x-range (in a passage, or through a ghost one);
- `past, too slow`: past the obstacles but not at the goal by the time limit.
Beside the class, the series give what the nodes did: w_ca (hybrid), the share of ticks the CA
stopped a moving input (v_ca = 0 in the plane while its input was not), the planar speeds of v_in,
v_sc, v_ca and v_out, and the intervention angle alpha.
"""

from collections import Counter

import numpy as np

from hybrid_sa.protocol.trial import world_goal
from hybrid_sa.protocol.world import goal_target, load_world

STILL_WINDOW = 2.0  # [s] end of the trial over which "stopped" is judged
STILL_SPEED = 0.01  # [m/s] planar gripper speed below which it counts as stopped
MOVING_EPS = 1e-6  # [m/s] a planar command faster than this is "moving"
VELOCITIES = ("v_in", "v_sc", "v_ca", "v_out")


def planar_speed(series, name):
    """|(v_x, v_y)| of one velocity column pair per tick (NaN where the node did not publish)."""
    if name + "_x" not in series:
        return np.full(len(series.get("t", ())), np.nan)
    return np.hypot(series[name + "_x"], series[name + "_y"])


def obstacle_x_range(world):
    """(front, back): the smallest and largest x the world's obstacles cover (None, None without any)."""
    lo, hi = [], []
    for o in world["obstacles"]:
        half = o["size"][0] / 2.0 if o["shape"] == "box" else o["radius"]
        lo.append(o["position"][0] - half)
        hi.append(o["position"][0] + half)
    return (min(lo), max(hi)) if lo else (None, None)


def mean_finite(a):
    """Mean of the finite values of a; NaN when there are none (no warning)."""
    a = np.asarray(a, float)
    return float(np.nanmean(a)) if np.any(np.isfinite(a)) else float("nan")


def failure_mechanism(row, series, pick_offset, success_radius, world=None):
    """Dict: `mechanism` (module docstring) and the numbers behind it, for one failed trial."""
    world = world or load_world(row["world"])
    target = goal_target(world_goal(world, row["goal"]), pick_offset)
    others = [goal_target(g, pick_offset) for g in world["goals"] if g["id"] != row["goal"]]
    end = np.array([series["x"][-1], series["y"][-1], series["z"][-1]])
    planar_to_target = np.hypot(series["x"] - target[0], series["y"] - target[1])
    closest = int(np.nanargmin(planar_to_target))
    xy_error = float(np.hypot(*(end[:2] - target[:2])))
    t = series["t"]
    last = t >= t[-1] - STILL_WINDOW
    gripper_speed = np.hypot(np.gradient(series["x"], t), np.gradient(series["y"], t)) if len(t) > 1 else np.zeros(1)
    front, back = obstacle_x_range(world)
    if others and min(np.hypot(*(end[:2] - o[:2])) for o in others) < xy_error:
        mechanism = "wrong goal"
    elif xy_error < success_radius:
        mechanism = "z short"
    elif planar_to_target[closest] < success_radius or end[0] > target[0] + success_radius:
        mechanism = "overshot"
    elif front is not None and end[0] < front:
        mechanism = "stopped in front" if mean_finite(gripper_speed[last]) < STILL_SPEED else "moving in front"
    elif front is not None and end[0] <= back:
        mechanism = "between obstacles"
    else:
        mechanism = "past, too slow"
    ca_input = planar_speed(series, "v_sc" if row.get("ca_input") == "v_sc" else "v_in")
    v_ca = planar_speed(series, "v_ca")
    moving = np.isfinite(v_ca) & (ca_input > MOVING_EPS)
    out = {
        "mechanism": mechanism,
        "xy_error_m": xy_error,
        "z_error_m": float(end[2] - target[2]),
        "closest_xy_m": float(planar_to_target[closest]),
        "closest_t_s": float(t[closest]),
        "closest_z_error_m": float(series["z"][closest] - target[2]),
        "w_ca_mean": mean_finite(series.get("w_ca", [np.nan])),
        "w_ca_high": mean_finite(np.asarray(series.get("w_ca", [np.nan])) > 0.9)
        if np.any(np.isfinite(series.get("w_ca", [np.nan])))
        else float("nan"),
        "ca_stop_share": float(np.mean(v_ca[moving] < MOVING_EPS)) if moving.any() else float("nan"),
        "alpha_mean": mean_finite(series.get("alpha", [np.nan])),
    }
    for name in VELOCITIES:
        out[name + "_speed"] = mean_finite(planar_speed(series, name))
    return out


def mechanisms(rows, series, pick_offset, success_radius):
    """trial_id -> failure_mechanism(...) for every failed row that has a series."""
    worlds, out = {}, {}
    for r in rows:
        s = series.get(r["trial_id"])
        if r["success"] or s is None or "x" not in s or len(s["x"]) == 0:
            continue
        if r["world"] not in worlds:
            worlds[r["world"]] = load_world(r["world"])
        out[r["trial_id"]] = failure_mechanism(r, s, pick_offset, success_radius, worlds[r["world"]])
    return out


def mechanism_counts(rows, found):
    """'3 z short, 1 stopped in front' for the failed rows (those without a series: 'n without series')."""
    failed = [r for r in rows if not r["success"]]
    counts = Counter(found[r["trial_id"]]["mechanism"] for r in failed if r["trial_id"] in found)
    missing = sum(r["trial_id"] not in found for r in failed)
    parts = ["%d %s" % (n, m) for m, n in counts.most_common()]
    if missing:
        parts.append("%d without series" % missing)
    return ", ".join(parts) if parts else "none failed"

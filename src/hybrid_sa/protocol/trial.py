"""Trial metrics of chapter 3 (ROS-free): success, time-out, collisions, direction changes, time series.

A trial starts at its first control tick. It succeeds at the first tick where the gripper centre is
within the success radius of the chosen goal's target (world.goal_target), and fails when the time
limit (20 s sim time, thesis 3.4) is reached first.

Human mode (MYO, keyboard; thesis 3.6): the user may also end the trial (the pick gesture or key).
Then the trial ends at the first tick stamped at or after the user's decision, and it is a success
("user_pick", success true) only if the gripper is within the success radius at that tick (3 cm in
3.6.2), else a failure ("user_pick", success false; final_distance_m says by how much). A decision
before the trial's first tick is ignored. The time limit may be off (0), and with end_at_radius
false only the user ends a trial (3.6.1: "on user decision"). Collisions are distinct contact episodes: a
(robot link group, other body) pair in contact again after a gap counts once more; a contact that
lasts, or flickers within the gap, counts once.
"""

import csv
import math
import os
from collections import Counter
from dataclasses import dataclass

import numpy as np

from hybrid_sa.protocol.world import world_stem

FINISHED_REASONS = ("success", "timeout", "user_pick")  # a trial that ran to its end (else: could not run)


@dataclass
class TrialOutcome:
    """How a trial ended: success, sim time to success (or the limit), why, distance to the target."""

    success: bool
    time_s: float
    reason: str
    final_distance_m: float


class TrialMonitor:
    """Per tick: success within success_radius of target, time-out at time_limit (s since the first tick; <= 0: none),
    and in human mode the user's decision (user_pick); end_at_radius false: reaching the radius alone ends nothing."""

    def __init__(self, target, success_radius, time_limit, end_at_radius=True):
        self.target = np.asarray(target, dtype=float)
        self.success_radius = float(success_radius)
        self.time_limit = float(time_limit)
        self.end_at_radius = bool(end_at_radius)
        self.t0 = None
        self.pick_t = None
        self.outcome = None

    def elapsed(self, t):
        """Sim time since the trial's first tick (0 before it)."""
        return 0.0 if self.t0 is None else t - self.t0

    def user_pick(self, t):
        """The user ends the trial at ROS time t (decided at the next tick); False when ignored
        (before the first tick, already ended or already picked)."""
        if self.t0 is None or t < self.t0 - 1e-6 or self.outcome is not None or self.pick_t is not None:
            return False
        self.pick_t = float(t)
        return True

    def update(self, t, p_grip):
        """Feed one tick; returns the TrialOutcome at the tick that ends the trial, else None."""
        if self.outcome is not None:
            return None
        if self.t0 is None:
            self.t0 = t
        d = float(np.linalg.norm(np.asarray(p_grip, dtype=float) - self.target))
        elapsed = self.elapsed(t)
        if self.end_at_radius and d <= self.success_radius:
            self.outcome = TrialOutcome(True, elapsed, "success", d)
        elif self.pick_t is not None and t >= self.pick_t - 1e-6:
            self.outcome = TrialOutcome(d <= self.success_radius, elapsed, "user_pick", d)
        elif self.time_limit > 0 and elapsed >= self.time_limit - 1e-6:  # stamps are integer nanoseconds
            self.outcome = TrialOutcome(False, self.time_limit, "timeout", d)
        return self.outcome


def direction_changes(v, min_angle=np.radians(30.0), min_speed=1e-6):
    """Changes of commanded direction: consecutive non-zero commands more than min_angle apart.

    Stops (|v| <= min_speed) are skipped, so stop-and-go along one direction is no change; a
    gradual re-aim by small steps (sim_tick) is none either, a switch between the MYO's eight
    directions (45 deg apart) is one.
    """
    v = np.asarray(v, dtype=float).reshape(-1, 3)
    speed = np.linalg.norm(v, axis=1)
    moving = v[np.isfinite(speed) & (speed > min_speed)]
    if len(moving) < 2:
        return 0
    u = moving / np.linalg.norm(moving, axis=1, keepdims=True)
    cos = np.clip(np.sum(u[1:] * u[:-1], axis=1), -1.0, 1.0)
    return int(np.count_nonzero(cos < math.cos(min_angle)))


def link_group(body_a, gripper_patterns=("gripper", "finger", "palm")):
    """The robot link group of a link name: 'gripper' when it names a gripper part, else 'arm'."""
    name = body_a.lower()
    return "gripper" if any(p in name for p in gripper_patterns) else "arm"


def world_goal(world, goal_id):
    """The goal dict of goal_id in a loaded world; ValueError naming the world's goals otherwise."""
    for g in world["goals"]:
        if g["id"] == goal_id:
            return g
    raise ValueError(
        "world %s has no goal %r (goals: %s)" % (world.get("name"), goal_id, ", ".join(g["id"] for g in world["goals"]))
    )


def trial_specs(p):
    """[(name, goal, error_index)] of one launch (p: the supervisor's Params): p.trials ("goal:i goal:i ...",
    named <trial_name>-<goal>-e<+i>), or the single trial of p.goal / p.error_index named trial_name.
    Human mode (p.end_on_user_pick) is one trial per launch: a human cannot be held between trials."""
    if p.end_on_user_pick and str(p.trials).strip():
        raise ValueError("trials %r: a human input (end_on_user_pick) runs one trial per launch" % p.trials)
    if not str(p.trials).strip():
        name = p.trial_name or "%s_%s_%s_%s_%s" % (world_stem(p.world), p.arch, p.input, p.goal, p.error_index)
        return [(name, p.goal, int(p.error_index))]
    specs = []
    for item in str(p.trials).replace(",", " ").split():
        goal, sep, error = item.partition(":")
        if not sep:
            raise ValueError("trials: %r is not goal:error_index" % item)
        specs.append(("%s-%s-e%+d" % (p.trial_name, goal, int(error)), goal, int(error)))
    return specs


def unused_stem(directory, name):
    """name, or name-2, name-3, ... : the first stem with no .json or .csv in directory (human runs keep every trial)."""
    stem, n = name, 1
    while any(os.path.exists(os.path.join(directory, stem + ext)) for ext in (".json", ".csv")):
        n += 1
        stem = "%s-%d" % (name, n)
    return stem


def collision_bodies(world):
    """Names of the bodies a robot contact counts as a collision with: obstacles and goal cubes."""
    return {o["name"] for o in world.get("obstacles", [])} | {g["id"] for g in world["goals"]}


def contact_episodes(times, pairs, gap=0.1):
    """Indices (into times) of the contacts that start an episode: a pair's first contact or one after a gap > gap s."""
    times = np.asarray(times, dtype=float)
    if len(times) == 0:
        return np.zeros(0, dtype=int)
    keys = np.unique(np.asarray(["\t".join(p) for p in pairs]), return_inverse=True)[1]
    order = np.lexsort((times, keys))
    k, t = keys[order], times[order]
    starts = np.ones(len(t), dtype=bool)
    starts[1:] = (k[1:] != k[:-1]) | (t[1:] - t[:-1] > gap)
    return np.sort(order[starts])


class SeriesRecorder:
    """Stamped samples per channel, joined per tick into one tidy table (latest sample at or before the tick)."""

    def __init__(self):
        self.channels = {}  # name -> (column names, list of t, list of value rows)

    def add(self, channel, t, values, columns):
        """Record values (sequence matching columns) of a channel at stamp t."""
        cols, ts, rows = self.channels.setdefault(channel, (tuple(columns), [], []))
        if tuple(columns) != cols:
            raise ValueError("channel %s: columns changed from %s to %s" % (channel, cols, columns))
        ts.append(float(t))
        rows.append(np.asarray(values, dtype=float))

    def table(self, tick_times, max_age=0.5):
        """Column name -> array over tick_times; NaN where a channel has no sample within max_age s before."""
        tick_times = np.asarray(tick_times, dtype=float)
        out = {}
        for cols, ts, rows in self.channels.values():
            ts_arr = np.asarray(ts)
            order = np.argsort(ts_arr, kind="stable")
            ts_arr, values = ts_arr[order], np.vstack(rows)[order]
            idx = np.searchsorted(ts_arr, tick_times + 1e-9, side="right") - 1
            ok = (idx >= 0) & (tick_times - ts_arr[np.maximum(idx, 0)] <= max_age)
            joined = np.where(ok[:, None], values[np.maximum(idx, 0)], np.nan)
            for j, c in enumerate(cols):
                out[c] = joined[:, j]
        return out


def write_series_csv(path, columns, order=None):
    """Write a dict of equal-length columns as CSV (column order: `order` first, then the rest sorted)."""
    order = [c for c in (order or []) if c in columns]
    names = order + sorted(c for c in columns if c not in order)
    n = len(next(iter(columns.values()))) if columns else 0
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        for i in range(n):
            w.writerow([_fmt(columns[c][i]) for c in names])


def read_series_csv(path):
    """A per-trial series CSV back as a dict of float arrays (empty cells -> NaN)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    names, body = rows[0], rows[1:]
    return {c: np.array([float(r[j]) if r[j] != "" else np.nan for r in body]) for j, c in enumerate(names)}


def _fmt(x):
    x = float(x)
    return "" if math.isnan(x) else repr(round(x, 6))


class TrialRecord:
    """One trial from stamped inputs: its outcome, metrics and time series (the supervisor's ROS-free core).

    params: the supervisor's Params (success_radius, time_limit, end_at_radius, contact_gap, direction_change_deg,
    gripper_links).
    Samples stamped before `start` (ticks of a previous trial in the same launch) are ignored.
    """

    def __init__(self, target, bodies, params, start=0.0):
        self.target = np.asarray(target, dtype=float)
        self.bodies = set(bodies)
        self.params = params
        self.start = float(start)
        self.monitor = TrialMonitor(self.target, params.success_radius, params.time_limit, params.end_at_radius)
        self.recorder = SeriesRecorder()
        self.ticks = []
        self.missed_ticks = 0  # gaps in the pose stamps: ticks this record never saw (a lagging subscriber)
        self._tick = None
        self.contacts = []  # (t, (link group, body))
        self.end = None  # stamp of the deciding tick

    def _in_trial(self, t):
        return t >= self.start - 1e-6 and (self.end is None or t <= self.end + 1e-6)

    def add_pose(self, t, position):
        """A tick; True when it decides the trial (later ticks are ignored)."""
        if not self._in_trial(t) or self.end is not None:
            return False
        step = t - self.ticks[-1] if self.ticks else 0.0
        if step > 0:  # the tick period is the smallest step seen
            self._tick = min(self._tick or step, step)
            self.missed_ticks += max(0, int(round(step / self._tick)) - 1)
        self.ticks.append(t)
        self.recorder.add("pose", t, position, ("x", "y", "z"))
        if self.monitor.update(t, position) is not None:
            self.end = t
            return True
        return False

    def missing_at_end(self):
        """Channels still without a sample at the deciding tick among those that had one at the tick
        before it (all channels when the first tick decides): the end waits for them."""
        if self.end is None:
            return []
        previous = self.ticks[-2] if len(self.ticks) > 1 else -math.inf
        latest = {name: max(ts) for name, (_, ts, _) in self.recorder.channels.items() if name != "pose"}
        return sorted(name for name, t in latest.items() if previous - 1e-6 <= t < self.end - 1e-6)

    def add_pick(self, t):
        """The user's decision to end the trial at ROS time t; False when ignored (see TrialMonitor.user_pick)."""
        return self._in_trial(t) and self.end is None and self.monitor.user_pick(t)

    def add_contact(self, t, body_a, body_b):
        """A robot contact; returns its (link group, body) pair when it counts as a collision, else None."""
        if body_b in self.bodies:
            pair = (link_group(body_a, self.params.gripper_links), body_b)
        elif body_a in self.bodies:
            pair = (link_group(body_b, self.params.gripper_links), body_a)
        else:
            return None
        if self._in_trial(t):
            self.contacts.append((t, pair))
        return pair

    def add_sample(self, channel, t, values, columns):
        """A stamped sample of a recorded channel (velocities, weights, belief)."""
        if t >= self.start - 1e-6:
            self.recorder.add(channel, t, values, columns)

    def finish(self, failure=None):
        """(result dict, series columns); failure names why the trial could not end normally."""
        ticks = np.asarray(self.ticks)
        t0 = ticks[0] if len(ticks) else self.start
        t_end = self.end if self.end is not None else (ticks[-1] if len(ticks) else t0)
        contacts = [c for c in self.contacts if t0 - 1e-6 <= c[0] <= t_end + 1e-6]
        starts = contact_episodes([c[0] for c in contacts], [c[1] for c in contacts], self.params.contact_gap)
        columns = self.recorder.table(ticks, max_age=0.5) if len(ticks) else {}
        v_in = np.stack([columns.get("v_in_" + a, np.full(len(ticks), np.nan)) for a in "xyz"], axis=1)
        if len(ticks):
            columns["t"] = ticks - t0
            columns["in_contact"] = _per_tick([c[0] for c in contacts], ticks)
            columns["collision"] = _per_tick([contacts[i][0] for i in starts], ticks)
        outcome = self.monitor.outcome
        by_pair = Counter("%s/%s" % contacts[i][1] for i in starts)  # e.g. {"arm/prism0": 1, "gripper/box1": 2}
        result = {
            "collisions": len(starts),
            "collisions_by": dict(sorted(by_pair.items())),
            "direction_changes": direction_changes(v_in, np.radians(self.params.direction_change_deg)),
            "stamp": t_end,
            "ticks": len(ticks),
        }
        if outcome is not None and failure is None:
            result.update(
                success=outcome.success,
                time_s=outcome.time_s,
                reason=outcome.reason,
                final_distance_m=outcome.final_distance_m,
            )
        else:
            last = np.array([columns["x"][-1], columns["y"][-1], columns["z"][-1]]) if len(ticks) else None
            result.update(
                success=False,
                time_s=self.monitor.elapsed(t_end),
                reason=failure or "no ticks",
                final_distance_m=float(np.linalg.norm(last - self.target)) if last is not None else math.nan,
            )
        return result, columns


def _per_tick(event_times, ticks):
    """Number of events falling in each tick's interval (previous tick, this tick]."""
    idx = np.searchsorted(ticks, np.asarray(event_times, dtype=float) - 1e-9, side="left")
    return np.bincount(np.clip(idx, 0, len(ticks) - 1), minlength=len(ticks)).astype(float)

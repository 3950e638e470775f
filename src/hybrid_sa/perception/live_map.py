"""A live map (issue 33; `map: live`) beside the thesis's static one (2.3.1: built once, from the first cloud):
what decides when a frame is taken, how a cloud is thinned before insertion, how old a map may be when the
CA uses it, and how fast an obstacle the CA can still avoid given that age. ROS-free: the octomap node, the
simulator and the CA call these.
"""

import time

import numpy as np

MAP_MODES = ("static", "live")


def frame_ticks(rate_hz, tick_hz):
    """Ticks between camera frames in lockstep: the frame rate rounded to a whole number of control ticks
    (10 Hz at 60 Hz: every 6th tick), so that frames fall on the same ticks in every run."""
    if not (rate_hz > 0 and tick_hz > 0):
        raise ValueError("camera rate %r Hz and tick rate %r Hz must be positive" % (rate_hz, tick_hz))
    return max(1, int(round(tick_hz / rate_hz)))


def frame_due(tick, every):
    """Whether lockstep tick number `tick` (0 at the trial's first) takes a frame."""
    return tick % every == 0


def voxel_downsample(points, resolution):
    """One point per occupied voxel of the map's grid, the centroid of the voxel's points (as PCL's VoxelGrid):
    an insertion of N points costs N rays; after this, one per surface voxel."""
    points = np.asarray(points, float).reshape(-1, 3)
    if len(points) == 0:
        return points
    keys = np.floor(points / resolution).astype(np.int64)
    keys -= keys.min(axis=0)
    span = keys.max(axis=0) + 1
    flat = (keys[:, 0] * span[1] + keys[:, 1]) * span[2] + keys[:, 2]
    _, inverse, counts = np.unique(flat, return_inverse=True, return_counts=True)
    out = np.empty((len(counts), 3))
    for axis in range(3):
        out[:, axis] = np.bincount(inverse, weights=points[:, axis]) / counts
    return out


def map_age_problem(now, captured, max_age):
    """Why a map captured at `captured` [s] must not be used at `now` [s] (older than max_age, or from the
    future: a clock that went back), or None."""
    age = now - captured
    if age < 0:
        return "map stamped %.3f s after now: a clock that went back (a new trial?)" % -age
    if age > max_age:
        return "map %.3f s old (limit %.3f s)" % (age, max_age)
    return None


def avoidable_obstacle_speed(clearance, latency, frame_period, v_max):
    """[m/s] the fastest obstacle the CA still keeps clear of, given the map's age.

    The CA plans against the newest map, which shows an obstacle where it was when its frame was captured:
    at most latency + frame_period [s] ago (the processing, and the wait for the next frame). Over that time
    an obstacle at speed v moves v (latency + frame_period); the CA stays clear while that is within the
    clearance its footprint keeps beyond the gripper's own shape (the inscribed radius minus the gripper's
    radius), and only if the arm can move away at least as fast (v <= v_max, the CA's largest sampled speed)."""
    lag = latency + frame_period
    if not (clearance >= 0 and lag > 0 and v_max > 0):
        raise ValueError("clearance %r m, latency + frame period %r s and v_max %r m/s" % (clearance, lag, v_max))
    return min(v_max, clearance / lag)


class MapHandover:
    """The live map's fixed latency, the same on both engines: a map captured at t_c is used from the first
    tick at or after t_c + latency, never earlier even when it is ready earlier (a graph's map comes when its
    process is done; lockstep's simulator holds that tick until it has come). offer(stamp, map) as maps come;
    due(now) -> the newest map now due (older ones dropped), or None when none became due since the last."""

    def __init__(self, latency, kept=32):
        if not latency >= 0:
            raise ValueError("map latency %r s must be >= 0" % latency)
        self.latency, self.kept = float(latency), kept
        self.pending = []  # [(stamp, map)] by stamp
        self.newest = None  # the newest stamp offered or in use: an older map came out of order

    def offer(self, stamp, item):
        """False (not taken) for a map no newer than one already offered or in use."""
        if self.newest is not None and float(stamp) <= self.newest:
            return False
        self.newest = float(stamp)
        self.pending.append((float(stamp), item))
        del self.pending[: -self.kept]
        return True

    def in_use(self, stamp):
        """A map stamped `stamp` is in use without the handover (the first map of a trial)."""
        self.newest = float(stamp) if self.newest is None else max(self.newest, float(stamp))

    def due(self, now):
        ready = [e for e in self.pending if e[0] + self.latency <= now + 1e-9]
        if not ready:
            return None
        self.pending = [e for e in self.pending if e[0] > ready[-1][0]]
        return ready[-1][1]

    def clear(self):
        self.pending, self.newest = [], None


class MapAcks:
    """Lockstep's wait for a live frame's map (map:=live, the graph): the simulator holds the tick after a frame
    until the map's user says it has that frame's map (its stamp or a later one), so the map is in the user's
    MapHandover before any tick it may be used on, whatever the processing takes in wall time. Wall `timeout`
    without it: the tick goes on (the map is then late; the CA's max_map_age zeroes if it stays late).
    `cond` guards every call; clock injected, as LockstepGate's."""

    def __init__(self, timeout, cond, clock=time.monotonic, stop=lambda: False):
        self.timeout, self.cond, self.clock, self.stop = timeout, cond, clock, stop
        self.awaiting = None  # the stamp [s] of the frame whose map is awaited
        self.acked = None  # the newest acknowledged stamp [s]
        self.timeouts = 0

    def sent(self, stamp):
        """A frame stamped `stamp` [s] was published during the trial: its map is awaited."""
        with self.cond:
            self.awaiting = float(stamp)

    def ack(self, stamp):
        with self.cond:
            self.acked = float(stamp) if self.acked is None else max(self.acked, float(stamp))
            self.cond.notify_all()

    def wait(self):
        """Before the next tick: True when the awaited map came (or none is awaited), False after the timeout."""
        with self.cond:
            if self.awaiting is None:
                return True
            deadline = self.clock() + self.timeout
            came = lambda: self.acked is not None and self.acked >= self.awaiting - 1e-9  # noqa: E731
            while not came() and not self.stop() and self.clock() < deadline:
                self.cond.wait(max(0.0, min(0.2, deadline - self.clock())))
            ok = came() or self.stop()
            self.awaiting = None
            self.timeouts += not ok
            return ok

    def clear(self):
        """A reset: no frame of the old world is awaited."""
        with self.cond:
            self.awaiting, self.acked = None, None

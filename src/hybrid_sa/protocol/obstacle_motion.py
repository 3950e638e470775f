"""Obstacles that move, appear or disappear during a trial (issue 33), declared in the world file and
kinematic in the simulator: where an obstacle is at a trial time t is a pure function of its declaration,
so a lockstep trial is as deterministic with them as without.

    obstacles:
      - {name: slider, shape: box, position: [0.68, -0.30, 0.05], size: [0.06, 0.06, 0.10],
         motion: {through: [[0.68, 0.30, 0.05]], speed: 0.10, start: 2.0, mode: bounce}}
      - {name: late, shape: box, position: [...], size: [...], appear: 3.0}    # absent before 3 s
      - {name: gone, shape: box, position: [...], size: [...], remove: 4.0}    # absent from 4 s

motion: from `position` through the `through` waypoints at `speed` [m/s], from `start` [s] (held at
`position` before); `mode` once (stays at the last waypoint) or bounce (back and forth). Times are from the
trial's start (the supervisor's first tick). An obstacle present at no time of a 1 h trial is refused.
"""

import dataclasses

import numpy as np

MODES = ("once", "bounce")
MAX_SPEED = 0.5  # [m/s] the CA samples at most +-0.5 m/s: a faster obstacle no look-ahead can outrun
EVENT_KEYS = ("appear", "remove")


@dataclasses.dataclass(frozen=True)
class Motion:
    """An obstacle's declared schedule: waypoints (n, 3) from its position, speed, start, mode, and the
    times it appears and is removed (None: from the start / never)."""

    waypoints: np.ndarray
    speed: float = 0.0
    start: float = 0.0
    mode: str = "once"
    appear: float = None
    remove: float = None

    @property
    def moves(self):
        return len(self.waypoints) > 1

    @property
    def changes(self):
        """Whether anything about the obstacle depends on time."""
        return self.moves or self.appear is not None or self.remove is not None

    def present(self, t):
        """Whether the obstacle exists at trial time t [s]."""
        return (self.appear is None or t >= self.appear) and (self.remove is None or t < self.remove)

    def position(self, t):
        """(3,) position at trial time t [s]."""
        p = self.waypoints
        if not self.moves:
            return p[0].copy()
        seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        s = max(0.0, t - self.start) * self.speed
        if self.mode == "bounce":
            s = s % (2 * cum[-1])
            s = 2 * cum[-1] - s if s > cum[-1] else s
        s = min(s, cum[-1])
        i = min(int(np.searchsorted(cum, s, side="right")) - 1, len(seg) - 1)
        return p[i] + (p[i + 1] - p[i]) * ((s - cum[i]) / seg[i])

    def velocity(self, t, dt=1e-3):
        """(3,) velocity at t [m/s] (a backward difference; zero where held)."""
        return (self.position(t) - self.position(max(0.0, t - dt))) / dt if t > 0 else np.zeros(3)


def parse(obstacle):
    """(Motion, None) of an obstacle mapping (its `position` already a (3,) array), or (None, problem)."""
    where = "obstacles[%s]" % obstacle.get("name")
    m = obstacle.get("motion")
    points = [np.asarray(obstacle["position"], float)]
    speed, start, mode = 0.0, 0.0, "once"
    if m is not None:
        if not isinstance(m, dict) or set(m) - {"through", "speed", "start", "mode"}:
            return None, "%s.motion: expected {through, speed[, start, mode]}, got %r" % (where, m)
        through = m.get("through")
        try:
            extra = np.asarray(through, float)
        except (TypeError, ValueError):
            extra = None
        if extra is None or extra.ndim != 2 or extra.shape[1] != 3 or len(extra) == 0 or not np.all(np.isfinite(extra)):
            return None, "%s.motion.through: expected a list of finite (x, y, z) waypoints, got %r" % (where, through)
        points += list(extra)
        if np.any(np.linalg.norm(np.diff(points, axis=0), axis=1) < 1e-6):
            return None, "%s.motion.through: two consecutive waypoints coincide" % where
        speed = m.get("speed")
        if not _number(speed) or not 0 < speed <= MAX_SPEED:
            return None, "%s.motion.speed: %r; expected a speed in (0, %g] m/s" % (where, speed, MAX_SPEED)
        start = m.get("start", 0.0)
        if not _number(start) or start < 0:
            return None, "%s.motion.start: %r; expected a time >= 0 s" % (where, start)
        mode = m.get("mode", "once")
        if mode not in MODES:
            return None, "%s.motion.mode: %r; one of %s" % (where, mode, ", ".join(MODES))
    events = {}
    for key in EVENT_KEYS:
        v = obstacle.get(key)
        if v is not None and (not _number(v) or v < 0):
            return None, "%s.%s: %r; expected a time >= 0 s" % (where, key, v)
        events[key] = None if v is None else float(v)
    if events["appear"] is not None and events["remove"] is not None and events["remove"] <= events["appear"]:
        return None, "%s: removed at %g s, not after it appears at %g s" % (where, events["remove"], events["appear"])
    return Motion(np.array(points), float(speed), float(start), mode, **events), None


def _number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)

"""Which clear squares the CA may free in its costmap: only squares around goals it holds
(docs/architecture.md "Rules every node keeps"; thesis 2.3.1 frees the goal objects so that the gripper may reach them).

A square (centre (x, y), side s) is *bound* to a goal when it lies inside the goal's limit square:
centred on the goal, half side = footprint + margin, where the footprint is size / sqrt(2), the
half-extent of an upright cube of that size at any yaw (the goal detector estimates the yaw, the
limit does not depend on it). A square bound to no held goal is not applied: it waits among the
latest `max_pending` unbound squares for the next goals (goals and squares come on different topics,
in either order), and goals that change drop every applied square no longer bound to them.

What an applied square frees (free_mask): every cell in it except the lethal cells of an occupied
region (8-connected lethal cells of the static map) that its goal's own footprint does not explain. A
region is explained when it could be the goal's cube at some yaw, with one cell of discretisation on
each side: every cell centre within size/sqrt(2) + res of the goal's (x, y), and at most
((size + 2 res) / res)^2 cells. So a goal that claims to stand on an obstacle, in its inflation or
beside it (a wrong detection, or a sender that got past goal_publishers) frees the free and unknown
cells of its square but never the obstacle's lethal cells, and an obstacle touching a real goal keeps
the goal itself lethal (the CA then steers around both: a safe failure, logged). Measured on the
shipped sim1_central map (0.01 m): each 0.07 m cube is 64 cells within 0.050 m of its centre (limit 81
cells, 0.059 m), the prism 149 cells out to 0.065 m from its centre. An obstacle no larger than a goal,
wholly under it, is indistinguishable from the goal and is freed.
"""

import numpy as np
from scipy.ndimage import label

TOLERANCE = 1e-6  # [m] float rounding of a square computed as size + 2 margin


class GoalClearing:
    """Clear squares bound to the held goals; `applied` lists the (center_xy, side) to free."""

    def __init__(self, margin, max_pending=32):
        if not margin >= 0:
            raise ValueError("margin must be >= 0, got %r" % (margin,))
        self.margin = float(margin)
        self.max_pending = int(max_pending)
        self.reset()

    def reset(self):
        """Forget the goals and every square."""
        self.goals = None  # {id: ((x, y), size)}, None before any goals
        self._applied = {}  # key -> (center, side)
        self._pending = {}  # key -> (center, side), insertion order = age

    @property
    def applied(self):
        return list(self._applied.values())

    def limit_half_side(self, size):
        """Half side of the largest square that may be freed around a goal of this size [m]."""
        return size / np.sqrt(2.0) + self.margin

    def bound_goal(self, center, side):
        """Id of a held goal whose limit square contains the square, or None."""
        for goal_id, (xy, size) in (self.goals or {}).items():
            if np.max(np.abs(np.asarray(center) - xy)) + side / 2.0 <= self.limit_half_side(size) + TOLERANCE:
                return goal_id
        return None

    def offer(self, center, side):
        """A new square: (applied?, id of the goal it is bound to or None). Repeats are harmless."""
        center = np.asarray(center, dtype=float).reshape(2)
        key = (round(center[0], 4), round(center[1], 4), round(float(side), 4))
        goal_id = self.bound_goal(center, side)
        if goal_id is None:
            self._pending.pop(key, None)
            self._pending[key] = (center, float(side))
            while len(self._pending) > self.max_pending:
                self._pending.pop(next(iter(self._pending)))
            return False, None
        new = key not in self._applied
        self._applied[key] = (center, float(side))
        return new, goal_id

    def set_goals(self, goals):
        """New goals {id: ((x, y), size)}: squares are re-bound; the number of dropped applied squares."""
        self.goals = {g: (np.asarray(xy, dtype=float).reshape(2), float(size)) for g, (xy, size) in goals.items()}
        dropped = [k for k, (c, s) in self._applied.items() if self.bound_goal(c, s) is None]
        for k in dropped:
            del self._applied[k]
        for k, (c, s) in list(self._pending.items()):
            if self.bound_goal(c, s) is not None:
                self._applied[k] = self._pending.pop(k)
        return len(dropped)

    def free_mask(self, lethal, centers, resolution):
        """(cells the applied squares free, lethal cells inside them kept): lethal (rows, cols) bool of the
        static map, centers (rows, cols, 2) its cell centres, resolution its cell side [m]; see the
        module docstring."""
        regions, count = label(lethal, structure=np.ones((3, 3), dtype=bool))
        sizes = np.bincount(regions.ravel(), minlength=count + 1)
        free = np.zeros(lethal.shape, dtype=bool)
        kept = 0
        for center, side in self._applied.values():
            xy, size = self.goals[self.bound_goal(center, side)]
            inside = np.all(np.abs(centers - center) <= side / 2.0, axis=-1)
            beyond = np.linalg.norm(centers - xy, axis=-1) > size / np.sqrt(2.0) + resolution + TOLERANCE
            too_large = sizes > ((size + 2 * resolution) / resolution) ** 2 + TOLERANCE
            unexplained = np.union1d(regions[beyond & lethal], np.flatnonzero(too_large))
            held = lethal & np.isin(regions, unexplained)
            free |= inside & ~held
            kept += int(np.count_nonzero(inside & held))
        return free, kept

    def covers(self, xy):
        """True when an applied square contains the point (x, y)."""
        return any(np.all(np.abs(np.asarray(xy) - c) <= s / 2.0) for c, s in self._applied.values())

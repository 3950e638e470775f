"""What rviz shows, without ROS: goal colours from the belief p(g), the gripper's trail, velocity arrows."""

import numpy as np

# p(g) = 0 -> blue-grey, p(g) = 1 -> orange-red: the likely goal stands out on a grey table.
LOW_COLOR = np.array([0.35, 0.45, 0.75])
HIGH_COLOR = np.array([1.0, 0.35, 0.05])


def belief_color(p):
    """RGB in [0, 1] for a goal probability p (clipped to [0, 1]; NaN, i.e. no belief yet, is grey)."""
    if not np.isfinite(p):
        return np.array([0.6, 0.6, 0.6])
    p = float(np.clip(p, 0.0, 1.0))
    return (1.0 - p) * LOW_COLOR + p * HIGH_COLOR


def belief_scale(p, size, gain=0.5):
    """Edge of a goal's marker: the cube's size grown by gain·p(g) (NaN counts as 0)."""
    return size * (1.0 + gain * (float(np.clip(p, 0.0, 1.0)) if np.isfinite(p) else 0.0))


def arrow_points(position, velocity, seconds):
    """Start and end of a velocity arrow: from the gripper to where `seconds` of v would take it."""
    start = np.asarray(position, dtype=float)
    return start, start + seconds * np.asarray(velocity, dtype=float)


class Trail:
    """The gripper's path: points at least min_step apart, at most max_points (oldest dropped).

    Starts over when time goes backwards (a bag looped, the world was reset) or the gripper jumps
    more than jump in one sample (a reset that kept the clock).
    """

    def __init__(self, min_step=0.003, max_points=5000, jump=0.2):
        self.min_step, self.max_points, self.jump = min_step, max_points, jump
        self.times, self.points = [], []
        self._last_t, self._last_p = None, None

    def add(self, t, position):
        """Feed one pose at time t; True when the trail changed."""
        p = np.asarray(position, dtype=float)
        if not np.all(np.isfinite(p)):
            return False
        restart = self._last_t is not None and (t < self._last_t or np.linalg.norm(p - self._last_p) > self.jump)
        self._last_t, self._last_p = t, p
        if restart:
            self.times, self.points = [], []
        if self.points and np.linalg.norm(p - self.points[-1]) < self.min_step:
            return restart
        self.times.append(t)
        self.points.append(p)
        if len(self.points) > self.max_points:
            del self.times[0], self.points[0]
        return True


def render_area(image):
    """The 3D view of config/hybrid_sa.rviz's layout in a full-window screenshot (H, W, 3): right of
    the left dock (470 of 1280 px), between the toolbar and the time panel."""
    h, w = image.shape[:2]
    return image[int(0.1 * h) : int(0.85 * h), int(0.4 * w) : int(0.98 * w)]


def pixel_std(image):
    """Standard deviation of the pixel values: about 0 for a blank (uniform) image."""
    return float(np.asarray(image, dtype=float).std())


# The nodes whose status codes rviz shows (hybrid_sa/NodeStatus on <node>/status: each node's ~status under
# sim.launch's names).
STATUS_NODES = ("ur_control", "octomap", "goal_detector", "sc", "ca", "blend")


class StatusBoard:
    """The nodes' status codes for rviz: a line per node whose latest code is not OK, and for `hold` seconds
    (of the statuses' stamps) one that was not OK and is again (a refused message, a single late tick: else
    gone before anyone could read it). Time going back (a bag looped, a reset) forgets the ended ones."""

    def __init__(self, hold=2.0):
        self.hold = hold
        self.current = {}  # node -> (code, name, detail, t)
        self.ended = {}  # node -> (name, detail, t of the OK that ended it)

    def update(self, node, code, name, detail, t):
        previous = self.current.get(node)
        if previous is not None and t < previous[3]:
            self.ended.clear()
        if code == 0 and previous is not None and previous[0] != 0:
            self.ended[node] = (previous[1], previous[2], t)
        elif code != 0:
            self.ended.pop(node, None)
        self.current[node] = (code, name, detail, t)

    def lines(self, t):
        """'node: NAME' per node not OK now, or not OK until less than hold ago ('node: NAME (ended)')."""
        out = []
        for node in sorted(set(self.current) | set(self.ended), key=_status_order):
            code, name, _detail, _t = self.current.get(node, (0, "OK", "", t))
            if code != 0:
                out.append("%s: %s" % (node, name))
            elif node in self.ended and 0 <= t - self.ended[node][2] < self.hold:
                out.append("%s: %s (ended)" % (node, self.ended[node][0]))
        return out


def _status_order(node):
    return (STATUS_NODES.index(node) if node in STATUS_NODES else len(STATUS_NODES), node)

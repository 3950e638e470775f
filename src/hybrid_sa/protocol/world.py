"""World descriptions (config/worlds/<name>.yaml): table, robot start, goal cubes, obstacles, camera.

Frames: `world` has its origin on the table top under the UR10's base, x away from the robot,
y to its left, z up; `base_link` coincides with `world` (the base stands on the table top), so
every position here is also a base_link position. Obstacle and goal positions are body centres.
load_world checks every field and names the one that is wrong (e.g. "goals[1].size").
"""

import os

import numpy as np

from hybrid_sa.protocol import obstacle_motion
from hybrid_sa.protocol.params import config_path, load_yaml

SHAPES = ("box", "cylinder", "hexagonal_prism")


def world_path(name):
    """Path of config/worlds/<name>.yaml (a path to a .yaml file is returned as it is)."""
    return name if name.endswith(".yaml") else config_path("worlds", name + ".yaml")


def world_stem(name):
    """The name of a world in trial names and file names: a path's file stem (results/series/ holds
    files, not folders), a name under config/worlds/ as it is."""
    return os.path.splitext(os.path.basename(name))[0] if name.endswith(".yaml") else name


def available_worlds():
    """Names of the worlds under config/worlds/."""
    return sorted(f[:-5] for f in os.listdir(config_path("worlds")) if f.endswith(".yaml"))


def load_world(name):
    """The world as a dict, checked field by field (ValueError naming the field); vectors as np arrays."""
    path = world_path(name)
    if not os.path.isfile(path):
        raise ValueError("world %s: no file %s (worlds: %s)" % (name, path, ", ".join(available_worlds())))
    return check_world(load_yaml(path), name)


def check_world(world, name="world"):
    """Validates a world dict in place and returns it (see load_world)."""
    check = _Checker(name)
    if not isinstance(world, dict):
        check.fail("", "expected a mapping, got %r" % (world,))
    table = check.mapping(world, "table")
    check.vec(table, "center", "table")
    check.vec(table, "size", "table", positive=True)
    check.positive(table, "height", "table")
    robot = check.mapping(world, "robot")
    for key in ("gripper_start", "park"):
        check.vec(robot, key, "robot")
    ws = check.mapping(robot, "workspace", "robot")
    lo, hi = check.vec(ws, "min", "robot.workspace"), check.vec(ws, "max", "robot.workspace")
    if np.any(lo >= hi):
        check.fail("robot.workspace", "min %s not below max %s" % (lo, hi))
    goals = check.sequence(world, "goals")
    for i, g in enumerate(goals):
        where = "goals[%d]" % i
        check.string(g, "id", where)
        check.integer(g, "tag_id", where)
        check.vec(g, "position", where)
        check.positive(g, "size", where)
    ids = [g["id"] for g in goals]
    if len(set(ids)) != len(ids):
        check.fail("goals", "duplicate goal ids %s" % ids)
    for i, o in enumerate(world.get("obstacles") or []):
        where = "obstacles[%d]" % i
        check.string(o, "name", where)
        if o.get("shape") not in SHAPES:
            check.fail(where + ".shape", "unknown shape %r (one of %s)" % (o.get("shape"), ", ".join(SHAPES)))
        check.vec(o, "position", where)
        if o["shape"] == "box":
            check.vec(o, "size", where, positive=True)
        else:
            check.positive(o, "radius", where)
            check.positive(o, "height", where)
        problem = obstacle_motion.parse(o)[1]  # moving / appearing / removed (issue 33)
        if problem:
            check.fail(where + problem.split(":", 1)[0][len("obstacles[%s]" % o["name"]) :], problem.split(": ", 1)[1])
    world["obstacles"] = world.get("obstacles") or []
    names = ids + [o["name"] for o in world["obstacles"]] + ["table", "floor"]
    if len(set(names)) != len(names):
        check.fail("obstacles", "body names must be unique: %s" % names)
    camera = check.mapping(world, "camera")
    check.vec(camera, "position", "camera")
    check.vec(camera, "target", "camera")
    for key in ("width", "height"):
        check.integer(camera, key, "camera", minimum=1)
    for key in ("vertical_fov_deg", "near", "far"):
        check.positive(camera, key, "camera")
    if camera["near"] >= camera["far"]:
        check.fail("camera.near", "near %g not below far %g" % (camera["near"], camera["far"]))
    return world


def goal_target(goal, pick_offset):
    """The pick target of a cube: centre of its top face raised by pick_offset (gripper pointing down)."""
    return goal["position"] + np.array([0.0, 0.0, goal["size"] / 2.0 + pick_offset])


class _Checker:
    def __init__(self, name):
        self.name = name

    def fail(self, field, problem):
        raise ValueError("world %s: %s: %s" % (self.name, field or "<top>", problem))

    def _get(self, d, key, where):
        field = "%s.%s" % (where, key) if where else key
        if not isinstance(d, dict) or key not in d or d[key] is None:
            self.fail(field, "missing")
        return d[key], field

    def mapping(self, d, key, where=""):
        value, field = self._get(d, key, where)
        if not isinstance(value, dict):
            self.fail(field, "expected a mapping, got %r" % (value,))
        return value

    def sequence(self, d, key, where=""):
        value, field = self._get(d, key, where)
        if not isinstance(value, list) or not value:
            self.fail(field, "expected a non-empty list, got %r" % (value,))
        return value

    def vec(self, d, key, where, positive=False):
        value, field = self._get(d, key, where)
        try:
            v = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            v = None
        if v is None or v.shape != (3,) or not np.all(np.isfinite(v)):
            self.fail(field, "expected a finite (x, y, z), got %r" % (value,))
        if positive and np.any(v <= 0):
            self.fail(field, "expected positive sizes, got %r" % (value,))
        d[key] = v
        return v

    def positive(self, d, key, where):
        value, field = self._get(d, key, where)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value <= 0:
            self.fail(field, "expected a positive number, got %r" % (value,))
        d[key] = float(value)
        return d[key]

    def integer(self, d, key, where, minimum=0):
        value, field = self._get(d, key, where)
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            self.fail(field, "expected an integer >= %d, got %r" % (minimum, value))
        return value

    def string(self, d, key, where):
        value, field = self._get(d, key, where)
        if not isinstance(value, str) or not value:
            self.fail(field, "expected a non-empty name, got %r" % (value,))
        return value

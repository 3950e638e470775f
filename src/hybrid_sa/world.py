"""World descriptions (config/worlds/<name>.yaml): table, robot start, goal cubes, obstacles, camera.

Frames: `world` has its origin on the table top under the UR10's base, x away from the robot,
y to its left, z up; `base_link` coincides with `world` (the base stands on the table top), so
every position here is also a base_link position.
"""
import os

import numpy as np

from hybrid_sa.params import config_path, load_yaml

SHAPES = ("box", "cylinder", "hexagonal_prism")


def world_path(name):
    """Path of config/worlds/<name>.yaml (a path to a .yaml file is returned as it is)."""
    return name if name.endswith(".yaml") else config_path("worlds", name + ".yaml")


def available_worlds():
    """Names of the worlds under config/worlds/."""
    return sorted(f[:-5] for f in os.listdir(config_path("worlds")) if f.endswith(".yaml"))


def load_world(name):
    """The world as a dict, checked: goals with unique ids, known obstacle shapes, 3-vectors."""
    world = load_yaml(world_path(name))
    ids = [g["id"] for g in world["goals"]]
    if len(set(ids)) != len(ids):
        raise ValueError("world %s: duplicate goal ids %s" % (name, ids))
    for g in world["goals"]:
        g["position"] = _vec3(g["position"], "goal " + g["id"])
    for o in world.get("obstacles", []):
        if o["shape"] not in SHAPES:
            raise ValueError("world %s: obstacle %s has unknown shape %r (one of %s)"
                             % (name, o["name"], o["shape"], SHAPES))
        o["position"] = _vec3(o["position"], "obstacle " + o["name"])
    world["robot"]["gripper_start"] = _vec3(world["robot"]["gripper_start"], "gripper_start")
    return world


def goal_target(goal, pick_offset):
    """The pick target of a cube: centre of its top face raised by pick_offset (gripper pointing down)."""
    return goal["position"] + np.array([0.0, 0.0, goal["size"] / 2.0 + pick_offset])


def _vec3(value, what):
    v = np.asarray(value, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError("%s: expected a finite (x, y, z), got %r" % (what, value))
    return v

"""Hand-made variants of sim3 that cannot give a valid trial (issue 30), as a new user writes them:
each with the field its refusal must name. Used by test_world_check.py and tools/reliability.py."""

import copy
import os

import yaml

from hybrid_sa.protocol.params import load_yaml
from hybrid_sa.protocol.world import world_path


def _goal_far(w):
    w["goals"][0]["position"] = [2.95, 0.25, 0.035]  # 2 m beyond the workspace


def _on_goal(w):
    w["obstacles"].append({"name": "post", "shape": "box", "position": [0.95, 0.25, 0.10], "size": [0.10, 0.10, 0.20]})


def _at_start(w):
    w["obstacles"].append(
        {"name": "ring", "shape": "cylinder", "position": [0.40, 0.0, 0.10], "radius": 0.10, "height": 0.20}
    )


def _camera_down(w):
    w["camera"].update(position=[0.70, 0.0, 1.50], target=[0.70, 0.0, 0.0])  # straight down: no roll


def _hidden(w):
    w["obstacles"].append(
        {"name": "screen", "shape": "box", "position": [1.12, 0.20, 0.25], "size": [0.04, 0.30, 0.50]}
    )


def _nan(w):
    w["goals"][1]["position"] = [0.95, float("nan"), 0.035]


def _negative(w):
    w["obstacles"][0]["size"] = [0.10, -0.50, 0.25]


# name -> (what the user did, change to sim3, the field the refusal names)
REFUSED = {
    "goal_far": ("a goal 2 m outside the workspace", _goal_far, "goals[0].position"),
    "on_goal": ("an obstacle standing on a goal", _on_goal, "obstacles[2]"),
    "at_start": ("an obstacle around the gripper's start", _at_start, "obstacles[2]"),
    "camera_down": ("a camera looking straight down (degenerate orientation)", _camera_down, "camera.target"),
    "hidden": ("a goal's tag hidden from the camera by an obstacle", _hidden, "goals[0].position"),
    "nan": ("a NaN goal position", _nan, "goals[1].position"),
    "negative": ("a negative obstacle size", _negative, "obstacles[0].size"),
}


def variant(name, directory, change=None):
    """Writes sim3 changed by REFUSED[name] (or by `change`) to directory/<name>.yaml; returns its path."""
    world = copy.deepcopy(load_yaml(world_path("sim3")))
    world["name"] = name
    (change or REFUSED[name][1])(world)
    path = os.path.join(directory, name + ".yaml")
    with open(path, "w") as f:
        yaml.safe_dump(world, f, default_flow_style=None)
    return path

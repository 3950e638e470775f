"""Per-tick cost of the human inputs and the rviz trail: far below the 16.7 ms of a 60 Hz tick."""

import math

import numpy as np

from hybrid_sa.inputs.keyboard_teleop import KeyboardCommand
from hybrid_sa.inputs.myo_control import MyoController, quaternion_from_euler
from hybrid_sa.protocol.params import load_defaults
from hybrid_sa.visualization import Trail


def benchmarks():
    cfg = load_defaults("myo_control")
    myo = MyoController(math.radians(cfg["threshold_deg"]), cfg["speed"], cfg["axis_map"])
    myo.on_orientation((0.0, 0.0, 0.0, 1.0), 0.0)
    q = quaternion_from_euler(0.3, -0.4, 0.5)

    def myo_tick():
        myo.on_orientation(q, 0.01)
        return myo.command(0.01)

    keys = KeyboardCommand(load_defaults("keyboard_teleop")["keys"], 0.15)

    def key_tick():
        keys.press("w", 0.0)
        return keys.velocity(0.0)

    trail = Trail(max_points=5000)
    points = np.cumsum(np.full((6000, 3), 0.004), axis=0)
    state = {"i": 0}

    def trail_tick():
        state["i"] += 1
        return trail.add(state["i"] * 0.0167, points[state["i"] % 6000])

    yield "myo: orientation + eq. 3.7-3.11 per tick", "< 0.1 ms (tick 16.7 ms)", myo_tick, 2000
    yield "keyboard: key + command per tick", "< 0.05 ms", key_tick, 2000
    yield "viz: trail point per tick (5000 kept)", "< 0.05 ms", trail_tick, 2000

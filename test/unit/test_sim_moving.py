"""Scheduled obstacles in the simulator (issue 33): kinematic, where their schedule has them at the trial's
time, absent before they appear and after removal, and their contacts with the arm counted like any other."""

import copy

import numpy as np

from hybrid_sa.protocol.params import node_defaults
from hybrid_sa.protocol.world import check_world, load_world
from hybrid_sa.sim.simulation import ABSENT, Simulation


def world_with(*extra):
    w = copy.deepcopy(load_world("sim3"))
    w["obstacles"] = list(w["obstacles"]) + [dict(o) for o in extra]
    return check_world(w, "sim3_moving")


def test_a_slider_moves_on_schedule_and_a_late_block_appears_and_a_removed_one_goes():
    start = [0.40, -0.30, 0.12]  # level with the gripper's start, to its right
    world = world_with(
        {
            "name": "slider",
            "shape": "box",
            "position": start,
            "size": [0.04, 0.04, 0.04],
            "motion": {"through": [[0.40, 0.30, 0.12]], "speed": 0.2, "start": 0.5},
        },
        {"name": "late", "shape": "box", "position": [0.9, 0.0, 0.05], "size": [0.05, 0.05, 0.1], "appear": 0.5},
        {"name": "gone", "shape": "box", "position": [0.9, 0.3, 0.05], "size": [0.05, 0.05, 0.1], "remove": 0.5},
    )
    params = node_defaults("ur_control", obstacles="ghost", start_z=0.0)
    sim = Simulation(world, params)
    try:
        assert np.allclose(sim.scene.pose("late")[0], ABSENT) and np.allclose(
            sim.scene.pose("gone")[0], [0.9, 0.3, 0.05]
        )
        hits = set()
        for _ in range(int(round(3.5 / sim.dt))):  # 0.5 s held, then 0.6 m at 0.2 m/s: 3 s
            sim.tick(np.zeros(3))
            hits |= {link for link, body, _ in sim.contacts() if body == "slider"}
        assert np.allclose(sim.scene.pose("slider")[0], [0.40, 0.30, 0.12], atol=1e-6)
        assert np.allclose(sim.scene.pose("late")[0], [0.9, 0.0, 0.05]) and np.allclose(
            sim.scene.pose("gone")[0], ABSENT
        )
        assert any(link.startswith("gripper") for link in hits)  # it slid through the parked gripper
        sim.load(world)  # a reset starts the schedule over
        assert sim.elapsed == 0.0 and np.allclose(sim.scene.pose("slider")[0], start)
    finally:
        sim.close()

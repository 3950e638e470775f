#!/usr/bin/env python3
"""Bitwise identity of the CA decisions across a speed change (issue 28): record them before, check them after.

    python3 test/bench/identity_volumetric.py inputs INPUTS [N]   # N random cases per world (default 250), once
    python3 test/bench/identity_volumetric.py record INPUTS OUT   # every decision's outputs with this checkout
    python3 test/bench/identity_volumetric.py check INPUTS OUT BASELINE   # record, then compare bitwise

Scenes as bench_volumetric.py builds them (a fresh OctoMap of the first PyBullet frame; the 2D costmap with the
goals' clear squares), for forearm_post and sim1_central; per case a gripper position (a third near the obstacle),
the arm placed there by the simulator's IK, a v_in towards a goal with a random error (some with z, some zero)
and a belief. Per case, with escape_inscribed on and off: the arm model's motion; the volumetric evaluation with
and without the arm and the planar one; hybrid_goal's choice over each (the volumetric one reusing the arm
verdicts, as the node does, and checking every verdict anew). Every field of every Evaluation is compared by its
bytes (dtype and shape too); fields the baseline lacks (added since) are not.
"""

import dataclasses
import inspect
import os
import pickle
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench_volumetric as bv  # noqa: E402

from hybrid_sa.control.arm_model import ArmModel  # noqa: E402
from hybrid_sa.control.avoidance import SafeVelocitySampler  # noqa: E402
from hybrid_sa.control.costmap import Costmap2D  # noqa: E402
from hybrid_sa.control.goal_aware import GoalAwareAvoidance  # noqa: E402
from hybrid_sa.control.volumetric import ArmMotion, Costmap3D, GoalColumn, VolumetricSampler  # noqa: E402
from hybrid_sa.perception.occupancy import OccupancyMap, filter_cloud  # noqa: E402
from hybrid_sa.protocol.params import node_defaults  # noqa: E402
from hybrid_sa.sim.camera import LINK_TO_OPTICAL  # noqa: E402
from hybrid_sa.sim.robot import cmeel_share, dls_joint_velocity, robot_urdf  # noqa: E402
from hybrid_sa.sim.simulation import Simulation  # noqa: E402

CA, VOL = bv.CA, bv.VOL
WORLDS = ("forearm_post", "sim1_central")


def random_case(rng, goals, obstacle):
    """(gripper position, v_in, belief) of one case."""
    xy = obstacle + rng.normal(0, 0.09, 2) if rng.random() < 1 / 3 else rng.uniform([0.3, -0.5], [1.05, 0.5])
    pose = np.array([xy[0], xy[1], rng.uniform(0.05, 0.3)])
    d = np.asarray(goals[rng.integers(len(goals))]["position"], float) - pose
    d[2] = 0.0 if rng.random() < 0.6 else d[2]
    c, s = np.cos(rng.normal(0, 0.5)), np.sin(rng.normal(0, 0.5))
    d[:2] = [c * d[0] - s * d[1], s * d[0] + c * d[1]]
    v = np.zeros(3) if rng.random() < 0.05 else d / np.linalg.norm(d) * rng.choice([0.1, rng.uniform(0.02, 0.2)])
    p = rng.uniform(0, 1)
    belief = [None, {"box0": p, "box1": 1 - p}, {"box1": 0.9, "box0": 0.1}][rng.choice(3, p=[0.05, 0.75, 0.2])]
    return pose, v, belief


def world_inputs(world, n, rng):
    """The scene of one world (leaves, projected map, goals) and n cases (position, joints, v_in, belief)."""
    sim = Simulation(world, node_defaults("ur_control"))
    try:
        sim.place(sim.world["robot"]["park"])
        _, _, points = sim.render()
        cam = sim.camera
        tree = OccupancyMap(bv.OCTOMAP["resolution"])
        tree.insert(
            filter_cloud(
                points.reshape(-1, 3),
                cam.link_rotation @ LINK_TO_OPTICAL,
                cam.position,
                bv.OCTOMAP["pointcloud_min_z"],
                bv.OCTOMAP["pointcloud_max_z"],
            ),
            cam.position,
        )
        projected = tree.project(bv.OCTOMAP["occupancy_min_z"], bv.OCTOMAP["occupancy_max_z"])
        goals, obstacle = sim.world["goals"], np.asarray(sim.world["obstacles"][0]["position"][:2], float)
        cases = [(np.array(p), bv.V_IN.copy(), {"box1": 0.9, "box0": 0.1}) for p in bv.POSES.values()]
        placed = []
        while len(placed) < n:
            pose, v, belief = cases.pop(0) if cases else random_case(rng, goals, obstacle)
            try:
                sim.place(pose)
            except ValueError:  # out of the arm's reach
                continue
            placed.append((pose, sim.robot.joint_positions()[sim.robot.arm_columns], v, belief))
    finally:
        sim.close()
    return dict(
        leaves=tree.leaves(VOL["min_z"], VOL["max_z"]),
        goals=goals,
        projected=(projected.grid, projected.resolution, projected.origin),
        cases=placed,
    )


def fields(evaluation):
    """Every field of an Evaluation, and the velocity it sends."""
    out = {f.name: getattr(evaluation, f.name) for f in dataclasses.fields(evaluation)}
    out["velocity"] = evaluation.velocity
    return out


def costmaps(scene):
    """(3D cost, inflated 2D costmap with the goals' clear squares) of a scene, as bench_volumetric.py builds them."""
    goals = scene["goals"]
    columns = [
        GoalColumn(np.asarray(g["position"][:2]), g["size"] + 0.06, g["position"][2] - g["size"] / 2) for g in goals
    ]
    cm3 = Costmap3D.from_leaves(
        *scene["leaves"],
        VOL["resolution"],
        VOL["min_z"],
        VOL["max_z"],
        CA["inscribed_radius"],
        CA["inflation_radius"],
        CA["cost_scaling_factor"],
        columns,
    )
    cm2 = Costmap2D.from_occupancy(*scene["projected"])
    for g in goals:
        cm2.clear_square(np.asarray(g["position"][:2]), g["size"] + 0.06)
    return cm3, cm2.inflate(CA["inscribed_radius"], CA["inflation_radius"], CA["cost_scaling_factor"])


def decisions(inputs):
    """Per case and escape_inscribed setting: the outputs of every decision (module docstring)."""
    arm = ArmModel.from_urdf(
        open(robot_urdf("file://" + cmeel_share() + "/")).read(), VOL["arm_links"], VOL["tip_link"]
    )
    reuse = "evaluation" in inspect.signature(VolumetricSampler.candidate_space).parameters  # a baseline may lack it

    def law(J, twist):
        return dls_joint_velocity(J, twist, VOL["damping"], VOL["singular_threshold"])

    out = []
    for escape in (True, False):
        planar = SafeVelocitySampler(
            escape_inscribed=escape,
            **{k: CA[k] for k in ("v_min", "v_max", "samples", "t_max", "t_samples", "c_scale", "u_scale")},
        )
        sampler = VolumetricSampler(
            c_scale=CA["c_scale"],
            u_scale=CA["u_scale"],
            escape_inscribed=escape,
            **{
                k: VOL[k]
                for k in (
                    "v_min",
                    "v_max",
                    "samples",
                    "t_max",
                    "t_samples",
                    "arm_padding",
                    "arm_time_stride",
                    "arm_batch",
                )
            },
        )
        for world, scene in inputs.items():
            cm3, cm2 = costmaps(scene)
            aware = GoalAwareAvoidance(
                cm2, [g["id"] for g in scene["goals"]], [g["position"][:2] for g in scene["goals"]], planar
            )
            for pose, q, v, belief in scene["cases"]:
                centres, M = arm.motion(q, law)
                motion = ArmMotion(centres, arm.sphere_radius, M)
                thesis = sampler.evaluate(cm3, pose, v, motion)
                space = sampler.candidate_space(cm3, motion, thesis) if reuse else sampler.candidate_space(cm3, motion)
                chosen = aware.choose(thesis, belief, space)
                blind = sampler.evaluate(cm3, pose, v)
                flat = planar.evaluate(cm2, pose[:2], v[:2])
                out.append(
                    dict(
                        world=world,
                        escape=escape,
                        centres=centres,
                        M=M,
                        thesis=fields(thesis),
                        chosen=fields(chosen),
                        rechosen=chosen is not thesis,
                        fresh=fields(aware.choose(thesis, belief, sampler.candidate_space(cm3, motion))),
                        blind=fields(blind),
                        blind_chosen=fields(aware.choose(blind, belief, sampler.candidate_space(cm3))),
                        flat=fields(flat),
                        flat_chosen=fields(aware.choose(flat, belief)),
                    )
                )
    return out


def equal(now, before):
    """Bitwise equality of recorded outputs (before's keys only: fields added since are not compared)."""
    if isinstance(before, dict):
        return before.keys() <= now.keys() and all(equal(now[k], before[k]) for k in before)
    if isinstance(now, np.ndarray) or isinstance(before, np.ndarray):
        now, before = np.asarray(now), np.asarray(before)
        return now.dtype == before.dtype and now.shape == before.shape and now.tobytes() == before.tobytes()
    return type(now) is type(before) and now == before


def main(argv):
    if argv[0] == "inputs":
        rng = np.random.default_rng(28)
        inputs = {w: world_inputs(w, int(argv[2]) if len(argv) > 2 else 250, rng) for w in WORLDS}
        with open(argv[1], "wb") as f:
            pickle.dump(inputs, f)
        return 0
    with open(argv[1], "rb") as f:
        records = decisions(pickle.load(f))
    with open(argv[2], "wb") as f:
        pickle.dump(records, f)
    print(
        "%d cases: %d re-chosen with the arm check, %d stops, %d with more than one candidate arm-checked"
        % (
            len(records),
            sum(r["rechosen"] for r in records),
            sum(r["thesis"]["best"] < 0 for r in records),
            sum(r["thesis"]["arm_checked"] > 1 for r in records),
        )
    )
    if argv[0] != "check":
        return 0
    with open(argv[3], "rb") as f:
        baseline = pickle.load(f)
    differ = [(i, k) for i, (r, b) in enumerate(zip(records, baseline)) for k in b if not equal(r[k], b[k])]
    differ += [(i, "fresh != chosen") for i, r in enumerate(records) if not equal(r["fresh"], r["chosen"])]
    print(
        "%d cases (%d evaluations, %d choices) against %s: %s"
        % (
            len(records),
            3 * len(records),
            4 * len(records),
            argv[3],
            "bitwise equal" if not differ and len(records) == len(baseline) else "DIFFER: %s" % differ[:20],
        )
    )
    return 1 if differ or len(records) != len(baseline) else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

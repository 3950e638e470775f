"""Volumetric CA (issue 19): one decision with the arm check at 60 Hz (target <= 5 ms), hybrid_goal's (the
goal-aware re-choice on top), the planar decision on the same scene beside it, and the 3D cost rebuilt
from a new map (target <= 1 s).

The scene is forearm_post's first PyBullet frame (gripper parked, as the nodes get it) in a fresh 1 cm
OctoMap; the decisions are taken with the arm placed as on the way to box1 beside the post, where the
arm check has work to do (candidates that swing the forearm into the post fail), and in free space.
"""

import numpy as np

from hybrid_sa.control.arm_model import ArmModel
from hybrid_sa.control.avoidance import SafeVelocitySampler
from hybrid_sa.control.costmap import Costmap2D
from hybrid_sa.control.goal_aware import GoalAwareAvoidance
from hybrid_sa.control.volumetric import ArmMotion, Costmap3D, GoalColumn, VolumetricSampler
from hybrid_sa.perception.occupancy import OccupancyMap, filter_cloud
from hybrid_sa.protocol.params import load_defaults, node_defaults
from hybrid_sa.sim.camera import LINK_TO_OPTICAL
from hybrid_sa.sim.robot import cmeel_share, dls_joint_velocity, robot_urdf
from hybrid_sa.sim.simulation import Simulation

CA = load_defaults("ca")
OCTOMAP = load_defaults("octomap")
VOL = CA["volumetric"]
WORLD = "forearm_post"
POSES = {"beside the post": (0.62, -0.16, 0.12), "free space": (0.45, 0.1, 0.2)}
V_IN = np.array([0.09, -0.045, 0.0])  # towards box1


def scene():
    """(OccupancyMap, {pose name: arm joint positions}, goals) of WORLD."""
    sim = Simulation(WORLD, node_defaults("ur_control"))
    try:
        sim.place(sim.world["robot"]["park"])
        _, _, points = sim.render()
        cam = sim.camera
        tree = OccupancyMap(OCTOMAP["resolution"])
        world = filter_cloud(
            points.reshape(-1, 3),
            cam.link_rotation @ LINK_TO_OPTICAL,
            cam.position,
            OCTOMAP["pointcloud_min_z"],
            OCTOMAP["pointcloud_max_z"],
        )
        tree.insert(world, cam.position)
        robot = sim.robot
        joints = {}
        for name, pose in POSES.items():
            sim.place(np.array(pose))
            joints[name] = robot.joint_positions()[robot.arm_columns]
        return tree, joints, sim.world["goals"]
    finally:
        sim.close()


def benchmarks():
    tree, joints, goals = scene()
    leaves = tree.leaves(VOL["min_z"], VOL["max_z"])
    columns = [
        GoalColumn(np.asarray(g["position"][:2]), g["size"] + 0.06, g["position"][2] - g["size"] / 2) for g in goals
    ]

    def rebuild():
        return Costmap3D.from_leaves(
            *leaves,
            VOL["resolution"],
            VOL["min_z"],
            VOL["max_z"],
            CA["inscribed_radius"],
            CA["inflation_radius"],
            CA["cost_scaling_factor"],
            columns,
        )

    cm3 = rebuild()
    yield (
        "ca3d: 3D cost from a new map (%d leaves -> %s voxels at 1 cm, 2 goal columns)"
        % (len(leaves[0]), "x".join(map(str, cm3.costs.shape[::-1]))),
        "<= 1 s (issue 19)",
        rebuild,
        5,
    )

    projected = tree.project(OCTOMAP["occupancy_min_z"], OCTOMAP["occupancy_max_z"])
    cm2 = Costmap2D.from_occupancy(projected.grid, projected.resolution, projected.origin)
    for g in goals:  # the goals' clear squares, as the CA node frees them before inflating
        cm2.clear_square(np.asarray(g["position"][:2]), g["size"] + 0.06)
    cm2 = cm2.inflate(CA["inscribed_radius"], CA["inflation_radius"], CA["cost_scaling_factor"])
    planar = SafeVelocitySampler(
        **{
            k: CA[k]
            for k in ("v_min", "v_max", "samples", "t_max", "t_samples", "c_scale", "u_scale", "escape_inscribed")
        }
    )
    sampler = VolumetricSampler(
        c_scale=CA["c_scale"],
        u_scale=CA["u_scale"],
        escape_inscribed=CA["escape_inscribed"],
        **{
            k: VOL[k]
            for k in ("v_min", "v_max", "samples", "t_max", "t_samples", "arm_padding", "arm_time_stride", "arm_batch")
        },
    )
    arm = ArmModel.from_urdf(
        open(robot_urdf("file://" + cmeel_share() + "/")).read(), VOL["arm_links"], VOL["tip_link"]
    )

    def law(J, twist):
        return dls_joint_velocity(J, twist, VOL["damping"], VOL["singular_threshold"])

    aware = GoalAwareAvoidance(cm2, [g["id"] for g in goals], [g["position"][:2] for g in goals], planar)
    belief = {g["id"]: (0.9 if g["id"] == "box1" else 0.1) for g in goals}
    n = len(sampler.grid) + 1
    for name, pose in POSES.items():
        q = joints[name]

        def decide(q=q, pose=pose):
            centres, M = arm.motion(q, law)
            return sampler.evaluate(cm3, pose, V_IN, ArmMotion(centres, arm.sphere_radius, M))

        e = decide()
        yield (
            "ca3d: decision %s + arm check, %s (%d arm-checked, %s)"
            % ("x".join(map(str, VOL["samples"])), name, e.arm_checked, "stop" if e.best < 0 else "moves"),
            "<= 5 ms at 60 Hz (issue 19)",
            decide,
            200,
        )

        def decide_goal_aware(q=q, pose=pose):
            centres, M = arm.motion(q, law)
            motion = ArmMotion(centres, arm.sphere_radius, M)
            thesis = sampler.evaluate(cm3, pose, V_IN, motion)
            return thesis, aware.choose(thesis, belief, sampler.candidate_space(cm3, motion, thesis))

        thesis, chosen = decide_goal_aware()
        yield (
            "ca3d: hybrid_goal's decision (the same, then eq. G.5-G.6 and the arm check again), %s (%s)"
            % (name, "re-chosen" if chosen is not thesis else "the volumetric CA's answer kept"),
            "<= 5 ms at 60 Hz (issue 19)",
            decide_goal_aware,
            200,
        )
        yield (
            "ca3d: decision %s without the arm, %s (%d candidates)" % ("x".join(map(str, VOL["samples"])), name, n),
            "reference",
            lambda pose=pose: sampler.evaluate(cm3, pose, V_IN),
            200,
        )
        yield (
            "ca: planar decision 21x21x20 on the same scene, %s" % name,
            "reference (planar, eq. 2.25-2.28)",
            lambda pose=pose: planar.evaluate(cm2, pose[:2], V_IN[:2]),
            200,
        )

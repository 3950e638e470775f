"""The CA node's volumetric mode (ca_mode: volumetric; hybrid_sa.control.volumetric, hybrid_sa.control.arm_model).

Inputs besides the planar ones: octomap/leaves (PointCloud2 x, y, z, size, occupied of the OctoMap's
leaves in its z-range, published by the octomap node; the first is kept with first_map_only),
goals (their bottom faces and grasp targets), joint_states per tick (lockstep: part of the tick's
inputs) and the URDF on robot_description (set by the simulator). The 3D cost is built with the
planar costmap, from the same clear squares, and ca/costmap is published only once both are
ready, so the first tick already has the 3D cost.

Bad input (never a crash, a zero command with a rate-limited reason): no 3D map or one without
height information, a robot description whose arm cannot be approximated (the reason is logged at
start), a joint state without the arm's joints, a goal whose grasp target lies in the inflated volume
(the map and the goals disagree: no command until new goals or a new map).
"""

import time

import numpy as np
import rospy
from sensor_msgs.msg import PointCloud2, PointField

from hybrid_sa.control.arm_model import ArmModel, ArmModelError
from hybrid_sa.control.costmap import INSCRIBED
from hybrid_sa.control.volumetric import ArmMotion, Costmap3D, GoalColumn, MapError, VolumetricSampler
from hybrid_sa.protocol.status import CAStatus as CA
from hybrid_sa.protocol.status import Status
from hybrid_sa.protocol.validation import clamp_speed
from hybrid_sa.ros.conversions import vector_to_array
from hybrid_sa.ros.log import warn_status
from hybrid_sa.ros.sensors import cloud_to_xyz
from hybrid_sa.sim.robot import dls_joint_velocity

LEAF_FIELDS = ("x", "y", "z", "size", "occupied")
SAMPLER_KEYS = ("v_min", "v_max", "samples", "t_max", "t_samples", "arm_padding", "arm_time_stride", "arm_batch")


def leaves_to_cloud(centres, sizes, occupied, stamp, frame_id):
    """OctoMap leaves -> PointCloud2 with float32 fields x, y, z, size, occupied (0/1)."""
    table = np.column_stack(
        [
            np.asarray(centres, float).reshape(-1, 3),
            np.asarray(sizes, float).reshape(-1),
            np.asarray(occupied, float).reshape(-1),
        ]
    ).astype("<f4")
    msg = PointCloud2(
        height=1,
        width=len(table),
        is_bigendian=False,
        point_step=4 * len(LEAF_FIELDS),
        row_step=4 * len(LEAF_FIELDS) * len(table),
        is_dense=True,
    )
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.fields = [
        PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1) for i, n in enumerate(LEAF_FIELDS)
    ]
    msg.data = table.tobytes()
    return msg


def cloud_to_leaves(msg):
    """PointCloud2 of leaves_to_cloud -> (centres (N, 3), sizes (N,), occupied (N,)); MapError without
    size/occupied (e.g. a plain cloud: no voxel extent) or malformed."""
    names = [f.name for f in msg.fields]
    if any(n not in names for n in LEAF_FIELDS) or msg.point_step != 4 * len(LEAF_FIELDS):
        raise MapError("octomap/leaves needs float32 fields %s, got %s" % (", ".join(LEAF_FIELDS), names))
    try:
        centres = cloud_to_xyz(msg)
    except ValueError as e:
        raise MapError(str(e)) from None
    table = np.frombuffer(msg.data, dtype="<f4", count=msg.width * msg.height * len(LEAF_FIELDS))
    table = table.reshape(-1, len(LEAF_FIELDS)).astype(float)
    return centres, table[:, 3], table[:, 4] > 0.5


class VolumetricCA:
    """3D cost, arm model and sampler of one CA node; command() is its decision per tick, on_leaves takes
    octomap/leaves (the node subscribes); its codes go to the CA's `status` (CAStatus)."""

    def __init__(self, params, on_map, robot_description, status=None):
        self.params = params
        v = params.volumetric
        self.sampler = VolumetricSampler(
            c_scale=params.c_scale,
            u_scale=params.u_scale,
            escape_inscribed=params.escape_inscribed,
            **{k: getattr(v, k) for k in SAMPLER_KEYS},
        )
        self.on_map = on_map  # the node's rebuild (with its lock), called when a new 3D map came
        self.leaves = None
        self.goals = {}  # id -> (centre xy, bottom z, targets (K, 3))
        self.costmap = None  # Costmap3D the ticks use (swapped whole)
        self.problem = None  # why no command can be given with this map and these goals
        self.problem_code = None  # its CAStatus
        self.arm, self.arm_problem = None, ("robot_description not read yet" if v.arm_check else None)
        self.robot_description = robot_description  # () -> the URDF (the simulator sets it before its first cloud)
        self.status = Status(CA) if status is None else status

    @property
    def has_map(self):
        return self.leaves is not None

    def on_leaves(self, msg):
        if self.leaves is not None and self.params.first_map_only:
            return
        try:
            leaves = cloud_to_leaves(msg)
        except MapError as e:
            warn_status(self.status, CA.REFUSED_MAP, "ca_bad_leaves", "CA volumetric: ignoring octomap/leaves (%s)", e)
            return
        self.leaves = leaves
        self.on_map()

    def load_arm(self):
        """The arm model from robot_description (the simulator sets it before its first cloud, so it is read
        with the first 3D map); a description that cannot be approximated makes every command zero."""
        v = self.params.volumetric
        try:
            self.arm = ArmModel.from_urdf(self.robot_description(), v.arm_links, v.tip_link)
            self.arm_problem = None
            rospy.loginfo(
                "CA volumetric: arm as %d spheres from robot_description (%s)",
                len(self.arm.sphere_radius),
                ", ".join(v.arm_links),
            )
        except ArmModelError as e:
            self.arm_problem = "the arm cannot be approximated from robot_description: %s" % e
            rospy.logerr("CA volumetric: %s; every command is zero [%s]", self.arm_problem, CA.ARM_MODEL_UNUSABLE.name)

    def set_goals(self, msg):
        self.goals = {
            g.id: (
                vector_to_array(g.pose.position)[:2],
                g.pose.position.z - g.size / 2.0,
                np.array([vector_to_array(t.position) for t in g.targets]).reshape(-1, 3),
            )
            for g in msg.goals
        }

    def build(self, squares):
        """The 3D cost for these clear squares (called by the node's rebuild, its lock held)."""
        p, v = self.params, self.params.volumetric
        if v.arm_check and self.arm is None:
            self.load_arm()
        columns = []
        for center, side in squares:  # each square is bound to a held goal: its nearest one's bottom
            if self.goals:
                xy, bottom, _ = min(self.goals.values(), key=lambda g: np.hypot(*(g[0] - center)))
                columns.append(GoalColumn(np.asarray(center, float), float(side), bottom))
        start = time.monotonic()
        try:
            cm = Costmap3D.from_leaves(
                *self.leaves,
                v.resolution,
                v.min_z,
                v.max_z,
                p.inscribed_radius,
                p.inflation_radius,
                p.cost_scaling_factor,
                columns,
            )
        except MapError as e:
            self.costmap, self.problem, self.problem_code = None, "3D map unusable: %s" % e, CA.NO_3D_MAP
            rospy.logerr("CA volumetric: %s [%s]", self.problem, CA.NO_3D_MAP.name)
            return
        inside = [
            gid
            for gid, (_xy, _b, targets) in self.goals.items()
            if len(targets) and np.any(cm.cost_at_xyz(*targets.T) >= INSCRIBED)
        ]
        self.problem = (
            (
                "goal(s) %s: grasp target inside the inflated volume (cost >= 253): the map and the goals "
                "disagree" % ", ".join(sorted(inside))
            )
            if inside
            else None
        )
        self.problem_code = CA.GOAL_IN_VOLUME if inside else None
        if self.problem:
            rospy.logerr("CA volumetric: %s; commands are zero [%s]", self.problem, CA.GOAL_IN_VOLUME.name)
        self.costmap = cm
        rospy.loginfo(
            "CA volumetric: 3D cost %s voxels at %.3f m with %d goal column(s) (%.2f s)",
            "x".join(map(str, cm.costs.shape[::-1])),
            cm.resolution,
            len(columns),
            time.monotonic() - start,
        )

    def joint_positions(self, joint_state):
        """The arm model's joint positions from a JointState, or None when a joint is missing or not finite."""
        if joint_state is None:
            return None
        index = {n: i for i, n in enumerate(joint_state.name)}
        if any(n not in index for n in self.arm.joint_names) or len(joint_state.position) < len(joint_state.name):
            return None
        q = np.array([joint_state.position[index[n]] for n in self.arm.joint_names])
        return q if np.all(np.isfinite(q)) else None

    def command(self, x, v_in, joint_state, zeroed, rechoose=None):
        """v_ca (3,) for this tick, or zeros with the reason given to zeroed (ZeroedCommands); rechoose: the
        goal-aware mode's choice (hybrid_goal), given this sampler's candidates and the arm check."""
        costmap = self.costmap
        problem = self.arm_problem or self.problem or (None if costmap is not None else "no 3D map yet")
        code = (
            (CA.ARM_MODEL_UNUSABLE if self.arm_problem else self.problem_code if self.problem else CA.NO_3D_MAP)
            if problem
            else None
        )
        arm = None
        if problem is None and self.arm is not None:
            q = self.joint_positions(joint_state)
            if q is None:
                problem = "no joint state with the arm's joints %s this tick" % ", ".join(self.arm.joint_names)
                code = CA.NO_JOINT_STATE
            else:
                centres, M = self.arm.motion(q, self.joint_velocity)
                arm = ArmMotion(centres, self.arm.sphere_radius, M)
        if problem:
            zeroed.zero(code, "volumetric CA cannot decide", "%s", problem)
            return np.zeros(3)
        evaluation = self.sampler.evaluate(costmap, x, v_in, arm)
        if rechoose is not None:
            evaluation = rechoose(evaluation, space=self.sampler.candidate_space(costmap, arm, evaluation))
        if evaluation.best < 0 and np.any(v_in):
            warn_status(
                self.status,
                CA.NO_SAFE_TRAJECTORY,
                "ca_no_trajectory_3d",
                "CA volumetric: no safe trajectory "
                "from (%.3f, %.3f, %.3f) (gripper cost %d, %d candidate(s) failed the arm check); stopping",
                x[0],
                x[1],
                x[2],
                costmap.cost_at_xyz(*x[:, None])[0],
                int(evaluation.arm_checked),
                how="note",
            )
        return clamp_speed(evaluation.velocity, self.params.max_speed)

    def joint_velocity(self, jacobian, twist):
        """The simulator's tracking law (damped least squares, config/ur_control.yaml's arm values in ca.yaml)."""
        v = self.params.volumetric
        return dls_joint_velocity(jacobian, twist, v.damping, v.singular_threshold)

"""UR10 with a three-finger gripper in PyBullet: Cartesian velocity of the `gripper` frame tracked
through the arm Jacobian (damped least squares), orientation held pointing down, within joint
position and speed limits and a workspace box (thesis 3.1).

The UR10 is example-robot-data's ur10_robot.urdf (BSD-3) with its meshes; the gripper is
config/robot/three_finger_gripper.urdf, inserted after tool0.
"""

import functools
import hashlib
import os
import re
import site
import sys
import tempfile

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from hybrid_sa.protocol.params import config_path
from hybrid_sa.protocol.validation import clamp_speed

ARM_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
FINGER_JOINTS = ("gripper_finger_a_joint", "gripper_finger_b_joint", "gripper_finger_c_joint")
# Gripper pointing down (tool z = -z), fingers closing along world y: the orientation of the
# elbow-up seed configuration below, held throughout.
DOWN = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
SEED = np.array([0.0, -1.0, 1.8, -2.37, -1.5708, 0.0])  # elbow up, wrist down
UR10_URDF = os.path.join("example-robot-data", "robots", "ur_description", "urdf", "ur10_robot.urdf")


def cmeel_share():
    """The share/ directory example-robot-data installs (site-packages/cmeel.prefix/share)."""
    for d in site.getsitepackages() + [site.getusersitepackages()] + sys.path:
        share = os.path.join(d, "cmeel.prefix", "share")
        if os.path.isfile(os.path.join(share, UR10_URDF)):
            return share
    raise FileNotFoundError("example-robot-data's %s not found (pip install example-robot-data)" % UR10_URDF)


@functools.lru_cache(maxsize=None)
def robot_urdf(mesh_prefix=None, visuals=True):
    """Path of the UR10 + gripper URDF (generated once into the temp dir).

    Mesh references become mesh_prefix + <path under share/>: plain paths for PyBullet (default),
    "file://" + share + "/" for rviz. visuals=False leaves the <visual> elements out: the same bodies,
    joints and collision shapes for a world nobody renders (parsing the UR10's COLLADA visual meshes is
    1.1 of the 1.2 s a load takes).
    """
    share = cmeel_share()
    prefix = share + "/" if mesh_prefix is None else mesh_prefix
    with open(os.path.join(share, UR10_URDF)) as f:
        arm = f.read().replace("package://", prefix)
    with open(config_path("robot", "three_finger_gripper.urdf")) as f:
        gripper = f.read()
    body = gripper[gripper.index("<robot") :]
    body = body[body.index(">") + 1 : body.rindex("</robot>")]
    urdf = arm[: arm.rindex("</robot>")] + body + "</robot>\n"
    if not visuals:
        urdf = re.sub(r"<visual>.*?</visual>", "", urdf, flags=re.S)
    digest = hashlib.sha1(urdf.encode()).hexdigest()[:12]
    path = os.path.join(tempfile.gettempdir(), "hybrid_sa_ur10_gripper_%s.urdf" % digest)
    if not os.path.exists(path):
        tmp = path + ".%d" % os.getpid()
        with open(tmp, "w") as f:
            f.write(urdf)
        os.replace(tmp, path)
    return path


def dls_joint_velocity(jacobian, twist, damping, threshold):
    """Damped least squares q̇ = Jᵀ(JJᵀ + λ²I)⁻¹ξ, λ² = damping²·(1 − (σ_min/threshold)²) below the threshold."""
    u, s, vt = np.linalg.svd(jacobian, full_matrices=False)
    sigma_min = s[-1]
    lam2 = damping**2 * (1.0 - (sigma_min / threshold) ** 2) if sigma_min < threshold else 0.0
    return vt.T @ ((s / (s**2 + lam2)) * (u.T @ twist))


def limit_joint_velocity(qdot, q, lower, upper, max_speed, dt):
    """q̇ scaled uniformly into the speed limits, then stopped short of the position limits."""
    scale = np.max(np.abs(qdot) / max_speed)
    if scale > 1.0:
        qdot = qdot / scale
    return np.clip(qdot, np.minimum((lower - q) / dt, 0.0), np.maximum((upper - q) / dt, 0.0))


def clip_to_workspace(v, x, lower, upper, dt):
    """Velocity with the components that would take x out of [lower, upper] within dt cut (inward motion stays free)."""
    v = np.asarray(v, dtype=float)
    return np.clip(v, np.minimum((lower - x) / dt, 0.0), np.maximum((upper - x) / dt, 0.0))


def orientation_error(rotation, desired):
    """Rotation vector (world frame) taking rotation to desired."""
    return Rotation.from_matrix(desired @ rotation.T).as_rotvec()


class Robot:
    """The UR10 + gripper body: joint state, gripper pose, velocity tracking, fingers."""

    def __init__(self, client, params, visuals=True):
        self.client = client
        self.params = params
        self.id = p.loadURDF(
            robot_urdf(visuals=visuals), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client
        )
        self.link_names = {-1: "world"}
        joints = {}
        for i in range(p.getNumJoints(self.id, physicsClientId=client)):
            info = p.getJointInfo(self.id, i, physicsClientId=client)
            joints[info[1].decode()] = info
            self.link_names[i] = info[12].decode()
        self.link_index = {name: i for i, name in self.link_names.items()}
        self.arm = [joints[n][0] for n in ARM_JOINTS]
        self.fingers = [joints[n][0] for n in FINGER_JOINTS]
        self.lower = np.array([joints[n][8] for n in ARM_JOINTS])
        self.upper = np.array([joints[n][9] for n in ARM_JOINTS])
        self.max_joint_speed = np.array([joints[n][11] for n in ARM_JOINTS]) * params.joint_speed_fraction
        self.max_force = [joints[n][10] for n in ARM_JOINTS]
        self.finger_travel = joints[FINGER_JOINTS[0]][9]
        # every non-fixed joint is a degree of freedom of calculateJacobian, in index order
        self.dofs = sorted(info[0] for info in joints.values() if info[2] != p.JOINT_FIXED)
        self.arm_columns = [self.dofs.index(j) for j in self.arm]
        self.gripper_link = self.link_index["gripper"]
        self.tool_link = self.link_index["tool0"]
        for link in self.fingers:
            p.changeDynamics(self.id, link, lateralFriction=params.finger_friction, physicsClientId=client)
        self.reference = None

    # -- state
    def joint_positions(self):
        """Positions of every degree of freedom (arm then fingers, joint index order)."""
        return np.array([s[0] for s in p.getJointStates(self.id, self.dofs, physicsClientId=self.client)])

    def joint_states(self):
        """(names, positions, velocities) of the arm and finger joints."""
        states = p.getJointStates(self.id, self.arm + self.fingers, physicsClientId=self.client)
        return (ARM_JOINTS + FINGER_JOINTS, [s[0] for s in states], [s[1] for s in states])

    def link_pose(self, link):
        """(position, quaternion xyzw) of a link's URDF frame in world."""
        s = p.getLinkState(self.id, link, computeForwardKinematics=True, physicsClientId=self.client)
        return np.array(s[4]), np.array(s[5])

    def link_poses(self, links):
        """[(position, quaternion xyzw)] of several links' URDF frames in world, one batched call."""
        states = p.getLinkStates(self.id, links, computeForwardKinematics=True, physicsClientId=self.client)
        return [(s[4], s[5]) for s in states]

    def gripper_pose(self):
        """(position, quaternion xyzw) of the `gripper` grasp frame in base_link (== world)."""
        return self.link_pose(self.gripper_link)

    # -- control
    def place(self, position, iterations=300, tolerance=1e-6):
        """Sets the arm (kinematically, no physics) to hold the gripper at position pointing down."""
        q = SEED.copy()
        for _ in range(iterations):
            self._set_arm(q)
            x, quat = self.link_pose(self.gripper_link)
            error = np.concatenate([position - x, orientation_error(_matrix(quat), DOWN)])
            if np.linalg.norm(error) < tolerance:
                break
            q = q + dls_joint_velocity(self._jacobian(), error, self.params.damping, self.params.singular_threshold)
        else:
            raise ValueError("gripper position %s is out of the arm's reach" % np.array2string(position, precision=3))
        self.reference = np.array(position, dtype=float)
        self.hold()

    def hold(self):
        """Zero joint velocities and the reference at the current gripper position."""
        self.reference = self.gripper_pose()[0]
        p.setJointMotorControlArray(
            self.id,
            self.arm,
            p.VELOCITY_CONTROL,
            targetVelocities=[0.0] * 6,
            forces=self.max_force,
            physicsClientId=self.client,
        )

    def track(self, v, dt, workspace=None, max_speed=None):
        """Commands the arm joints so the gripper moves at v (m/s, base_link) for the next dt, pointing down.

        A Cartesian reference integrates the command (within the workspace box) and the gripper is
        pulled onto it, so drift does not accumulate. When the gripper is blocked (an obstacle) the
        reference stops max_reference_error ahead of it and only that bounded pull remains. With
        max_speed, the Cartesian velocity the joints are asked for (command + pull) is clamped below it
        (validation.clamp_speed): the pull alone reached 0.65 m/s at a 0.5 m/s command limit.
        """
        x, quat = self.gripper_pose()
        if workspace is not None:
            v = clip_to_workspace(v, self.reference, workspace[0], workspace[1], dt)
        max_lag = self.params.max_reference_error
        ahead = self.reference + v * dt
        free = np.linalg.norm(ahead - x) <= max(max_lag, np.linalg.norm(self.reference - x))
        if free:
            self.reference = ahead
        lag = self.reference - x
        if np.linalg.norm(lag) > max_lag:  # pushed away: return at the bounded pull's speed
            lag *= max_lag / np.linalg.norm(lag)
        feedforward = v if free else np.zeros(3)
        linear = feedforward + self.params.position_gain * lag
        if max_speed is not None:
            linear = clamp_speed(linear, max_speed)
        twist = np.concatenate([linear, self.params.orientation_gain * orientation_error(_matrix(quat), DOWN)])
        q = self.joint_positions()[self.arm_columns]
        qdot = dls_joint_velocity(self._jacobian(), twist, self.params.damping, self.params.singular_threshold)
        qdot = limit_joint_velocity(qdot, q, self.lower, self.upper, self.max_joint_speed, dt)
        p.setJointMotorControlArray(
            self.id,
            self.arm,
            p.VELOCITY_CONTROL,
            targetVelocities=qdot,
            forces=self.max_force,
            physicsClientId=self.client,
        )
        return v

    def set_fingers(self, closed, reset=False):
        """Fingers to fully closed (they stop on what they grasp) or open; reset=True sets them kinematically."""
        target = self.finger_travel if closed else 0.0
        if reset:
            for j in self.fingers:
                p.resetJointState(self.id, j, target, 0.0, physicsClientId=self.client)
        force = self.params.finger_force
        # finger a faces b and c together: twice their force keeps the grasp centred
        for j, f in zip(self.fingers, (2.0 * force, force, force)):
            p.setJointMotorControl2(
                self.id,
                j,
                p.POSITION_CONTROL,
                targetPosition=target,
                force=f,
                maxVelocity=self.params.finger_speed,
                physicsClientId=self.client,
            )

    def _set_arm(self, q):
        for j, qi in zip(self.arm, q):
            p.resetJointState(self.id, j, qi, 0.0, physicsClientId=self.client)

    def _jacobian(self):
        """6 x 6 geometric Jacobian of the gripper frame (world linear; angular) over the arm joints."""
        q = list(self.joint_positions())
        zeros = [0.0] * len(q)
        lin, ang = p.calculateJacobian(
            self.id, self.gripper_link, [0.0, 0.0, 0.0], q, zeros, zeros, physicsClientId=self.client
        )
        return np.vstack([np.asarray(lin)[:, self.arm_columns], np.asarray(ang)[:, self.arm_columns]])


def _matrix(quat):
    return np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)

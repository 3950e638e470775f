"""The arm's spheres and kinematics from the URDF (hybrid_sa.control.arm_model) against PyBullet on the same URDF,
and descriptions that cannot be approximated."""

import os
import xml.etree.ElementTree as ET

import numpy as np
import pybullet as p
import pytest

from hybrid_sa.control.arm_model import (
    ArmModel,
    ArmModelError,
    bounding_spheres,
    geometry_points,
    read_stl,
    resolve_file_uri,
)
from hybrid_sa.protocol.params import node_defaults
from hybrid_sa.sim.robot import ARM_JOINTS, Robot, cmeel_share, dls_joint_velocity, robot_urdf

CA = node_defaults("ca").volumetric
SIM = node_defaults("ur_control").arm


@pytest.fixture(scope="module")
def setup():
    model = ArmModel.from_urdf(open(robot_urdf("file://" + cmeel_share() + "/")).read(), CA.arm_links, CA.tip_link)
    client = p.connect(p.DIRECT)
    robot = Robot(client, SIM)
    yield model, robot, client
    p.disconnect(client)


def law(J, twist):
    return dls_joint_velocity(J, twist, CA.damping, CA.singular_threshold)


def test_spheres_bound_the_collision_geometry():
    rng = np.random.default_rng(1)
    points = rng.normal(size=(500, 3)) * [0.3, 0.05, 0.04]
    centres, radii = bounding_spheres(points)
    assert len(radii) > 2  # an elongated link gets several spheres
    d = np.linalg.norm(points[:, None] - centres[None], axis=2) - radii[None]
    assert np.all(d.min(axis=1) <= 1e-12)


def test_stl_vertices_and_cylinder_points():
    share = cmeel_share()
    v = read_stl(os.path.join(share, "example-robot-data/robots/ur_description/meshes/ur10/collision/forearm.stl"))
    assert v.shape[1] == 3 and len(v) > 100 and np.ptp(v[:, 2]) > 0.5  # the forearm is ~0.57 m long
    cyl = geometry_points(
        ET.fromstring('<geometry><cylinder radius="0.045" length="0.06"/></geometry>'), resolve_file_uri, "palm"
    )
    centres, radii = bounding_spheres(cyl)
    angles = np.linspace(0, 2 * np.pi, 200)
    rim = np.column_stack([0.045 * np.cos(angles), 0.045 * np.sin(angles), np.full(200, 0.03)])
    assert np.all((np.linalg.norm(rim[:, None] - centres[None], axis=2) - radii).min(axis=1) <= 1e-9)


def test_kinematics_match_pybullet(setup):
    model, robot, client = setup
    assert model.joint_names == list(ARM_JOINTS)
    links = {name: i for i, name in robot.link_names.items()}
    for gripper in ([0.5, 0.1, 0.12], [0.8, -0.3, 0.3], [0.95, 0.25, 0.12]):
        robot.place(np.array(gripper))
        q = robot.joint_positions()[robot.arm_columns]
        centres, tip = model.spheres(q)
        assert np.allclose(tip, robot.gripper_pose()[0], atol=1e-6)
        R, t, axes = model.frames(q)
        for name in CA.arm_links:
            i = [j[0] for j in model.joints].index(_joint_of(name, robot))
            assert np.allclose(t[i], robot.link_pose(links[name])[0], atol=1e-6)
        assert np.allclose(model.tip_jacobian(R, t, axes), robot._jacobian(), atol=1e-6)


def _joint_of(link, robot):
    """Name of the joint whose child is link (from PyBullet's joint table)."""
    for i in range(p.getNumJoints(robot.id, physicsClientId=robot.client)):
        info = p.getJointInfo(robot.id, i, physicsClientId=robot.client)
        if info[12].decode() == link:
            return info[1].decode()
    raise KeyError(link)


def test_first_order_motion_matches_the_simulated_arm(setup):
    """Spheres predicted by c + t·M·v against PyBullet's arm tracking v for 0.5 s (kinematically integrated)."""
    model, robot, client = setup
    robot.place(np.array([0.6, -0.1, 0.12]))
    q = robot.joint_positions()[robot.arm_columns]
    centres, M = model.motion(q, law)
    v = np.array([0.1, -0.05, 0.05])
    dt, steps = 0.01, 50
    for _ in range(steps):  # the same law the simulator tracks with, integrated in small steps
        q = q + dt * law(robot._jacobian(), np.concatenate([v, np.zeros(3)]))
        robot._set_arm(q)
    moved, _ = model.spheres(q)
    predicted = centres + steps * dt * np.einsum("sij,j->si", M, v)
    assert np.linalg.norm(moved - predicted, axis=1).max() < 0.01  # < 1 cm over 5 cm of gripper motion
    assert np.linalg.norm(moved - centres, axis=1).max() > 0.04  # and the spheres did move


@pytest.mark.parametrize(
    "urdf, message",
    [
        ("not xml", "not XML"),
        ('<robot name="r"><link name="a"/></robot>', "not in the robot description"),
        (
            '<robot name="r"><link name="base"/><link name="gripper"/><link name="arm"/>'
            '<joint name="j" type="revolute"><parent link="base"/><child link="arm"/></joint>'
            '<joint name="k" type="fixed"><parent link="arm"/><child link="gripper"/></joint></robot>',
            "no collision geometry",
        ),
        (
            '<robot name="r"><link name="base"/><link name="gripper"/><link name="arm"><collision><geometry>'
            '<mesh filename="package://x/arm.stl"/></geometry></collision></link>'
            '<joint name="j" type="revolute"><parent link="base"/><child link="arm"/></joint>'
            '<joint name="k" type="fixed"><parent link="arm"/><child link="gripper"/></joint></robot>',
            "not found",
        ),
        (
            '<robot name="r"><link name="base"/><link name="gripper"/><link name="arm"><collision><geometry>'
            '<box size="0.1 0.1 0.1"/></geometry></collision></link>'
            '<joint name="j" type="floating"><parent link="base"/><child link="arm"/></joint>'
            '<joint name="k" type="fixed"><parent link="arm"/><child link="gripper"/></joint></robot>',
            "cannot be approximated",
        ),
        (
            '<robot name="r"><link name="base"/><link name="gripper"/><link name="arm"><collision><geometry>'
            '<box size="0.1 nan 0.1"/></geometry></collision></link>'
            '<joint name="j" type="revolute"><parent link="base"/><child link="arm"/></joint>'
            '<joint name="k" type="fixed"><parent link="arm"/><child link="gripper"/></joint></robot>',
            "finite",
        ),
    ],
)
def test_descriptions_that_cannot_be_approximated(urdf, message):
    with pytest.raises(ArmModelError, match=message):
        ArmModel.from_urdf(urdf, ["arm"], "gripper")

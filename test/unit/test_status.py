"""Status codes (hybrid_sa.protocol.status, issue 32): every node's enum is small, 0 OK, each code with a
meaning and listed in docs/architecture.md; a Status settles a decision on its outcome, else its last note,
else OK, and records a change only for a new code or subject; the stages set the codes of their zeroes and
refusals without ROS (no master, no publisher); the log lines end with the code's name."""

import math
import os
import re
import types

import numpy as np
import pytest
import rospy
from geometry_msgs.msg import Point
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import CameraInfo, Image, PointField

from hybrid_sa.msg import BlendWeights, ClearRegion, Goal, GoalArray, NodeStatus
from hybrid_sa.protocol.params import node_defaults, package_dir
from hybrid_sa.protocol.status import (
    STATUS_CODES,
    BlendStatus,
    CAStatus,
    GoalDetectorStatus,
    OctomapStatus,
    SCStatus,
    SimInputStatus,
    Status,
    URControlStatus,
)
from hybrid_sa.ros import log
from hybrid_sa.ros.blend import BlendStage
from hybrid_sa.ros.ca import CollisionAvoidanceStage
from hybrid_sa.ros.conversions import array_to_twist, make_pose, make_pose_stamped
from hybrid_sa.ros.goal_detector import GoalDetectorStage
from hybrid_sa.ros.octomap import OctomapStage
from hybrid_sa.ros.sc import SharedControlStage
from hybrid_sa.ros.sensors import xyz_to_cloud
from hybrid_sa.ros.sim_input import SimInputStage
from hybrid_sa.ros.status import status_message
from hybrid_sa.ros.ur_control import SimulatorStage

T = rospy.Time.from_sec


# --- the enums ------------------------------------------------------------------------------------


@pytest.mark.parametrize("node", sorted(STATUS_CODES))
def test_each_nodes_codes_are_small_ints_from_ok_0_each_with_a_meaning(node):
    codes = STATUS_CODES[node]
    assert codes.OK == 0 and list(codes)[0] is codes.OK
    assert [int(c) for c in codes] == list(range(len(codes)))  # 0, 1, 2, ...: int8 with room to spare
    for code in codes:
        assert code.meaning and "\n" not in code.meaning, code
        assert re.fullmatch(r"[A-Z][A-Z0-9_]*", code.name)


def test_the_docs_table_lists_every_code_with_its_value_name_meaning_and_node():
    with open(os.path.join(package_dir(), "docs", "architecture.md")) as f:
        doc = f.read()
    section = doc[doc.index("## Status codes") :]
    section = section[: section.index("\n## ", 1)] if "\n## " in section[1:] else section
    rows = set(re.findall(r"^\| *`?([a-z_]+)`? *\| *(\d+) *\| *`([A-Z0-9_]+)` *\| *(.+?) *\|$", section, re.M))
    expected = {
        (node, str(int(code)), code.name, code.meaning) for node, codes in STATUS_CODES.items() for code in codes
    }
    assert expected - rows == set(), "codes missing from docs/architecture.md's table (or a meaning differs)"
    assert rows - expected == set(), "rows of docs/architecture.md's table that are no code"


def test_a_status_message_names_its_code():
    status = Status(CAStatus)
    status.set(CAStatus.STALE_MAP, "map %.1f s old", 0.6, stamp=T(2.0))
    msg = status_message("ca", status.take()[0])
    assert isinstance(msg, NodeStatus)
    assert (msg.node, msg.code, msg.name, msg.detail, msg.header.stamp) == (
        "ca",
        5,
        "STALE_MAP",
        "map 0.6 s old",
        T(2.0),
    )


# --- Status ----------------------------------------------------------------------------------------


def test_a_decision_settles_on_its_first_outcome_else_its_last_note_else_ok():
    status = Status(CAStatus)
    status.note(CAStatus.BELIEF_LATE, "late")
    status.note(CAStatus.NO_SAFE_TRAJECTORY, "stopped")
    status.settle(T(1))
    assert status.code is CAStatus.NO_SAFE_TRAJECTORY and status.stamp == T(1)
    status.note(CAStatus.BELIEF_LATE, "late")
    status.outcome(CAStatus.NO_MAP, "no map")
    status.outcome(CAStatus.STALE_MAP, "stale")
    status.settle(T(2))
    assert status.code is CAStatus.NO_MAP
    status.settle(T(3))  # nothing noted: OK
    assert (status.code, status.detail) == (CAStatus.OK, "")
    assert [(c.code, c.stamp) for c in status.take()] == [
        (CAStatus.NO_SAFE_TRAJECTORY, T(1)),
        (CAStatus.NO_MAP, T(2)),
        (CAStatus.OK, T(3)),
    ]
    assert status.take() == []


def test_a_change_is_a_new_code_or_subject_not_new_values_and_is_formatted_then_only():
    status = Status(BlendStatus)
    calls = []
    status.on_change = lambda: calls.append(status.code)
    for k in range(5):  # the same cause every tick, with its tick's values
        status.outcome(BlendStatus.INPUT_REJECTED, "rejected %s (%d)", "sc/cmd_vel", k, subject="sc")
        status.settle(T(k))
    status.outcome(BlendStatus.INPUT_REJECTED, "rejected %s (%d)", "user/cmd_vel", 9, subject="user")
    status.settle(T(9))
    changes = status.take()
    assert [(c.detail, c.stamp) for c in changes] == [
        ("rejected sc/cmd_vel (0)", T(0)),
        ("rejected user/cmd_vel (9)", T(9)),
    ]
    assert calls == [BlendStatus.INPUT_REJECTED] * 2
    status.settle(T(10))
    status.settle(T(11))
    assert [c.code for c in status.take()] == [BlendStatus.OK]
    lazy = Status(SCStatus)
    lazy.set(SCStatus.NO_GOALS, "%d%s", 1, "x")
    lazy.set(SCStatus.NO_GOALS, "%d%s", object(), "x")  # same code and subject: not formatted (it would fail)
    assert lazy.detail == "1x"


def test_an_event_takes_its_code_at_once_and_a_clock_stamps_it():
    status = Status(SCStatus)
    status.clock = lambda: T(7)
    status.set(SCStatus.REFUSED_PICK, "sc: user/pick ignored")
    assert (status.code, status.stamp) == (SCStatus.REFUSED_PICK, T(7))
    status.set(SCStatus.REFUSED_PICK, "sc: user/pick ignored", stamp=T(8))  # holds: no change
    assert len(status.take()) == 1


def test_only_the_newest_changes_are_kept_when_nobody_takes_them():
    status = Status(URControlStatus, kept=4)
    for k in range(20):
        status.outcome(URControlStatus.COMMAND_TIMEOUT, "tick")
        status.settle(T(2 * k))
        status.settle(T(2 * k + 1))
    assert len(status.changes) == 4


# --- the stages ------------------------------------------------------------------------------------


def occupancy(stamp=1.0, frame="world"):
    msg = OccupancyGrid()
    msg.header.stamp, msg.header.frame_id = T(stamp), frame
    msg.info.resolution, msg.info.width, msg.info.height = 0.01, 100, 100
    msg.info.origin.orientation.w = 1.0
    msg.data = [0] * 10000
    return msg


def ca_tick(stage, t, x=(0.5, 0.5, 0.2), v=(0.1, 0.0, 0.0), frame="world"):
    pose = make_pose_stamped(x, (0, 0, 0, 1), T(t), frame)
    cmd = None if v is None else array_to_twist(np.array(v, float), T(t), frame)
    return stage.command(pose, cmd, T(t))


def test_the_ca_stage_sets_the_code_of_each_tick_and_refusal():
    ca = CollisionAvoidanceStage(
        node_defaults("ca", wait_for_goals=False, first_map_only=False, max_map_age=0.5, map_latency=0.0),
        True,
        lambda _msg: None,
    )
    ca_tick(ca, 0.9)
    assert ca.status.code is CAStatus.NO_MAP and "waiting for the map" in ca.status.detail
    ca.on_map(occupancy(1.0))
    ca_tick(ca, 1.1)
    assert ca.status.code is CAStatus.OK
    ca_tick(ca, 1.2, v=(math.nan, 0.0, 0.0))
    assert ca.status.code is CAStatus.INPUT_REJECTED
    ca_tick(ca, 1.25, v=None)
    assert ca.status.code is CAStatus.NO_INPUT
    ca_tick(ca, 1.3, frame="tool0")
    assert ca.status.code is CAStatus.TICK_REJECTED
    ca_tick(ca, 1.7)
    assert (ca.status.code, ca.status.stamp) == (CAStatus.STALE_MAP, T(1.7))
    ca.on_map(occupancy(1.6, frame="map"))
    assert ca.status.code is CAStatus.REFUSED_MAP
    ca.on_map(occupancy(1.8))
    ca.on_map(occupancy(1.75))  # captured before the newest one
    assert ca.status.code is CAStatus.MAP_OUT_OF_ORDER
    goals = GoalArray(goals=[Goal(id="box0", pose=make_pose((0.9, 0.3, 0.03), (0, 0, 0, 1)), size=5.0)])
    goals.header.frame_id = "world"
    ca.on_goals(goals)  # larger than max_goal_size
    assert ca.status.code is CAStatus.REFUSED_GOALS
    ca.on_clear(ClearRegion(center=Point(0.2, 0.2, 0.0), side=0.1), "/rogue")  # around no goal
    assert ca.status.code is CAStatus.REFUSED_CLEAR and "/rogue" in ca.status.detail
    assert [c.code.name for c in ca.status.take()] == [
        "NO_MAP",
        "OK",
        "INPUT_REJECTED",
        "NO_INPUT",
        "TICK_REJECTED",
        "STALE_MAP",
        "REFUSED_MAP",
        "MAP_OUT_OF_ORDER",
        "REFUSED_GOALS",
        "REFUSED_CLEAR",
    ]


def test_the_ca_stage_names_anew_what_its_map_still_waits_for():
    ca = CollisionAvoidanceStage(node_defaults("ca", wait_for_goals=True), True, lambda _msg: None)
    ca_tick(ca, 0.9)
    ca.on_map(occupancy(1.0))
    ca_tick(ca, 1.1)
    ca_tick(ca, 1.2)  # the same wait: no new status
    assert [(c.code.name, c.detail.split("waiting for ")[1].split(";")[0]) for c in ca.status.take()] == [
        ("NO_MAP", "the map"),
        ("NO_MAP", "the goals"),
    ]


def test_the_ca_stage_notes_no_safe_trajectory_without_zeroing_z():
    ca = CollisionAvoidanceStage(node_defaults("ca", wait_for_goals=False), True, lambda _msg: None)
    grid = occupancy()
    data = np.zeros((100, 100), np.int8)
    data[40:60, 40:60] = 100  # the gripper inside an obstacle: no safe trajectory
    grid.data = data.ravel().tolist()
    ca.on_map(grid)
    v = ca_tick(ca, 2.0, x=(0.5, 0.5, 0.2), v=(0.1, 0.0, 0.02))
    assert ca.status.code is CAStatus.NO_SAFE_TRAJECTORY
    assert np.all(v[:2] == 0.0)


def blend_inputs(stamp, sc=(0.1, 0, 0), ca=(0.1, 0, 0), user=(0.1, 0, 0), sc_frame="base_link"):
    return [
        array_to_twist(np.array(sc, float), stamp, sc_frame),
        array_to_twist(np.array(ca, float), stamp),
        array_to_twist(np.array(user, float), stamp),
    ]


def test_the_blend_stage_sets_the_code_of_each_tick_and_names_the_input():
    blend = BlendStage(node_defaults("blend"), True)
    codes = []

    def tick(t, **inputs):
        stamp = T(t)
        blend.watchdog.on_pose_tick(stamp)
        for topic, msg in zip(("sc/cmd_vel", "ca/cmd_vel", "user/cmd_vel"), blend_inputs(stamp, **inputs)):
            blend.on_input(topic, msg.header.stamp)
        blend.tick(stamp, *blend_inputs(stamp, **inputs))
        codes.append((blend.status.code.name, blend.status.detail.split(" (")[0]))

    tick(1.0)
    tick(1.1, user=(math.nan, 0, 0))
    tick(1.2, sc=(0, math.inf, 0))
    tick(1.3, sc_frame="tool0")
    tick(1.4)
    assert codes == [
        ("OK", ""),
        ("INPUT_REJECTED", "rejected user/cmd_vel"),
        ("INPUT_REJECTED", "rejected sc/cmd_vel"),
        ("INPUT_FRAME_REJECTED", "rejected the frame of sc/cmd_vel"),
        ("OK", ""),
    ]
    blend.tick(T(1.5), None, None, None)  # TickInputs without a fresh v_ca
    assert blend.status.code is BlendStatus.NO_CA_COMMAND


def test_the_blend_watchdogs_zeros_are_paused_late_then_dead():
    blend = BlendStage(node_defaults("blend"), True)
    now = [0.0]
    blend.watchdog.clock = lambda: now[0]
    blend.watchdog.on_pose_tick(T(1.0))  # no v_in: the user paused
    now[0] = 1.0
    blend.expired()
    assert (blend.status.code, blend.status.stamp) == (BlendStatus.USER_PAUSED, T(1.0))
    blend.watchdog.on_pose_tick(T(2.0))  # v_in, no v_sc: late, then dead
    blend.on_input("user/cmd_vel", T(2.0))
    blend.on_input("ca/cmd_vel", T(2.0))
    now[0] = 2.0
    blend.expired()
    assert blend.status.code is BlendStatus.INPUT_LATE and "sc/cmd_vel" in blend.status.detail
    blend.watchdog.on_pose_tick(T(3.0))
    blend.on_input("user/cmd_vel", T(3.0))
    blend.on_input("ca/cmd_vel", T(3.0))
    now[0] = 3.0
    blend.expired()
    assert blend.status.code is BlendStatus.INPUT_DEAD


def sc_tick(stage, t, x=(0.5, 0.0, 0.2), u=(0.05, -0.05, 0.0), pose_frame="base_link", cmd_frame="base_link"):
    pose = make_pose_stamped(x, (1, 0, 0, 0), T(t), pose_frame)
    cmd = None if u is None else array_to_twist(np.array(u, float), T(t), cmd_frame)
    stage.tick(T(t), pose, cmd, False)
    return stage.status.code


def sc_goals(*goals):
    msg = GoalArray(
        goals=[
            Goal(
                id=gid,
                pose=make_pose(xyz, (0, 0, 0, 1)),
                size=0.06,
                targets=[make_pose(np.add(xyz, (0, 0, 0.08)), (1, 0, 0, 0))] if targets else [],
            )
            for gid, xyz, targets in goals
        ]
    )
    msg.header.frame_id = "world"
    return msg


def test_the_sc_stage_sets_the_code_of_each_tick_and_refusal():
    sc = SharedControlStage(node_defaults("sc", user_pick_enabled=True), False)
    assert sc_tick(sc, 1.0) is SCStatus.NO_GOALS
    assert sc.set_goals(sc_goals(("box0", (0.9, 0.25, 0.03), True), ("box1", (0.9, -0.25, 0.03), True))) is not None
    assert sc_tick(sc, 1.1) is SCStatus.OK
    assert sc_tick(sc, 1.2, u=(math.nan, 0, 0)) is SCStatus.INPUT_REJECTED
    assert sc_tick(sc, 1.3, u=None) is SCStatus.NO_INPUT
    assert sc_tick(sc, 1.4, cmd_frame="tool0") is SCStatus.INPUT_FRAME_REJECTED
    assert sc_tick(sc, 1.5, x=(math.inf, 0, 0.2)) is SCStatus.POSE_REJECTED
    weights = BlendWeights(w_sc=2.0)
    weights.header.stamp = T(1.5)
    sc.weights.add(T(1.5), weights)
    assert sc_tick(sc, 1.6) is SCStatus.REFUSED_WEIGHTS
    sc.set_goals(sc_goals(("box0", (0.9, 0.25, 0.03), True), ("empty", (0.9, -0.25, 0.03), False)))
    assert sc.status.code is SCStatus.REFUSED_GOALS and "'empty' has no targets" in sc.status.detail
    assert sc_tick(sc, 1.7) is SCStatus.OK


def test_the_ur_control_stage_rejects_a_command_with_its_code():
    stage = types.SimpleNamespace(params=node_defaults("ur_control"), status=Status(URControlStatus))
    stage.zeroed = log.ZeroedCommands("ur_control", stage.status)
    for frame, v in (("base_link", (math.nan, 0, 0)), ("tool0", (0.1, 0, 0)), ("base_link", (5.0, 0, 0))):
        assert np.all(SimulatorStage.velocity(stage, array_to_twist(np.array(v), T(1), frame)) == 0)
        stage.status.settle(T(1))
        assert stage.status.code is URControlStatus.COMMAND_REJECTED
    SimulatorStage.velocity(stage, array_to_twist(np.array((0.1, 0, 0)), T(2), "base_link"))
    stage.status.settle(T(2))
    assert stage.status.code is URControlStatus.OK


def test_the_octomap_stage_settles_each_cloud_on_why_it_was_dropped():
    octomap = OctomapStage(node_defaults("octomap", publish_markers=False))
    malformed = xyz_to_cloud(np.zeros((10, 3)), T(1), "camera")
    malformed.fields = [PointField(name="x", offset=0, datatype=PointField.FLOAT32, count=1)]
    assert octomap.process(malformed, np.eye(3), np.zeros(3)) is None
    assert (octomap.status.code, octomap.status.stamp) == (OctomapStatus.MALFORMED_CLOUD, T(1))
    assert octomap.process(xyz_to_cloud(np.full((10, 3), np.nan), T(2), "camera"), np.eye(3), np.zeros(3)) is None
    assert octomap.status.code is OctomapStatus.EMPTY_CLOUD


def test_the_goal_detector_stage_names_missing_goals_and_ok_once_decided():
    params = node_defaults("goal_detector", average_frames=1)
    detector = GoalDetectorStage(params)
    image = Image(width=4, height=4, encoding="mono8", step=4, data=bytes(16))
    info = CameraInfo(width=4, height=4, K=[100.0, 0, 2, 0, 100.0, 2, 0, 0, 1])
    detector.add_frame(detector.read_frame(image, info, None), np.eye(3), np.zeros(3))  # no tag in it
    assert detector.finish(T(1)) is None
    assert detector.status.code is GoalDetectorStatus.GOALS_MISSING and "box0" in detector.status.detail
    detector.add_frame(detector.read_frame(image, info, None), np.eye(3), np.zeros(3))
    assert detector.status.code is GoalDetectorStatus.OK


def test_the_simulated_user_zeroes_a_bad_pose_with_its_code():
    user = SimInputStage(node_defaults("sim_input"))
    user.tick(T(1), make_pose_stamped((math.nan, 0, 0.2), (1, 0, 0, 0), T(1), "base_link"))
    assert user.status.code is SimInputStatus.BAD_POSE
    user.tick(T(2), make_pose_stamped((0.5, 0, 0.2), (1, 0, 0, 0), T(2), "tool0"))
    assert user.status.code is SimInputStatus.POSE_REJECTED
    user.tick(T(3), make_pose_stamped((0.5, 0, 0.2), (1, 0, 0, 0), T(3), "base_link"))
    assert user.status.code is SimInputStatus.OK


# --- the log lines ---------------------------------------------------------------------------------


def test_the_log_lines_end_with_the_codes_name(monkeypatch):
    lines = []
    monkeypatch.setattr(log, "_last_logged", {})
    monkeypatch.setattr(rospy, "logwarn", lambda msg, *args: lines.append(msg % args))
    monkeypatch.setattr(rospy, "logerr", lambda msg, *args: lines.append(msg % args))
    status = Status(CAStatus)
    zeroed = log.ZeroedCommands("CA", status)
    zeroed.zero(CAStatus.STALE_MAP, "stale map", "map %.1f s old", 0.6)
    status.settle(T(1))
    log.warn_status(status, CAStatus.REFUSED_GOALS, "test_key", "CA: ignoring goals (%s)", "frame 'map'")
    assert lines == [
        "CA: stale map (map 0.6 s old); commanding zero (1 so far) [STALE_MAP]",
        "CA: ignoring goals (frame 'map') [REFUSED_GOALS]",
    ]
    assert (status.code, status.detail) == (CAStatus.REFUSED_GOALS, "CA: ignoring goals (frame 'map')")
    assert zeroed.counts == {"stale map": 1}

"""Trial metrics (ROS-free): success / time-out / user's pick, direction changes, collision episodes, series join."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hybrid_sa.inputs.imu_recording import read_recording
from hybrid_sa.inputs.myo_control import MyoController
from hybrid_sa.protocol.params import config_path, load_defaults, node_defaults
from hybrid_sa.protocol.trial import (
    SeriesRecorder,
    TrialMonitor,
    TrialRecord,
    collision_bodies,
    contact_episodes,
    direction_changes,
    link_group,
    read_series_csv,
    trial_specs,
    unused_stem,
    world_goal,
    write_series_csv,
)
from hybrid_sa.protocol.world import goal_target, load_world

DT = 1.0 / 60.0


def test_success_at_the_first_tick_within_the_radius_timed_from_the_first_tick():
    mon = TrialMonitor(target=[1.0, 0.0, 0.1], success_radius=0.02, time_limit=20.0)
    t0 = 3.0  # sim time need not start at 0
    out = None
    for k in range(200):
        x = 0.5 + 0.01 * k  # 0.6 m/s along x
        out = mon.update(t0 + k * DT, [x, 0.0, 0.1])
        if out:
            break
    assert out.success and out.reason == "success"
    assert k == 49  # x = 0.99, the first within 2 cm
    assert out.time_s == pytest.approx(49 * DT)
    assert out.final_distance_m == pytest.approx(0.01)
    assert mon.update(t0 + 50 * DT, [1.0, 0.0, 0.1]) is None  # ended: reported once


def test_timeout_at_the_limit_after_exactly_1200_ticks_at_60_hz():
    mon = TrialMonitor(target=[1.0, 0.0, 0.1], success_radius=0.02, time_limit=20.0)
    ends = [k for k in range(1300) if mon.update(round(k * DT * 1e9) / 1e9, [0.5, 0.0, 0.1])]
    assert ends == [1200]
    assert not mon.outcome.success and mon.outcome.reason == "timeout"
    assert mon.outcome.time_s == 20.0
    assert mon.outcome.final_distance_m == pytest.approx(0.5)


def test_success_needs_the_3d_distance_not_only_the_plane():
    # right above the target in xy but 5 cm too high: not a success (thesis 3.5, direct in sim3)
    mon = TrialMonitor(target=[1.0, 0.0, 0.1], success_radius=0.02, time_limit=1.0)
    assert all(mon.update(k * DT, [1.0, 0.0, 0.15]) is None for k in range(59))
    assert mon.update(1.0, [1.0, 0.0, 0.15]).reason == "timeout"


def test_target_of_a_world_goal_uses_the_pick_offset():
    world = load_world("sim1_central")
    box0 = next(g for g in world["goals"] if g["id"] == "box0")
    np.testing.assert_allclose(goal_target(box0, 0.05), box0["position"] + [0, 0, box0["size"] / 2 + 0.05])


def test_direction_changes_on_hand_made_series():
    x, y, z = np.eye(3) * 0.1
    diag = (x + y) / np.sqrt(2)
    zero = np.zeros(3)
    assert direction_changes([x] * 10) == 0
    assert direction_changes([x, x, y, y, x]) == 2
    assert direction_changes([x, zero, zero, x, zero, x]) == 0  # stop-and-go, same direction
    assert direction_changes([x, zero, y]) == 1  # a change across a stop
    assert direction_changes([x, diag, y]) == 2  # MYO: 45 deg steps count
    assert direction_changes([x, -x, x]) == 2
    assert direction_changes([x, z]) == 1  # z counts too (MYO)
    assert direction_changes([]) == 0 and direction_changes([zero, zero]) == 0
    assert direction_changes([x, [np.nan, 0, 0], x]) == 0  # NaN samples are skipped


def test_gradual_reaim_is_not_a_direction_change_but_a_jump_is():
    angles = np.radians(np.arange(0, 90, 1.0))  # turning 89 deg in 1 deg steps
    smooth = np.stack([np.cos(angles), np.sin(angles), 0 * angles], axis=1)
    assert direction_changes(smooth) == 0
    assert direction_changes(smooth, min_angle=np.radians(0.5)) == len(angles) - 1
    assert direction_changes(smooth[::40]) == 2  # 40 deg jumps


def test_contact_episodes_per_pair_with_gap():
    t = [
        0.00,
        0.02,
        0.03,
        0.05,  # gripper/prism0: one episode (continuous)
        0.50,
        0.52,  # again after a gap: a second episode
        0.02,
        0.04,  # arm/prism0 at the same time: a distinct pair
        0.60,
    ]  # gripper/box0
    pairs = [("gripper", "prism0")] * 6 + [("arm", "prism0")] * 2 + [("gripper", "box0")]
    starts = contact_episodes(t, pairs, gap=0.1)
    assert list(starts) == [0, 4, 6, 8]
    assert len(contact_episodes(t, pairs, gap=1.0)) == 3  # the gap merges the two gripper episodes


def test_contact_episodes_do_not_depend_on_message_order():
    t = np.array([0.3, 0.0, 0.1, 0.2, 0.9])
    pairs = [("arm", "p")] * 5
    starts = contact_episodes(t, pairs, gap=0.15)
    assert sorted(t[starts]) == [0.0, 0.9]
    assert len(contact_episodes([], [], gap=0.1)) == 0


def test_link_groups_and_counted_bodies():
    assert link_group("gripper_finger_1_link_2") == "gripper"
    assert link_group("wrist_3_link") == "arm"
    assert link_group("forearm_link") == "arm"
    world = load_world("sim1_central")
    bodies = collision_bodies(world)
    assert {"box0", "box1", "prism0"} <= bodies and "table" not in bodies


def test_series_recorder_joins_channels_per_tick_and_marks_missing():
    rec = SeriesRecorder()
    ticks = np.arange(5) * DT
    for t in ticks:
        rec.add("pose", t, [t, 0, 0], ("x", "y", "z"))
    rec.add("v_in", ticks[1], [0.1, 0, 0], ("vin_x", "vin_y", "vin_z"))
    rec.add("v_in", ticks[3], [0.2, 0, 0], ("vin_x", "vin_y", "vin_z"))
    table = rec.table(ticks, max_age=0.02)
    np.testing.assert_allclose(table["x"], ticks)
    np.testing.assert_array_equal(np.isnan(table["vin_x"]), [True, False, False, False, False])
    np.testing.assert_allclose(table["vin_x"][1:], [0.1, 0.1, 0.2, 0.2])
    stale = rec.table([1.0], max_age=0.5)
    assert np.isnan(stale["vin_x"][0])
    with pytest.raises(ValueError):
        rec.add("v_in", 0.0, [0, 0], ("a", "b"))


def test_series_csv_round_trip(tmp_path):
    cols = {"t": np.array([0.0, 0.5]), "x": np.array([0.1234567891, np.nan]), "p_box0": np.array([0.5, 0.7])}
    path = tmp_path / "s.csv"
    write_series_csv(path, cols, order=["t", "x"])
    assert path.read_text().splitlines()[0] == "t,x,p_box0"
    back = read_series_csv(path)
    np.testing.assert_allclose(back["x"][:1], [0.123457])
    assert np.isnan(back["x"][1])
    np.testing.assert_allclose(back["p_box0"], [0.5, 0.7])


def test_world_goal_names_the_available_goals_when_unknown():
    world = load_world("sim1_central")
    assert world_goal(world, "box1")["id"] == "box1"
    with pytest.raises(ValueError, match="box0, box1"):
        world_goal(world, "box7")


def test_trial_specs_single_and_sequence():
    p = node_defaults(
        "trial_supervisor",
        trials="",
        trial_name="",
        world="w",
        arch="hybrid",
        input="sim_tick",
        goal="box1",
        error_index=-1,
    )
    assert trial_specs(p) == [("w_hybrid_sim_tick_box1_-1", "box1", -1)]
    assert trial_specs(p.replace(trial_name="x")) == [("x", "box1", -1)]
    seq = trial_specs(p.replace(trials="box0:-2 box0:0,box1:2", trial_name="sim1-w-hybrid"))
    assert seq == [
        ("sim1-w-hybrid-box0-e-2", "box0", -2),
        ("sim1-w-hybrid-box0-e+0", "box0", 0),
        ("sim1-w-hybrid-box1-e+2", "box1", 2),
    ]
    with pytest.raises(ValueError, match="goal:error_index"):
        trial_specs(p.replace(trials="box0"))


def _record(start=0.0):
    params = node_defaults("trial_supervisor")
    return TrialRecord([1.0, 0.0, 0.1], {"prism0", "box0"}, params, start)


def test_trial_record_from_stamped_inputs():
    rec = _record(start=10.0)
    assert not rec.add_pose(9.0, [0.5, 0.0, 0.1])  # a tick of the previous trial
    assert rec.add_contact(9.0, "gripper_palm", "prism0") == ("gripper", "prism0")  # counted pair, too early
    rec.add_sample("v_in", 9.0, [9, 9, 9], ("v_in_x", "v_in_y", "v_in_z"))
    decided = False
    for k in range(40):
        t = 10.0 + k * DT
        rec.add_sample("v_in", t, [0.6, 0.0, 0.0], ("v_in_x", "v_in_y", "v_in_z"))
        if 5 <= k < 9:
            rec.add_contact(t, "forearm_link", "prism0")
        assert rec.add_contact(t, "gripper_palm", "table") is None
        decided = rec.add_pose(t, [0.505 + 0.02 * k, 0.0, 0.1])
        if decided:
            break
    assert decided and k == 24  # x = 0.985: the first within 2 cm
    assert not rec.add_pose(10.0 + 25 * DT, [1.0, 0.0, 0.1])  # decided: later ticks are not the trial's
    result, columns = rec.finish()
    assert result["success"] and result["time_s"] == pytest.approx(24 * DT)
    assert result["collisions"] == 1 and result["ticks"] == len(columns["t"]) == 25
    assert result["collisions_by"] == {"arm/prism0": 1}  # forearm_link is the arm's
    assert columns["t"][0] == 0.0 and columns["v_in_x"][0] == 0.6  # the sample before start is not used
    assert columns["collision"].sum() == 1 and columns["in_contact"].sum() == 4
    stalled, _ = rec.finish("stalled: no tick for 30 s")
    assert not stalled["success"] and stalled["reason"].startswith("stalled")


def test_the_end_waits_for_the_deciding_ticks_samples_of_every_channel_live_at_the_tick_before():
    rec = _record()
    for k in range(3):
        t = k * DT
        rec.add_sample("v_in", t, [0.1, 0.0, 0.0], ("v_in_x", "v_in_y", "v_in_z"))
        if k == 0:  # a channel that stopped publishing (v_sc of "not attracted" with u = 0) is not waited for
            rec.add_sample("v_sc", t, [0.1, 0.0, 0.0], ("v_sc_x", "v_sc_y", "v_sc_z"))
        if k < 2:  # the deciding tick's weights and v_in are late
            rec.add_sample("weights", t, [1.0, 0.0, 0.0], ("w_sc", "w_ca", "alpha"))
    assert rec.missing_at_end() == []  # not decided yet
    assert rec.add_pose(0.0, [0.0, 0.0, 0.5]) is False and rec.add_pose(DT, [0.0, 0.0, 0.5]) is False
    assert rec.add_pose(2 * DT, [1.0, 0.0, 0.1])  # success
    assert rec.missing_at_end() == ["weights"]
    rec.add_sample("weights", 2 * DT, [1.0, 0.0, 0.0], ("w_sc", "w_ca", "alpha"))
    assert rec.missing_at_end() == []


def test_trial_record_counts_the_pose_ticks_it_missed():
    rec = _record()
    for k in [0, 1, 2, 5, 6, 10]:  # 3, 4 and 7, 8, 9 never arrived (a subscriber that fell behind)
        rec.add_pose(k * DT, [0.0, 0.0, 0.5])
    assert rec.missed_ticks == 5
    assert _record().missed_ticks == 0


def test_trial_record_without_ticks():
    result, columns = _record().finish()
    assert result["reason"] == "no ticks" and columns == {} and np.isnan(result["final_distance_m"])


# --- human mode (thesis 3.6): the user ends the trial; 3 cm (3.6.2); no time limit -----------------------


def _human(**kw):
    return TrialMonitor(target=[1.0, 0.0, 0.1], **dict(dict(success_radius=0.03, time_limit=0.0), **kw))


def test_user_pick_ends_at_the_first_tick_at_or_after_it_success_only_within_the_radius():
    # 5 cm from the target: off it; 2.5 cm: on it (3.6.1 style, or reaching it would end the trial first)
    for x, success, end_at_radius in ((0.95, False, True), (0.975, True, False)):
        mon = _human(end_at_radius=end_at_radius)
        assert mon.update(2.0, [0.5, 0.0, 0.1]) is None
        assert mon.user_pick(2.0 + 2.5 * DT)  # between ticks 2 and 3
        assert mon.update(2.0 + DT, [x, 0.0, 0.1]) is None
        assert mon.update(2.0 + 2 * DT, [x, 0.0, 0.1]) is None
        out = mon.update(2.0 + 3 * DT, [x, 0.0, 0.1])
        assert (out.reason, out.success) == ("user_pick", success)
        assert out.time_s == pytest.approx(3 * DT) and out.final_distance_m == pytest.approx(1.0 - x)
        assert not mon.user_pick(2.0 + 4 * DT) and mon.update(2.0 + 4 * DT, [x, 0, 0.1]) is None


def test_user_pick_at_a_tick_stamp_decides_that_tick():
    mon = _human()
    mon.update(0.0, [0.5, 0.0, 0.1])
    assert mon.user_pick(DT)
    assert mon.update(DT, [0.5, 0.0, 0.1]).reason == "user_pick"


def test_picks_before_the_first_tick_or_twice_are_ignored():
    mon = _human()
    assert not mon.user_pick(1.0)  # the trial has not started
    mon.update(1.5, [0.5, 0.0, 0.1])
    assert not mon.user_pick(1.2)  # stamped before its first tick
    assert mon.update(1.5 + DT, [0.5, 0.0, 0.1]) is None
    assert mon.user_pick(1.6) and not mon.user_pick(1.7)
    assert mon.update(1.6, [0.5, 0.0, 0.1]).time_s == pytest.approx(0.1)


def test_reaching_3_cm_ends_a_human_trial_as_success_before_a_pending_pick():
    mon = _human()
    mon.update(0.0, [0.9, 0.0, 0.1])
    mon.user_pick(0.5 * DT)
    out = mon.update(DT, [0.98, 0.0, 0.1])  # 2 cm: the radius decides, not the pick
    assert (out.reason, out.success) == ("success", True)


def test_no_time_limit_when_it_is_zero():
    mon = _human()
    assert all(mon.update(k * 0.5, [0.5, 0.0, 0.1]) is None for k in range(20000))  # 10 000 s
    assert mon.outcome is None


def test_without_end_at_radius_only_the_user_ends_the_trial():
    mon = _human(end_at_radius=False)
    assert all(mon.update(k * DT, [0.9 + 0.01 * k, 0.0, 0.1]) is None for k in range(20))  # passes the target
    mon.user_pick(20 * DT)
    out = mon.update(20 * DT, [1.01, 0.0, 0.1])
    assert (out.reason, out.success) == ("user_pick", True) and out.final_distance_m == pytest.approx(0.01)


@given(st.floats(0.0, 2.0))
def test_the_deciding_tick_is_the_first_at_or_after_the_pick(pick_after):
    mon = _human()
    ticks = np.round(np.arange(200) * DT * 1e9) / 1e9
    mon.update(ticks[0], [0.5, 0.0, 0.1])
    mon.user_pick(pick_after)
    end = next(t for t in ticks[1:] if mon.update(t, [0.5, 0.0, 0.1]))
    assert end == ticks[1:][np.searchsorted(ticks[1:], pick_after - 1e-6)]


def test_human_trial_record_counts_direction_changes_up_to_the_pick():
    params = node_defaults("trial_supervisor", end_on_user_pick=True, success_radius=0.03, time_limit=0.0)
    rec = TrialRecord([1.0, 0.0, 0.1], {"box0"}, params, start=0.0)
    assert not rec.add_pick(0.0)  # no tick yet
    v = {0: (0, 0.15, 0), 30: (0.15, 0, 0), 60: (0, 0, 0.15), 90: (0, 0, 0), 120: (0, -0.15, 0)}
    cmd, decided = (0, 0, 0), False
    for k in range(150):
        t = k * DT
        cmd = v.get(k, cmd)
        rec.add_sample("v_in", t, cmd, ("v_in_x", "v_in_y", "v_in_z"))
        if k == 100:
            assert rec.add_pick(t + 0.5 * DT)  # the fist, between ticks 100 and 101
        decided = rec.add_pose(t, [0.5, 0.0, 0.1])
        if decided:
            break
    assert decided and k == 101
    assert not rec.add_pick(102 * DT)
    result, columns = rec.finish()
    assert (result["reason"], result["success"]) == ("user_pick", False)
    assert result["time_s"] == pytest.approx(101 * DT) and result["ticks"] == 102
    assert result["direction_changes"] == 2  # +y -> +x -> +z; the stop and -y come later or are no change


def test_human_mode_is_one_trial_per_launch():
    p = node_defaults(
        "trial_supervisor",
        trials="",
        trial_name="t",
        world="w",
        arch="hybrid",
        input="myo",
        goal="box0",
        error_index=0,
        end_on_user_pick=True,
    )
    assert trial_specs(p) == [("t", "box0", 0)]
    with pytest.raises(ValueError, match="one trial per launch"):
        trial_specs(p.replace(trials="box0:0 box1:0"))


def test_simulated_trials_keep_their_defaults():
    p = load_defaults("trial_supervisor")
    assert (p["end_on_user_pick"], p["end_at_radius"], p["success_radius"], p["time_limit"]) == (
        False,
        True,
        0.02,
        20.0,
    )


def test_shipped_reach_recording_ends_a_planar_human_trial_on_box0_by_its_fist():
    # config/recordings/myo_reach_box0.csv (human_pick.test) through the MYO controller at 60 Hz,
    # the gripper integrating v_in (arch none): inside 3 cm of box0's target before the fist, which ends it.
    cfg, trial = load_defaults("myo_control"), load_defaults("trial_supervisor")
    myo = MyoController(
        math.radians(cfg["threshold_deg"]),
        cfg["speed"],
        cfg["axis_map"],
        True,
        cfg["stale_timeout"],
        cfg["start_active"],
    )
    world = load_world("sim1_central")
    mon = TrialMonitor(goal_target(world_goal(world, "box0"), trial["pick_offset"]), 0.03, 0.0, end_at_radius=False)
    samples, i, inside, cmds = read_recording(config_path("recordings", "myo_reach_box0.csv")), 0, [], []
    x = np.asarray(world["robot"]["gripper_start"], dtype=float)
    for k in range(600):
        t = k * DT
        while i < len(samples) and samples[i].t <= t:
            if samples[i].q is not None:
                myo.on_orientation(samples[i].q, samples[i].t)
            if samples[i].gesture and myo.on_gesture(samples[i].gesture, samples[i].t) == "pick":
                mon.user_pick(samples[i].t)
            i += 1
        if mon.update(t, x):
            break
        inside.append(np.linalg.norm(x - mon.target) <= 0.03)
        cmds.append(myo.command(t))
        x = x + myo.command(t) * DT
    out = mon.outcome
    assert (out.reason, out.success) == ("user_pick", True) and out.time_s == pytest.approx(6.8, abs=DT)
    assert out.final_distance_m == pytest.approx(0.014, abs=0.003)
    assert sum(inside) > 30 and direction_changes(cmds) == 1


def test_unused_stem_numbers_human_runs_instead_of_overwriting(tmp_path):
    assert unused_stem(tmp_path, "hybrid_myo1_myo_box0_0") == "hybrid_myo1_myo_box0_0"
    (tmp_path / "hybrid_myo1_myo_box0_0.json").write_text("{}")
    assert unused_stem(tmp_path, "hybrid_myo1_myo_box0_0") == "hybrid_myo1_myo_box0_0-2"
    (tmp_path / "hybrid_myo1_myo_box0_0-2.csv").write_text("t\n")
    assert unused_stem(tmp_path, "hybrid_myo1_myo_box0_0") == "hybrid_myo1_myo_box0_0-3"

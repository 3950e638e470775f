"""The study runner's protocol (hybrid_sa.campaigns.study) and report (hybrid_sa.campaigns.study_report), ROS-free: the
trial launcher is injected. Here it is a kinematic stand-in for sim.launch: the simulated operator
(hybrid_sa.inputs.sim_operator) drives the real MYO core (MyoController) and the gripper moves by v_in,
written as the trial supervisor writes a trial (series CSV + JSON, the runner's row). The real graph:
test/rostest/campaigns/study.test."""

import collections
import json
import math
import os

import numpy as np
import pytest

from hybrid_sa.campaigns import study
from hybrid_sa.campaigns.results import result_row
from hybrid_sa.inputs.imu_recording import write_recording
from hybrid_sa.inputs.myo_control import MyoController
from hybrid_sa.inputs.sim_operator import SimulatedOperator, load_profile
from hybrid_sa.protocol.params import load_defaults
from hybrid_sa.protocol.trial import direction_changes, write_series_csv
from hybrid_sa.protocol.world import load_world

MYO, TRIAL = load_defaults("myo_control"), load_defaults("trial_supervisor")


def tiny(trials_per_goal=1, parts=(1,), archs=("none", "hybrid"), goals=("box0", "box1")):
    cfg = study.load_study_config()
    cfg["trials_per_goal"] = trials_per_goal
    cfg["parts"] = {p: dict(cfg["parts"][p], archs=list(archs), goals=list(goals)) for p in parts}
    return cfg


class KinematicRunner:
    """Runs a StudyTrial as operator + MYO core + a gripper that moves by v_in (no obstacles' physics,
    no SC/CA: every architecture is `none` here), writing the supervisor's files; fails on demand."""

    def __init__(self, fail=()):
        self.ran, self.fail = [], set(fail)

    def __call__(self, trials, folder, launch, timeout, record, extra):
        (t,) = trials
        self.ran.append(t.trial_id)
        os.makedirs(os.path.join(folder, "series"), exist_ok=True)
        if t.trial_id in self.fail:
            open(os.path.join(folder, "series", t.trial_id + ".csv"), "w").close()  # a half-written trial
            return [(result_row(t, error="roslaunch exited with 1"), {})]
        world = load_world(t.world)
        op = SimulatedOperator.from_world(
            load_profile(t.operator or "steady"),
            world,
            t.goal,
            TRIAL["pick_offset"],
            axis_map=MYO["axis_map"],
            planar=t.planar,
            seed=t.operator_seed,
            myo_speed=MYO["speed"],
            myo_threshold_deg=MYO["threshold_deg"],
        )
        myo = MyoController(math.radians(MYO["threshold_deg"]), MYO["speed"], MYO["axis_map"], t.planar)
        p, k, cols = np.array(world["robot"]["gripper_start"], float), 0, collections.defaultdict(list)
        picked = False
        while not picked and k < 60 * 120:
            now = k / 60.0
            op.observe(now, p)
            q, g = op.step(now)
            myo.on_orientation(q, now)
            picked = bool(g) and myo.on_gesture(g, now) == "pick"
            v = myo.command(now)
            for name, value in zip(("t", "x", "y", "z", "v_in_x", "v_in_y", "v_in_z"), (now, *p, *v)):
                cols[name].append(value)
            p, k = p + v / 60.0, k + 1
        target = op.target
        result = {
            "success": bool(np.linalg.norm(p - target) <= 0.03),
            "time_s": k / 60.0,
            "collisions": 0,
            "collisions_by": {},
            "direction_changes": direction_changes(
                np.stack([cols["v_in_" + a] for a in "xyz"], axis=1), np.radians(TRIAL["direction_change_deg"])
            ),
            "final_distance_m": float(np.linalg.norm(p - target)),
            "reason": "user_pick",
        }
        write_series_csv(os.path.join(folder, "series", t.trial_id + ".csv"), {c: np.array(v) for c, v in cols.items()})
        with open(os.path.join(folder, "series", t.trial_id + ".json"), "w") as f:
            json.dump(result, f)
        return [(result_row(t, result), {})]


def quiet(*_):
    pass


def test_williams_rows_are_balanced_latin_squares():
    for n in (2, 3, 4):
        rows = study.williams_rows(n)
        assert all(sorted(r) == list(range(n)) for r in rows)
        follows = collections.Counter((r[i], r[i + 1]) for r in rows for i in range(n - 1))
        assert len(follows) == n * (n - 1) and len(set(follows.values())) == 1, (n, follows)


def test_the_plan_is_counterbalanced_seeded_and_written_before_the_first_trial(tmp_path):
    cfg = study.load_study_config()
    plans = {}
    for pid in ("P01", "P02", "P03"):
        folder, meta, plan = study.open_study(pid, cfg, str(tmp_path))
        plans[pid] = plan
        assert meta["seed"] == study.participant_seed(cfg["seed"], pid) and meta["operator"] == ""
        with open(os.path.join(folder, "plan.csv")) as f:
            assert [line.split(",")[-1].strip() for line in f][1:] == [t.base_id for t in plan]
        assert len(plan) == sum(
            len(p["archs"]) * len(p["goals"]) * cfg["trials_per_goal"] for p in cfg["parts"].values()
        )
        for part, spec in cfg["parts"].items():
            archs = [t.arch for t in plan if t.part == part]
            blocks = [a for i, a in enumerate(archs) if i == 0 or archs[i - 1] != a]
            assert sorted(blocks) == sorted(spec["archs"])  # one block per architecture
        assert study.open_study(pid, cfg, str(tmp_path))[2] == plan  # reopened: the same plan
    first = {pid: [t.arch for t in plan if t.part == 1][0] for pid, plan in plans.items()}
    assert len(set(first.values())) == 3, first  # other participants, other orders
    assert [t.goal for t in plans["P01"]] != [t.goal for t in plans["P02"]]
    sim = study.open_study("sim-P02", cfg, str(tmp_path))
    assert sim[1]["operator"] == "slow" and all(t.operator == "slow" for t in sim[2])
    assert len({t.operator_seed for t in sim[2]}) == len(sim[2])


@pytest.mark.parametrize("pid", ["P1", "p01", "../P01", "sim-", "", "P01/x", "simP01"])
def test_a_bad_participant_id_is_refused_and_nothing_is_written(tmp_path, pid):
    with pytest.raises(study.StudyError) as e:
        study.run_study(pid, None, tiny(), str(tmp_path), ask=lambda _: "", say=quiet, runner=KinematicRunner())
    assert "does not match" in str(e.value)
    assert not os.path.exists(tmp_path / "study")
    assert study.main([pid or "x", "--out", str(tmp_path), "--report-only"]) == 2


def test_a_part_that_does_not_exist_is_named_with_the_parts_there_are(tmp_path):
    with pytest.raises(study.StudyError) as e:
        study.run_study("P01", [4], study.load_study_config(), str(tmp_path), say=quiet, runner=KinematicRunner())
    assert "part 4 does not exist; the study has parts 1, 2, 3" in str(e.value)
    assert not os.path.exists(tmp_path / "study")


def test_a_folder_of_another_version_or_participant_is_refused_untouched(tmp_path):
    folder, _, _ = study.open_study("P01", tiny(), str(tmp_path))
    path = os.path.join(folder, "study.json")
    with open(path) as f:
        meta = json.load(f)
    for change, message in ((dict(version=0), "study format version 0"), (dict(participant="P02"), "belongs to")):
        with open(path, "w") as f:
            json.dump(dict(meta, **change), f)
        before = sorted((p, os.path.getmtime(os.path.join(folder, p))) for p in os.listdir(folder))
        with pytest.raises(study.StudyError) as e:
            study.run_study("P01", None, tiny(), str(tmp_path), ask=lambda _: "", say=quiet, runner=KinematicRunner())
        assert message in str(e.value) and "nothing was changed" in str(e.value).lower()
        assert sorted((p, os.path.getmtime(os.path.join(folder, p))) for p in os.listdir(folder)) == before
    with open(path, "w") as f:
        f.write('{"version": 1, "partic')  # truncated
    with pytest.raises(study.StudyError, match="not a study folder"):
        study.open_study("P01", tiny(), str(tmp_path))


def test_pause_and_resume_across_launches_never_replace_a_row(tmp_path):
    cfg = tiny(trials_per_goal=1, archs=("none", "sc", "hybrid"))
    answers = iter(["", "", "p"])
    runner = KinematicRunner()
    folder, rows, paused = study.run_study(
        "P07", None, cfg, str(tmp_path), ask=lambda _: next(answers), say=quiet, runner=runner
    )
    assert paused and len(rows) == 2
    with open(os.path.join(folder, "trials.csv")) as f:
        first = f.read()
    prompts = []
    folder, rows, paused = study.run_study(
        "P07", None, cfg, str(tmp_path), ask=lambda q: prompts.append(q) or "", say=quiet, runner=runner
    )
    plan = study.open_study("P07", cfg, str(tmp_path))[2]
    assert not paused and [r["trial_id"] for r in rows] == [t.trial_id for t in plan] == runner.ran
    assert "trial 3 of 6" in prompts[0] and "architecture" in prompts[0]
    with open(os.path.join(folder, "trials.csv")) as f:
        assert f.read().startswith(first)  # the earlier rows as they were
    assert all(r["participant"] == "P07" and r["part"] == "1" and r["source"] == "human" for r in rows)
    assert study.run_study("P07", None, cfg, str(tmp_path), say=quiet, runner=runner)[1] == rows  # nothing left


def test_without_a_terminal_a_person_s_study_pauses_before_the_first_trial(tmp_path):
    def no_terminal(_):
        raise EOFError

    runner = KinematicRunner()
    _, rows, paused = study.run_study("P08", None, tiny(), str(tmp_path), ask=no_terminal, say=quiet, runner=runner)
    assert paused and rows == [] and runner.ran == []


def test_a_trial_that_failed_to_run_is_retried_under_a_new_name(tmp_path):
    cfg = tiny()
    plan = study.open_study("sim-P01", cfg, str(tmp_path))[2]
    runner = KinematicRunner(fail={plan[0].trial_id})
    folder, rows, _ = study.run_study("sim-P01", None, cfg, str(tmp_path), say=quiet, runner=runner)
    assert [r["status"] for r in rows] == ["error", "ok", "ok", "ok"]
    folder, rows, _ = study.run_study("sim-P01", None, cfg, str(tmp_path), say=quiet, runner=runner)
    assert [r["trial_id"] for r in rows] == [t.trial_id for t in plan] + [plan[0].trial_id + "-a2"]
    assert rows[-1]["status"] == "ok" and rows[0]["status"] == "error"
    assert os.path.exists(os.path.join(folder, "series", plan[0].trial_id + ".csv"))  # the failed one's file stays


def test_a_corrupt_or_truncated_recording_is_refused_before_anything_runs(tmp_path):
    cfg = tiny()
    bad = tmp_path / "bad.csv"
    bad.write_text("t,qx,qy,qz,qw,gesture\n0.0,0,0,0,1,\n0.02,0,0")
    empty = tmp_path / "empty.csv"
    empty.write_text("t,qx,qy,qz,qw,gesture\n")
    for path, message in (
        (bad, "expected 6 fields"),
        (empty, "no orientation sample"),
        (tmp_path / "missing.csv", "No such file"),
    ):
        with pytest.raises(study.StudyError) as e:
            study.run_replay(
                "P01", str(path), 1, "hybrid", "box0", cfg, str(tmp_path), say=quiet, runner=KinematicRunner()
            )
        assert message in str(e.value) and "nothing was run" in str(e.value)
    assert not os.path.exists(tmp_path / "study")
    with pytest.raises(study.StudyError, match="not 'direct'"):
        study.run_replay(
            "P01", "myo_demo", 1, "direct", "box0", cfg, str(tmp_path), say=quiet, runner=KinematicRunner()
        )


def test_a_replay_is_a_trial_of_the_participant(tmp_path):
    rec = tmp_path / "rec.csv"
    write_recording(str(rec), [(0.0, [0, 0, 0, 1], None), (0.5, [0, 0, 0, 1], "FIST")])
    runner = KinematicRunner()
    folder = study.run_replay("P03", str(rec), 1, "hybrid", "box1", tiny(), str(tmp_path), say=quiet, runner=runner)
    (row,) = study.read_rows(folder)
    kept = os.path.join(folder, "recordings", row["trial_id"] + ".csv")
    assert (
        row["source"] == "replay:" + kept
        and open(kept).read() == rec.read_text()
        and (row["part"], row["arch"], row["goal"]) == ("1", "hybrid", "box1")
    )
    study.run_replay("P03", str(rec), 1, "hybrid", "box1", tiny(), str(tmp_path), say=quiet, runner=runner)
    assert [r["repetition"] for r in study.read_rows(folder)] == ["1", "2"]


def test_a_simulated_study_gives_the_report_of_3_6(tmp_path):
    from hybrid_sa.campaigns import study_report

    cfg = tiny(trials_per_goal=2, parts=(1, 2), archs=("none", "direct"), goals=("box0",))
    cfg["min_trials_for_tests"] = 2
    folder, rows, _ = study.run_study("sim-P01", None, cfg, str(tmp_path), say=quiet, runner=KinematicRunner())
    assert len(rows) == 8 and all(r["status"] == "ok" for r in rows)
    assert {r["source"] for r in rows} == {
        "operator:steady seed %d" % t.operator_seed for t in study.open_study("sim-P01", cfg, str(tmp_path))[2]
    }
    with open(study_report.write_report(folder, cfg, study.read_meta(folder), study.study_rows(folder))) as f:
        report = f.read()
    for fig in ("part1_paths", "part1_times", "part1_direction_changes", "part2_z", "all_time_vs_direction_changes"):
        assert os.path.getsize(os.path.join(folder, "figures", fig + ".png")) > 5000, fig
    assert "part1_z" not in report  # planar: no height figure
    assert study_report.SIMULATED_OPERATOR in report  # what its verdicts rest on, said
    # verdicts known from the fixture: no obstacle physics (no contact ever), no SC Only, no Hybrid, no part 3
    verdicts = {
        (f["claim"], f["measure"]): check[1]
        for f, check in (
            (f, study_report.check_finding(f, study.study_rows(folder)))
            for finding in cfg["findings"]
            for f in study_report.countings(finding)
        )
    }
    assert verdicts[("No Assist: the user avoids the obstacle himself", "collisions")] == "reproduced"
    assert verdicts[("No Assist: the user avoids the obstacle himself", "obstacle_collisions")] == "reproduced"
    assert (
        verdicts[("SC to CA: the obstacle is correctly avoided", "gripper_obstacle_collisions")]
        == "holds by construction of the protocol"
    )
    assert verdicts[("SC to CA has many collisions with the goal", "cube_collisions")] == "not reproduced"  # 0 = 0
    assert verdicts[("SC to CA had two collisions with the obstacle", "gripper_obstacle_collisions")] == "not run"
    assert verdicts[("SC Only is the fastest", "time_s")] == "not run"
    assert verdicts[("Hybrid is the fastest", "time_s")] == "not run"
    assert (
        verdicts[("SC to CA's path jumps between directions; Hybrid's is smoother", "path_direction_changes")]
        == "not measured"
    )
    assert "| 1 | 3.20 | No Assist is the slowest | all | time [s] |" in report
    assert (
        "| 1 | 3.20 | SC Only is the fastest | all | time [s] | No Assist" in report
        and "| not run | no trials of SC Only |" in report
    )
    assert (
        "| 2 | 3.22 | SC to CA has many collisions with the goal | all | collisions with the goal cubes | "
        "No Assist 0.00, SC to CA 0.00 | not reproduced |" in report
    )
    first = rows[0]["trial_id"]
    with open(os.path.join(folder, "series", first + ".json")) as f:
        old = json.load(f)
    with open(os.path.join(folder, "series", first + ".json"), "w") as f:
        json.dump({k: v for k, v in old.items() if k != "collisions_by"}, f)  # a trial written without the split
    unsplit = study.study_rows(folder)
    goal = next(f for f in cfg["findings"] if f["measure"] == "cube_collisions")
    assert study_report.check_finding(dict(goal, part="all"), unsplit)[1:] == ("not measured", "1 of 8 trials lack it")
    assert "Kruskal-Wallis" in report and "Mann-Whitney U, No Assist vs SC to CA" in report
    summary = study.report_all(os.path.join(str(tmp_path), "study"), cfg)
    with open(os.path.join(os.path.dirname(summary), "trials.csv")) as f:
        assert len(f.readlines()) == 9

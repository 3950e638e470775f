"""Experiment runner, ROS-free parts: suites, trial lists, trials.csv, resumability, analysis,
figures and report on a synthetic trials.csv; a failing trial process gives an error row."""

import json
import os
import shutil
import stat
import sys

import numpy as np
import pytest

from hybrid_sa.campaigns import findings, report, runner
from hybrid_sa.campaigns.analysis import normalised_times, significance, summary, with_collision_split
from hybrid_sa.campaigns.report import analyse, headline_table, timing_summary
from hybrid_sa.campaigns.results import COLUMNS, ok_rows, pending, read_trials_csv, result_row, write_trials_csv
from hybrid_sa.campaigns.runner import PortPool, batches, declared_args, run_trials
from hybrid_sa.campaigns.suite import Trial, ablations, launch_extra, load_suite, parse_only, select
from hybrid_sa.protocol.trial import write_series_csv

ABLATIONS = {"sim3_ca_vsc": "sim3", "sim4_ca_vsc": "sim4"}


@pytest.mark.parametrize("name", ["thesis", "physical"])
def test_both_protocol_suites_have_the_160_trials_of_chapter_3_and_the_ablation(name):
    suite = load_suite(name)
    assert suite["name"] == name and len(suite["trials"]) == 180
    assert ablations(suite) == ABLATIONS
    assert {t.launch_extra for t in suite["trials"] if t.sim in ABLATIONS} == {
        launch_extra(suite, {"launch_args": {"ca_input": "v_sc"}})
    }
    assert {t.arch for t in suite["trials"] if t.sim in ABLATIONS} == {"hybrid"}
    trials = [t for t in suite["trials"] if t.sim not in ABLATIONS]

    def count(**kw):
        return sum(all(getattr(t, k) == v for k, v in kw.items()) for t in trials)

    assert count(sim="sim1") == count(sim="sim2") == 50
    assert count(sim="sim3") == count(sim="sim4") == 30
    assert count(sim="sim1", world="sim1_side", arch="sc") == 0
    assert {t.input for t in trials if t.sim == "sim1"} == {"sim_once"}
    assert {t.sc_profile for t in trials if t.sim == "sim1"} == {"always_attracted"}
    assert {t.input for t in trials if t.sim == "sim2"} == {"sim_tick"}
    assert {t.sc_profile for t in trials if t.sim == "sim2"} == {"not_attracted"}
    assert {t.input for t in trials if t.sim in ("sim3", "sim4")} == {"sim_periodic"}
    assert sorted({t.error_index for t in trials}) == [-2, -1, 0, 1, 2]
    assert len({t.trial_id for t in trials}) == 160


def test_the_two_protocols_differ_only_in_their_launch_args():
    thesis, physical = load_suite("thesis"), load_suite("physical")
    assert [t.trial_id for t in thesis["trials"]] == [t.trial_id for t in physical["trials"]]
    assert dict(launch_extra(thesis, {})) == {"obstacles": "ghost", "ca_planar": "true", "start_z": "0.04"}
    assert launch_extra(physical, {}) == ()

    def strip(t):
        return t.__class__(*(getattr(t, f) for f in t.__dataclass_fields__ if f != "launch_extra"))

    assert [strip(t) for t in thesis["trials"]] == [strip(t) for t in physical["trials"]]


def test_trial_launch_arguments():
    t = Trial("sim1", "sim1_central", "hybrid", "sim_once", "box0", -2, "always_attracted")
    assert t.trial_id == "sim1-sim1_central-hybrid-box0-e-2"
    assert t.launch_args() == [
        "arch:=hybrid",
        "world:=sim1_central",
        "input:=sim_once",
        "goal:=box0",
        "error:=-2",
        "sc_profile:=always_attracted",
    ]
    suite = {"launch_args": {"obstacles": "ghost", "ca_planar": True}}
    extra = launch_extra(suite, {"launch_args": {"ca_input": "v_sc", "obstacles": "blocking"}})
    assert extra == (("ca_input", "v_sc"), ("ca_planar", "true"), ("obstacles", "blocking"))  # experiment wins
    t = Trial("sim3", "sim3", "hybrid", "sim_periodic", "box1", 0, "not_attracted", extra)
    assert t.launch_args()[-3:] == ["ca_input:=v_sc", "ca_planar:=true", "obstacles:=blocking"]


def test_suite_errors_are_named(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("experiments:\n  - {sim: s, input: sim_once, worlds: {w: [sc, warp]}}\n")
    with pytest.raises(ValueError, match="warp"):
        load_suite(str(bad))
    dup = tmp_path / "dup.yaml"
    dup.write_text("experiments:\n  - {sim: s, input: sim_once, errors: [0, 0], worlds: {w: [sc]}}\n")
    with pytest.raises(ValueError, match="twice"):
        load_suite(str(dup))


def test_only_filters():
    trials = load_suite("thesis")["trials"]
    only = parse_only(["sim=sim3,sim4", "arch=hybrid", "error_index=0"])
    sel = select(trials, only)
    assert len(sel) == 4 and {t.sim for t in sel} == {"sim3", "sim4"}
    assert len(select(trials, parse_only(["trial_id=sim1_side"]))) == 40
    with pytest.raises(ValueError, match="key=value"):
        parse_only(["arch"])
    with pytest.raises(ValueError):
        parse_only(["colour=red"])


def _result(success, time_s, collisions=0, reason=None):
    return {
        "success": success,
        "time_s": time_s,
        "collisions": collisions,
        "direction_changes": 1,
        "final_distance_m": 0.015 if success else 0.2,
        "reason": reason or ("success" if success else "timeout"),
    }


def test_rows_are_written_in_suite_order_whatever_the_completion_order(tmp_path):
    trials = load_suite("smoke")["trials"]
    rows = [result_row(t, _result(True, 5.0 + k)) for k, t in enumerate(trials)]
    a, b = str(tmp_path / "a.csv"), str(tmp_path / "b.csv")
    write_trials_csv(a, rows, trials)
    write_trials_csv(b, rows[::-1], trials)
    assert open(a).read() == open(b).read()
    back = read_trials_csv(a)
    assert [r["trial_id"] for r in back] == [t.trial_id for t in trials]
    assert list(back[0]) == list(COLUMNS)
    assert back[1]["time_s"] == "6.0000" and back[1]["success"] == "1" and back[1]["status"] == "ok"


def test_resume_skips_finished_trials_and_retries_the_ones_that_failed_to_run():
    trials = load_suite("smoke")["trials"]
    rows = [
        result_row(trials[0], _result(False, 20.0)),  # finished (a time-out is finished)
        result_row(trials[1], error="roslaunch exited with 1"),
    ]  # did not run
    assert [t.trial_id for t in pending(trials, rows)] == [trials[1].trial_id, trials[2].trial_id]
    assert rows[1]["status"] == "error" and rows[1]["success"] == ""
    stalled = result_row(trials[2], _result(False, 3.0, reason="stalled: no tick for 30 s"))
    assert stalled["status"] == "error" and stalled["time_s"] == "3.0000"  # kept, but not finished
    assert trials[2] in pending(trials, rows + [stalled])


def test_failed_trial_process_is_reported_in_its_row(tmp_path):
    if shutil.which("roslaunch") is None:
        pytest.fail("roslaunch not on PATH")
    trial = load_suite("smoke")["trials"][0]
    [(row, timing)] = run_trials([trial], str(tmp_path), launch=("hybrid_sa", "no_such.launch"), wall_timeout=60)
    assert row["status"] == "error" and row["trial_id"] == trial.trial_id
    assert "roslaunch exited with" in row["reason"] and "no trial result" in row["reason"]
    assert timing["exit_code"] != 0
    assert os.path.exists(tmp_path / "logs" / (trial.trial_id + ".log"))


# --- analysis on a synthetic suite ----------------------------------------------------------------
TIMES = {"sc": 6.0, "hybrid": 7.0, "direct": 16.0}


def synthetic_rows():
    """The thesis suite's rows with times sc < hybrid < direct, sc colliding in sim1/sim2."""
    rows = []
    rng = np.random.default_rng(0)
    for t in load_suite("thesis")["trials"]:
        if t.sim in ABLATIONS:
            continue
        time_s = min(20.0, TIMES[t.arch] + rng.uniform(0, 1.5))
        success = time_s < 20.0 and not (t.arch == "direct" and t.error_index in (-2, 2))
        res = _result(
            success,
            time_s if success else 20.0,
            collisions=1 if t.arch == "sc" and t.sim in ("sim1", "sim2") and t.error_index != 0 else 0,
        )
        rows.append(result_row(t, res))
    return rows


def test_normalised_times_are_min_max_per_sim_world_goal():
    rows = ok_rows(synthetic_rows())
    norm = normalised_times(rows)
    groups = {}
    for r in norm:
        groups.setdefault((r["sim"], r["world"], r["goal"]), []).append(r["time_norm"])
    for vals in groups.values():
        assert min(vals) == 0.0 and max(vals) == pytest.approx(1.0)
    flat = normalised_times([dict(r, time_s=5.0) for r in rows[:4]])
    assert all(r["time_norm"] == 0.0 for r in flat)  # all equal: no division by zero


def test_significance_detects_a_consistent_difference_and_not_an_absent_one():
    rows = ok_rows(synthetic_rows())
    tests = {(t["a"], t["b"]): t for t in significance(rows)}
    assert tests[("sc", "direct")]["n"] == 40  # paired: sim1/sim2 central, sim3, sim4 x 10
    assert tests[("sc", "direct")]["p"] < 0.05 and tests[("direct", "hybrid")]["p"] < 0.05
    assert "Wilcoxon" in tests[("sc", "direct")]["test"]
    same = [dict(r, time_s=6.0) for r in rows]
    assert all(t["p"] == 1.0 for t in significance(same))
    only_hybrid = [r for r in rows if r["arch"] == "hybrid"]
    assert all(np.isnan(t["p"]) and t["n"] == 0 for t in significance(only_hybrid))


def test_summary_and_thesis_comparison():
    rows = ok_rows(synthetic_rows())
    s = {(g["sim"], g["world"], g["arch"], g["goal"]): g for g in summary(rows)}
    g = s[("sim4", "sim4", "direct", "box0")]
    assert g["n"] == 5 and g["successes"] == 3 and g["timeouts"] == 2
    assert s[("sim1", "sim1_central", "sc", "box1")]["collisions"] == 4
    data = findings.load_findings()
    comparison = {f: (th, m, ok, why) for f, th, m, ok, why in findings.compare(data, rows, significance(rows), {}, {})}
    assert comparison["sim4 failures, SC to CA"][:3] == ("8 of 10", "4 of 10", "not reproduced")  # 4 away from 8
    assert comparison["sim4 failures, Hybrid"][1:] == ("0 of 10", "not reproduced", "every trial succeeded")
    assert comparison["sim3 failures, SC to CA"][3] == "failures: 4 without series"  # no protocol given
    sc = comparison["SC Only collides with the obstacle (sim1, sim2)"]
    assert "every contact: SC Only 16 in 16 of 20 trials" in sc[1] and sc[2] == "reproduced"
    assert comparison["Mean time over all simulated trials"][2] == "reproduced"  # sc < hybrid < direct, ~1 s apart
    assert comparison["sim3 and sim4 share SC Only's data"][2] == "not run"  # no series given
    # the findings table is data: every finding's measure exists, every unstated value is read from config/
    assert {f["measure"] for f in data["findings"]} <= set(findings.MEASURES)
    table = findings.unstated_table(data)
    assert len(table) == len(data["unstated"])
    assert any("u_scale = 10000.0" in ours and tuned.startswith("yes: on sim1's") for _, ours, tuned, _ in table)
    assert any("start_z = 0.04" in ours for _, ours, _, _ in table)
    assert all(tuned.startswith(("yes: ", "no: ")) for _, _, tuned, _ in table)


def _synthetic_series(trial_id, success, rng):
    """At the goal when successful; else stopped 0.15 m out, in front of every world's obstacles."""
    n = 120
    tau = np.linspace(0, 1, n)
    end = np.array([0.95 if success else 0.55, (0.25 if "box0" in trial_id else -0.25) * (1 if success else 0.2)])
    ramp = tau if success else np.minimum(2 * tau, 1.0)
    x = 0.40 + (end[0] - 0.40) * ramp
    y = end[1] * ramp + rng.normal(0, 0.005, n) * (1 if success else 0)
    return {
        "t": tau * 6.0,
        "x": x,
        "y": y,
        "z": 0.12 - 0.0 * tau,
        "p_box0": 0.5 + (0.4 if "box0" in trial_id else -0.4) * tau,
        "collision": (np.arange(n) == 50).astype(float) if "-sc-" in trial_id else np.zeros(n),
    }


def test_analysis_writes_report_and_every_figure_from_a_synthetic_trials_csv(tmp_path):
    suite = load_suite("thesis")
    out_dir = tmp_path / "thesis"
    (out_dir / "series").mkdir(parents=True)
    rows = synthetic_rows()
    rows[7] = result_row(suite["trials"][7], error="roslaunch exited with 1 and no trial result")
    write_trials_csv(str(out_dir / "trials.csv"), rows, suite["trials"])
    rng = np.random.default_rng(1)
    for r in rows:
        if r["status"] == "ok":
            write_series_csv(
                str(out_dir / "series" / (r["trial_id"] + ".csv")), _synthetic_series(r["trial_id"], r["success"], rng)
            )
    report = analyse("thesis", str(tmp_path))
    text = open(report).read()
    for sim in ("sim1", "sim2", "sim3", "sim4"):
        for kind in ("trajectories", "z", "belief", "times"):
            png = out_dir / "figures" / ("%s_%s.png" % (sim, kind))
            assert png.exists() and png.stat().st_size > 5000, png
            assert "figures/%s_%s.png" % (sim, kind) in text
    assert (out_dir / "figures" / "normalised_times.png").stat().st_size > 5000
    assert "159 trials finished, 1 failed to run" in text
    assert "| sim4 failures, Hybrid | 3 of 10 | 0 of 10 | **not reproduced** | every trial succeeded |" in text
    # the thesis suite's launch_args reach the findings: SC to CA cannot raise z, so the synthetic 4 of 10
    # failures contradict the protocol, and the verdict says why
    assert (
        "| sim3 failures, SC to CA | 9 of 10 | 4 of 10 | **not reproduced** | by construction of the protocol: " in text
    )
    assert "| tuned |" in text and "None was tuned" not in text
    assert "- SC to CA (CA fed v_sc): 4 of 10 failed: 4 stopped in front" in text  # sim3's mechanism
    assert (out_dir / "figures" / "sim3_failures.png").stat().st_size > 5000
    assert "## Values the thesis does not give" in text and "## The thesis and both protocols side by side" in text
    assert "| sim3 | SC to CA | 1/10 | 6/10, " in text and "| not run |" in text  # physical not run here
    assert "Wilcoxon signed-rank" in text
    assert rows[7]["trial_id"] in text  # the failed trial is listed, not dropped
    assert "| sim1 | SC Only | 9 |" in headline_table(ok_rows(rows))  # row 7 failed to run


def test_analysis_without_series_still_reports(tmp_path):
    suite = load_suite("smoke")
    out_dir = tmp_path / "smoke"
    out_dir.mkdir()
    rows = [result_row(t, _result(True, 5.0 + k)) for k, t in enumerate(suite["trials"])]
    write_trials_csv(str(out_dir / "trials.csv"), rows, suite["trials"])
    report = analyse("smoke", str(tmp_path))
    assert "| smoke | Hybrid | 1 | 1 | 7.00 | 0 |" in open(report).read()
    assert analyse("nothing_here", str(tmp_path)) is None


def test_analysis_alone_reports_the_timing_of_the_folders_trials(tmp_path):
    suite = load_suite("smoke")
    out_dir = tmp_path / "smoke"
    out_dir.mkdir()
    rows = [result_row(t, _result(True, 5.0 + k)) for k, t in enumerate(suite["trials"])]
    write_trials_csv(str(out_dir / "trials.csv"), rows, suite["trials"])
    (out_dir / "timing.csv").write_text(
        "trial_id,launch_wall_s,trials_in_launch,startup_wall_s,ticking_wall_s,ticks,exit_code,port,port_retries\n"
        "%s,10.0,1,4.0,5.0,1200,0,,0\n" % suite["trials"][0].trial_id
    )
    text = open(analyse("smoke", str(tmp_path))).read()
    assert "## Timing of the trials (timing.csv" in text and "1 trials: 10.0 s wall per trial" in text
    text = open(analyse("smoke", str(tmp_path), timings=[])).read()  # a run that ran nothing: no timing
    assert "## Timing" not in text


def test_timing_summary():
    line = timing_summary(
        [
            {"launch_wall_s": 10.0, "trials_in_launch": 1, "startup_wall_s": 4.0, "ticking_wall_s": 5.0, "ticks": 1200},
            {"launch_wall_s": 16.0, "trials_in_launch": 2, "startup_wall_s": 4.0, "ticking_wall_s": 3.0, "ticks": 600},
        ]
    )
    assert line.startswith("2 trials: 9.0 s wall per trial on average, of which 4.0 s")
    assert "225 ticks/s, 3.8x real time" in line and "0 launch retries" in line


def test_batches_share_a_launch_only_within_sim_world_arch():
    trials = load_suite("thesis")["trials"]
    groups = batches(trials, 10)
    assert len(groups) == 18 and all(len(g) == 10 for g in groups)  # 2 goals x 5 errors each
    for g in groups:
        assert len({(t.sim, t.world, t.arch, t.input, t.sc_profile) for t in g}) == 1
    assert [t for g in groups for t in g] == trials  # order kept
    assert [len(g) for g in batches(trials, 4)][:3] == [4, 4, 2]
    assert all(len(g) == 1 for g in batches(trials, 1))


def test_port_pool_never_hands_out_a_held_port():
    pool = PortPool()
    ports = [pool.acquire() for _ in range(50)]
    assert len(set(ports)) == 50  # the OS may offer a just-closed port again; the pool must not
    pool.release(ports[0])
    assert ports[0] not in pool.taken


def test_declared_args_of_a_launch_file():
    if shutil.which("roslaunch") is None:
        pytest.fail("roslaunch not on PATH")
    here = os.path.dirname(os.path.abspath(__file__))
    args = declared_args([os.path.join(here, "..", "rostest", "trial", "fake_trial.launch")])
    assert {"arch", "world", "input", "goal", "error", "trials", "trial_name", "results"} <= args
    assert declared_args(["hybrid_sa", "no_such.launch"]) == set()


def test_master_state_tells_an_own_master_from_a_taken_port(tmp_path):
    log = tmp_path / "log"
    cases = [
        ("", None),
        ("auto-starting new master\n", None),
        ("auto-starting new master\nROS_MASTER_URI=http://localhost:1\n", "own"),
        ("ROS_MASTER_URI=http://localhost:1\n", "taken"),  # joined a master already there
        ("auto-starting new master\nERROR: Unable to start XML-RPC server, port 1 is already in use\n", "taken"),
    ]
    for text, state in cases:
        log.write_text("old attempt: is already in use\n" + text)
        assert runner._master_state(str(log), len("old attempt: is already in use\n")) == state, text


def test_a_launch_that_lost_its_port_is_retried_on_another_and_counted(tmp_path, monkeypatch):
    """A stand-in roslaunch: the first launch finds its port taken, the second runs the trial."""
    fake = tmp_path / "bin" / "roslaunch"
    fake.parent.mkdir()
    fake.write_text(
        """#!/bin/sh
if [ ! -e "$0.once" ]; then touch "$0.once"; echo "auto-starting new master"
  echo "ERROR: Unable to start XML-RPC server, port $2 is already in use"; sleep 30; exit 1; fi
echo "auto-starting new master"; echo "ROS_MASTER_URI=http://localhost:$2"
for a in "$@"; do case "$a" in results:=*) out="${a#results:=}";; trial_name:=*) name="${a#trial_name:=}";; esac; done
printf '%s' '"""
        + json.dumps(dict(_result(True, 4.0), wall={}))
        + """' > "$out/series/$name.json"
"""
    )
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setenv("PATH", "%s:%s" % (fake.parent, os.environ["PATH"]))
    trial = load_suite("smoke")["trials"][0]
    [(row, timing)] = run_trials([trial], str(tmp_path / "out"), wall_timeout=60)
    assert row["status"] == "ok" and row["success"] == 1
    assert timing["port_retries"] == 1 and timing["launch_wall_s"] < 20  # the taken launch was stopped at once
    log = open(tmp_path / "out" / "logs" / (trial.trial_id + ".log")).read()
    assert log.count("$ roslaunch -p") == 2 and "retrying on another" in log


def test_collisions_split_into_obstacles_and_cubes_from_the_trial_json(tmp_path):
    trials = load_suite("smoke")["trials"]
    (tmp_path / "series").mkdir()
    rows = ok_rows([result_row(t, _result(False, 20.0, collisions=3)) for t in trials])
    with open(tmp_path / "series" / (trials[0].trial_id + ".json"), "w") as f:
        json.dump({"collisions_by": {"arm/prism0": 1, "gripper/box1": 2}}, f)
    split = with_collision_split(rows, str(tmp_path))
    assert (split[0]["obstacle_collisions"], split[0]["gripper_obstacle_collisions"], split[0]["cube_collisions"]) == (
        1,
        0,
        2,
    )
    assert split[1]["obstacle_collisions"] is None  # no JSON: no breakdown
    assert (
        report._collisions_text(split[:1]) == "3 coll. (obst. 1, gripper 0)"
        and report._collisions_text(split) == "9 coll."
    )


SLOW_TO_STOP = (
    "import signal, sys, time\n"
    "signal.signal(signal.SIGINT, lambda *a: (time.sleep(1.5), sys.exit(0)))\n"
    "print('up', flush=True)\n"
    "time.sleep(60)\n"
)


def _launch_in_thread(tmp_path, name, results):
    import threading

    log_path = tmp_path / (name + ".log")

    def go():
        with open(log_path, "w") as log:
            results[name] = runner._launch(
                [sys.executable, "-c", SLOW_TO_STOP], log, str(log_path), 60.0, dict(os.environ)
            )

    thread = threading.Thread(target=go)
    thread.start()
    return thread, log_path


def test_ctrl_c_stops_every_launch_together_and_none_starts_after_it(tmp_path):
    import time

    runner.allow_launches()
    results = {}
    threads = [_launch_in_thread(tmp_path, n, results) for n in ("a", "b")]
    deadline = time.monotonic() + 20
    while (
        not all(log.exists() and "up" in log.read_text().splitlines() for _, log in threads)
        and time.monotonic() < deadline
    ):
        time.sleep(0.05)
    assert len(runner.RUNNING) == 2
    started = time.monotonic()
    runner.stop_launches()
    assert time.monotonic() - started < 2.9  # each takes 1.5 s to stop: together, not one after the other
    for thread, _ in threads:
        thread.join(5)
    assert results["a"] == (0, False, None) and results["b"] == (0, False, None) and not runner.RUNNING
    late, _ = _launch_in_thread(tmp_path, "late", results)  # e.g. the retry of an interrupted trial
    late.join(5)
    assert results["late"] == (None, False, "interrupted")
    assert "interrupted; not launched" in (tmp_path / "late.log").read_text()
    runner.allow_launches()  # a new run in this process
    assert not runner.STOPPING.is_set()

"""Sweeps, ROS-free parts and the command line's checks: specs checked against the nodes' schemas and
the launch before anything starts, sampling, points, the scheduler's retry / resume / reporting on the
local pool (with a stand-in for the batch: the real one is sim.launch, test/rostest/campaigns/sweep_ray.test), and the
report's robustness table and heatmaps. The launch checks need the ROS environment (make unit)."""

import csv
import os
import subprocess

import pytest
import yaml

from hybrid_sa.campaigns import sweep, sweep_report
from hybrid_sa.campaigns.engines import EngineError, LocalEngine, check_address, make_engine
from hybrid_sa.campaigns.results import COLUMNS, result_row
from hybrid_sa.campaigns.runner import DEFAULT_LAUNCH
from hybrid_sa.campaigns.suite import ablations
from hybrid_sa.protocol import provenance as prov


def spec_file(tmp_path, parameters, **top):
    data = dict({"name": "t", "suite": "smoke", "sampling": "grid"}, parameters=parameters, **top)
    path = tmp_path / "t.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return str(path)


def load(tmp_path, parameters, check_launch=False, **top):
    return sweep.load_sweep(spec_file(tmp_path, parameters, **top), check_launch=check_launch)


def test_the_shipped_sensitivity_sweep_covers_the_unstated_values_on_the_thesis_suites_160_trials():
    spec = sweep.load_sweep("sensitivity", check_launch=False)
    assert len(spec["points"]) == spec["samples"]
    for p in spec["points"]:
        assert len(p.trials) == 160 and not {t.sim for t in p.trials} & set(ablations(p.suite))
        assert dict(p.trials[0].launch_extra) == {"obstacles": "ghost", "ca_planar": "true", "start_z": "0.04"}
        assert set(p.node_params) == {"sim_input", "sc", "ca", "blend"}  # node names of sim.launch
        far = p.node_params["sc"]["profiles"]["not_attracted"]
        assert 1.0 <= far["m_far"] <= 4.0 < far["m_close"] <= 12.0
        assert 3000 <= p.node_params["ca"]["u_scale"] <= 30000
    again = sweep.load_sweep("sensitivity", check_launch=False)
    assert [p.values for p in again["points"]] == [p.values for p in spec["points"]]  # seeded


def test_launch_info_reads_which_node_loads_which_config_and_what_the_launch_sets():
    nodes, owned, args, via = sweep.launch_info(DEFAULT_LAUNCH)
    assert nodes["ur_control"] == "ur_control" and nodes["trial_supervisor"] == "trial_supervisor"
    assert all(config == node for config, node in nodes.items())  # one name per node: config/<node>.yaml
    assert {"profile", "wait_for_weights"} <= owned["sc"]
    assert "params" in args and "obstacles" in args and "ur_input" not in args  # value args are not the user's
    assert via["start_z"] == ("ur_control", "start_z") and via["ca_planar"] == ("ca", "planar")


def test_grid_is_every_combination_and_random_draws_stay_in_their_ranges():
    grid = sweep.sample_values({"a": [1, 2, 3], "b": ["x", "y"]}, "grid", 0, 0)
    assert len(grid) == 6 and {(v["a"], v["b"]) for v in grid} == {(a, b) for a in (1, 2, 3) for b in "xy"}
    params = {
        "u": {"uniform": [0.5, 1.0]},
        "l": {"log_uniform": [10.0, 1000.0]},
        "i": {"integers": [2, 4]},
        "c": ["p", "q"],
    }
    draws = sweep.sample_values(params, "random", 200, 3)
    assert all(
        0.5 <= d["u"] <= 1.0 and 10.0 <= d["l"] <= 1000.0 and d["i"] in (2, 3, 4) and d["c"] in "pq" for d in draws
    )
    assert {d["i"] for d in draws} == {2, 3, 4} and sum(d["l"] < 100 for d in draws) > 50  # log: a decade each
    assert draws == sweep.sample_values(params, "random", 200, 3) != sweep.sample_values(params, "random", 200, 4)
    assert sweep.sample_values(params, "random", 7, 3) == draws[:7]  # resizing a spec keeps its first points


def test_points_apply_worlds_suites_and_launch_arguments(tmp_path):
    spec = load(
        tmp_path,
        {
            "world": ["sim1_central"],
            "suite": ["thesis"],
            "launch/obstacles": ["ghost"],
            "sc/profiles/not_attracted/m_far": [3.0],
        },
        only={"sim": ["sim2"]},
    )
    (p,) = spec["points"]
    assert len(p.trials) == 30 and {t.world for t in p.trials} == {"sim1_central"}
    assert {dict(t.launch_extra)["obstacles"] for t in p.trials} == {"ghost"}  # the point's over the suite's
    assert p.node_params == {"sc": {"profiles": {"not_attracted": {"m_far": 3.0}}}}


@pytest.mark.parametrize(
    "parameters, message",
    [
        ({"sc/no_such_gain": [1.0]}, "sc/no_such_gain: no_such_gain = 1.0; allowed: no such parameter"),
        ({"blend/h": [0.5, 1.5]}, "blend/h: h = 1.5; allowed: a number in (0.0, 1.0]"),
        ({"warp/speed": [1]}, "warp/speed: no node config 'warp'"),
        ({"study/seed": [1]}, "no node of the launch loads config/study.yaml"),
        ({"sc/profile": ["always_attracted"]}, "sweep that argument instead"),
        ({"launch/arch": ["sc"]}, "the launch has no argument 'arch' a sweep may set"),
        ({"launch/start_z": [0.02]}, "launch/start_z: 0.02: a number in [0.0, 0.0] or a number in [0.04, 0.8] m"),
        ({"blend/timeout": [0.1]}, "sc/weights_wait (0.2 s) must be below blend/timeout (0.1 s)"),
        (
            {"sc/weights_wait": [0.24], "blend/timeout": [0.22, 0.3]},
            "sc/weights_wait=0.24, blend/timeout=0.22: sc/weights_wait (0.24 s) must be below blend/timeout (0.22 s)",
        ),
        ({"world": ["atlantis"]}, "no config/worlds/atlantis.yaml"),
        ({"blend/k": {"uniform": [1, 2]}}, "ranges need sampling: random"),
    ],
)
def test_a_bad_parameter_is_named_with_what_is_allowed(tmp_path, parameters, message):
    with pytest.raises(sweep.SweepError) as e:
        load(tmp_path, parameters)
    assert message in str(e.value)


def test_a_random_ranges_ends_are_checked(tmp_path):
    with pytest.raises(sweep.SweepError, match=r"sim_input/speed: speed = 3.0; allowed: a number in \[0.0, 2.0\]"):
        load(tmp_path, {"sim_input/speed": {"uniform": [0.05, 3.0]}}, sampling="random", samples=3)
    with pytest.raises(sweep.SweepError, match="log_uniform needs lo > 0"):
        load(tmp_path, {"ca/u_scale": {"log_uniform": [0, 10]}}, sampling="random", samples=3)
    with pytest.raises(sweep.SweepError, match="random sampling needs an integer"):
        load(tmp_path, {"ca/u_scale": [1.0]}, sampling="random")


def test_launch_arguments_are_checked_by_the_launch_itself(tmp_path):
    with pytest.raises(sweep.SweepError, match="launch/ca_input=v_x: .*ca_input:=v_x: valid v_in, v_sc"):
        load(tmp_path, {"launch/ca_input": ["v_in", "v_x"]}, check_launch=True)


# --- the scheduler, with a stand-in batch ------------------------------------------------------------
def fake_batch(fail_always=(), fail_once=(), calls=None):
    """A run_batch stand-in: a trial's time grows with 1 / its point's sim_input/speed, Hybrid the fastest
    and SC Only the slowest (not the thesis's order)."""

    def run(trials, launch, timeout, record, node_params, declared, trial_engine):
        speed = node_params.get("sim_input", {}).get("speed", 0.1)
        out = []
        for t in trials:
            key = (speed, t.trial_id)
            calls.append(key)
            if key in fail_always or (key in fail_once and calls.count(key) == 1):
                out.append((result_row(t, error="roslaunch exited with 1"), {"trial_id": t.trial_id}))
            else:
                out.append(
                    (
                        result_row(
                            t,
                            {
                                "success": True,
                                "time_s": 0.4 / speed + SLOWER[t.arch],
                                "collisions": 0,
                                "direction_changes": 0,
                                "final_distance_m": 0.01,
                                "reason": "success",
                            },
                        ),
                        {"trial_id": t.trial_id},
                    )
                )
        return out, {"series/%s.json" % t.trial_id: b"{}" for t in trials}

    return run


SLOWER = {"hybrid": 0.0, "direct": 1.0, "sc": 2.0}


def smoke_sweep(tmp_path):
    return load(tmp_path, {"sim_input/speed": [0.1, 0.2]})


def test_a_change_during_the_run_makes_error_rows(tmp_path, monkeypatch):
    spec = smoke_sweep(tmp_path)
    calls = []
    batch = fake_batch(calls=calls)

    def edited_meanwhile(*args):
        with open(spec["path"], "a") as f:  # the spec is part of the sweep's provenance
            f.write("# edited while the first batch ran\n")
        return batch(*args)

    monkeypatch.setattr(sweep.runner, "declared_args", lambda launch: {"trials", "params", "provenance"})
    monkeypatch.setattr(sweep, "run_batch", edited_meanwhile)
    engine = LocalEngine(1)
    rows, _, failed = sweep.run_sweep(spec, engine, str(tmp_path / "out"), progress=False)
    engine.close()
    # every trial that ran after the edit has an error row (those still queued are not started: how many
    # depends on how soon the pool's thread takes the next batch), none is ok, all are named at the end
    assert 3 <= len(rows) == len(calls) <= 6 and len(failed) == len(rows)
    assert all(
        r["status"] == "error"
        and r["reason"].startswith("code or configuration changed during the run: ")
        and "t.yaml" in r["reason"]
        for r in rows
    )


def test_rows_per_point_a_failed_trial_is_retried_once_then_named_and_a_rerun_resumes(tmp_path, monkeypatch):
    spec = smoke_sweep(tmp_path)
    calls = []
    sc_trial = "smoke-sim1_central-sc-box1-e+0"
    monkeypatch.setattr(sweep.runner, "declared_args", lambda launch: {"trials", "params", "provenance"})
    monkeypatch.setattr(
        sweep, "run_batch", fake_batch(fail_always={(0.2, sc_trial)}, fail_once={(0.1, sc_trial)}, calls=calls)
    )
    engine = LocalEngine(2)
    rows, timings, failed = sweep.run_sweep(spec, engine, str(tmp_path / "out"), progress=False)
    engine.close()
    assert [(r["point"], r["trial_id"]) for r in failed] == [("p001", sc_trial)]
    assert calls.count((0.1, sc_trial)) == calls.count((0.2, sc_trial)) == 2  # retried once
    assert len(calls) == 8
    out = tmp_path / "out" / "t"
    with open(out / "sweep.csv") as f:
        table = list(csv.DictReader(f))
    assert tuple(table[0]) == ("point", "sim_input/speed") + COLUMNS
    assert [(r["point"], r["trial_id"]) for r in table] == [
        (p.id, t.trial_id) for p in spec["points"] for t in p.trials
    ]
    assert [r["status"] for r in table] == ["ok"] * 3 + ["error", "ok", "ok"]
    assert {r["sim_input/speed"] for r in table if r["point"] == "p001"} == {"0.2"}
    assert (out / "points" / "p000" / "series" / (sc_trial + ".json")).exists()
    assert yaml.safe_load((out / "points" / "p001" / "params.yaml").read_text())["params"] == {
        "sim_input": {"speed": 0.2}
    }
    (record,) = prov.load_records(str(out / "provenance")).values()
    assert record["context"]["engine"] == "local pool, 2 worker(s)"  # context: a resume with another engine is fine
    calls.clear()
    engine = LocalEngine(1)
    sweep.run_sweep(spec, engine, str(tmp_path / "out"), progress=False)
    engine.close()
    assert calls == [(0.2, sc_trial)] * 2  # only the failed trial runs again


def test_the_report_has_the_robustness_table_and_heatmaps(tmp_path, monkeypatch):
    spec = load(tmp_path, {"sim_input/speed": [0.1, 0.2], "blend/k": [5.0, 10.0]})
    monkeypatch.setattr(sweep.runner, "declared_args", lambda launch: {"trials", "params", "provenance"})
    monkeypatch.setattr(sweep, "run_batch", fake_batch(calls=[]))
    engine = LocalEngine(1)
    sweep.run_sweep(spec, engine, str(tmp_path / "out"), progress=False, limit=3)
    engine.close()
    report = sweep_report.analyse(spec, str(tmp_path / "out"))
    text = open(report).read()
    assert "3 of 4 points complete (9 trials)" in text
    assert (
        "| Mean time over all simulated trials | SC Only fastest, Hybrid close to it, SC to CA slowest | 0 of 3 |"
        in text
    )
    assert "| sim3 failures, Hybrid | 0 of 10 (goals reached in time) | not measured |" in text
    assert (tmp_path / "out" / "t" / "figures" / "heat_sim_input_speed__blend_k.png").exists()


def test_a_points_protocol_reaches_the_findings_and_forced_verdicts_are_counted_apart(tmp_path, monkeypatch):
    point = sweep.load_sweep("sensitivity", check_launch=False)["points"][0]
    seen = []
    monkeypatch.setattr(sweep_report.thesis_findings, "compare", lambda *a: seen.append(a[-1]) or [])
    sweep_report.point_findings(point, [], str(tmp_path), {"findings": []})
    thesis = {"obstacles": "ghost", "ca_planar": "true", "start_z": "0.04"}
    assert seen == [{sim: thesis for sim in ("sim1", "sim2", "sim3", "sim4")}]
    verdicts = iter(
        [
            ("reproduced", "holds by construction of the protocol"),
            ("not reproduced", "holds by construction of the protocol"),
            ("not run", "not run"),
        ]
    )
    monkeypatch.setattr(sweep_report, "point_findings", lambda *a: [("a", "t", "m", v, "") for v in next(verdicts)])
    points = [(type("P", (), {"id": "p%d" % i, "values": {"x": i}})(), []) for i in range(3)]
    entries = sweep_report.robustness({}, points, str(tmp_path), data={"findings": []})
    assert [e[2:4] + e[6:] for e in entries] == [(1, 2, 0), (0, 0, 2)]
    assert entries[0][5] == [("p1", "x=1")]
    table = sweep_report.robustness_table(entries)
    assert "| a | t | 1 of 2 | 50 % | p1 (x=1) | — |" in table and "| a | t | not measured | — | — | 2 |" in table


def test_axis_bins_many_numbers_and_keeps_few_values():
    labels, index = sweep_report._axis([0.1, 0.2, 0.1])
    assert labels == ["0.1", "0.2"] and index == [0, 1, 0]
    labels, index = sweep_report._axis([i / 10 for i in range(20)])
    assert len(labels) == sweep_report.BINS and sorted(set(index)) == list(range(sweep_report.BINS))


# --- engines and the command line --------------------------------------------------------------------
def test_an_unreachable_address_is_named_before_anything_starts(tmp_path):
    with pytest.raises(EngineError, match="no Ray head answers there"):
        check_address("127.0.0.1:1")
    with pytest.raises(EngineError, match="expected auto or HOST:PORT"):
        check_address("somewhere")
    with pytest.raises(EngineError, match="needs --pool ray"):
        make_engine("local", 1, "auto")
    run = subprocess.run(
        [
            "rosrun",
            "hybrid_sa",
            "run_experiments",
            "sweep",
            "sweep_smoke",
            "--address",
            "127.0.0.1:1",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 2 and "no Ray head answers there" in run.stderr
    assert os.listdir(tmp_path) == []


def test_a_bad_spec_exits_non_zero_before_anything_starts(tmp_path):
    path = spec_file(tmp_path, {"ca/u_scale": [-1.0]})
    run = subprocess.run(
        ["rosrun", "hybrid_sa", "run_experiments", "sweep", path, "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 2 and "ca/u_scale: u_scale = -1.0; allowed: a number in [0.0, inf)" in run.stderr
    assert not (tmp_path / "out").exists()

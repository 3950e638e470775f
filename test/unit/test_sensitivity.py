"""Global sensitivity (hybrid_sa.campaigns.sensitivity, SALib) and derived passage worlds: the spec's checks before
anything starts (each must be able to fail), SALib's samples mapped to sweep points, the analysis on
synthetic outputs with a known answer, subsets' scaled findings, and a run on the local pool with a
stand-in batch (the real one: run_experiments sensitivity sensitivity_smoke)."""

import os

import numpy as np
import pytest
import yaml

from hybrid_sa.campaigns import derived_worlds, sensitivity, sweep
from hybrid_sa.campaigns import findings as thesis_findings
from hybrid_sa.campaigns.engines import LocalEngine

pytest.importorskip("SALib")


def spec_file(tmp_path, factors=None, **top):
    data = dict(
        {
            "name": "s",
            "method": "morris",
            "suite": "smoke",
            "trajectories": 2,
            "levels": 4,
            "seed": 3,
            "factors": factors
            or {
                "v": {"keys": ["sim_input/speed"], "uniform": [0.05, 0.15], "why": "test"},
                "k": {"keys": ["blend/k"], "log_uniform": [5.0, 20.0], "why": "test"},
            },
        },
        **top,
    )
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return str(path)


def load(tmp_path, factors=None, **top):
    return sensitivity.load_study(spec_file(tmp_path, factors, **top), check_launch=False, out_root=str(tmp_path / "o"))


# --- bad input, named before anything runs ---------------------------------------------------------------
@pytest.mark.parametrize(
    "top, message",
    [
        ({"method": "fast"}, "method: 'fast': offered by SALib, but this tool runs morris and sobol"),
        ({"method": "morriss"}, "method: 'morriss': SALib offers no such method"),
        ({"trajectories": 1}, "trajectories: 1; Morris needs an integer r >= 2"),
        ({"levels": 3}, "levels: 3; Morris needs an even integer"),
        ({"method": "sobol", "base_samples": 48}, "base_samples: 48; Sobol' needs N a power of 2 and >= 16"),
        ({"method": "sobol", "base_samples": 8}, "base_samples: 8; Sobol' needs N a power of 2 and >= 16"),
    ],
)
def test_a_method_salib_lacks_or_too_few_samples_is_refused(tmp_path, top, message):
    with pytest.raises(sensitivity.StudyError, match=message.replace("(", r"\(").replace(")", r"\)")):
        load(tmp_path, **top)


@pytest.mark.parametrize(
    "factors, message",
    [
        (
            {
                "r": {"keys": ["ca/inscribed_radius"], "uniform": [-0.01, 0.08], "why": "x"},
                "k": {"keys": ["blend/k"], "uniform": [5.0, 20.0], "why": "x"},
            },
            "ca/inscribed_radius: inscribed_radius = -0.01; allowed",
        ),
        (
            {
                "w": {"keys": ["geometry/passage_width"], "uniform": [0.16, 0.9], "why": "x"},
                "k": {"keys": ["blend/k"], "uniform": [5.0, 20.0], "why": "x"},
            },
            "geometry/passage_width = 0.9; allowed: a width in",
        ),
        (
            {
                "z": {"keys": ["launch/start_z"], "uniform": [0.04, 0.09]},
                "k": {"keys": ["blend/k"], "uniform": [5.0, 20.0], "why": "x"},
            },
            "factors.z: why: the range's basis",
        ),
        (
            {
                "n": {"keys": ["nonode/x"], "uniform": [0.0, 1.0], "why": "x"},
                "k": {"keys": ["blend/k"], "uniform": [20.0, 5.0], "why": "x"},
            },
            "factors.k: uniform: \\[20.0, 5.0\\]; expected \\[lo, hi\\] with lo < hi",
        ),
    ],
)
def test_a_range_outside_its_schema_or_misshapen_is_named(tmp_path, factors, message):
    with pytest.raises(sensitivity.StudyError, match=message):
        load(tmp_path, factors)


def test_the_command_line_exits_2_before_any_trial(tmp_path):
    path = spec_file(tmp_path, trajectories=1)
    assert sensitivity.main([path, "--out", str(tmp_path / "out"), "--pool", "local"]) == 2
    assert not (tmp_path / "out").exists()


# --- SALib's sample -> sweep points -------------------------------------------------------------------------
def test_morris_points_are_trajectories_of_one_factor_step_mapped_to_the_keys(tmp_path):
    factors = {
        "v": {"keys": ["sim_input/speed"], "uniform": [0.05, 0.15], "why": "x"},
        "u": {"keys": ["ca/u_scale"], "log_uniform": [3000.0, 30000.0], "why": "x"},
        "t": {"keys": ["ca/t_samples"], "integers": [10, 30], "why": "x"},
        "vr": {
            "keys": ["ca/v_min", "ca/v_max"],
            "values": [
                {"ca/v_min": [-0.15, -0.15], "ca/v_max": [0.15, 0.15]},
                {"ca/v_min": [-0.3, -0.3], "ca/v_max": [0.3, 0.3]},
            ],
            "why": "x",
        },
        "po": {
            "keys": ["trial_supervisor/pick_offset", "goal_detector/pick_offset"],
            "uniform": [0.02, 0.08],
            "why": "x",
        },
    }
    spec = load(tmp_path, factors, trajectories=3)
    points = spec["points"]
    assert len(points) == 3 * (5 + 1) and points[0].id == "p0000"
    for p in points:
        v = p.values
        assert 0.05 <= v["sim_input/speed"] <= 0.15 and 3000 <= v["ca/u_scale"] <= 30000
        assert isinstance(v["ca/t_samples"], int) and 10 <= v["ca/t_samples"] <= 30
        assert v["ca/v_min"] == [-x for x in v["ca/v_max"]]
        assert v["trial_supervisor/pick_offset"] == v["goal_detector/pick_offset"]
        assert p.node_params["trial_supervisor"]["pick_offset"] == v["trial_supervisor/pick_offset"]
        assert p.node_params["goal_detector"]["pick_offset"] == v["goal_detector/pick_offset"]
    for k in range(3):  # within a trajectory, consecutive points differ in exactly one factor
        block = [sensitivity.factor_values(spec["factor_list"], p.values) for p in points[6 * k : 6 * k + 6]]
        for a, b in zip(block, block[1:]):
            assert sum(a[n] != b[n] for n in a) == 1
    again = load(tmp_path, factors, trajectories=3)
    assert [p.values for p in again["points"]] == [p.values for p in points]  # seeded


def test_sobol_points_come_in_blocks_of_factors_plus_two(tmp_path):
    spec = load(tmp_path, method="sobol", base_samples=16)
    assert len(spec["points"]) == 16 * (2 + 2) and sensitivity.block_size(spec) == 4


def test_the_passage_width_makes_derived_worlds_of_the_passage_worlds_only(tmp_path):
    factors = {
        "w": {"keys": ["geometry/passage_width"], "uniform": [0.16, 0.26], "why": "x"},
        "k": {"keys": ["blend/k"], "uniform": [5.0, 20.0], "why": "x"},
    }
    spec = load(tmp_path, factors, suite="thesis", only={"sim": ["sim1", "sim3"], "arch": ["hybrid"]})
    p = spec["points"][0]
    worlds = {t.world for t in p.trials}
    width = p.values["geometry/passage_width"]
    derived = [w for w in worlds if derived_worlds.is_derived(w)]
    assert {derived_worlds.source_world(w) for w in worlds} == {"sim1_central", "sim1_side", "sim3"}
    assert derived == [
        os.path.join(str(tmp_path / "o"), "s", "worlds", derived_worlds.derived_name("sim3", width) + ".yaml")
    ]
    record = sweep.sweep_provenance(spec)  # hashes the base world, not the derived file
    assert any(k.endswith("worlds/sim3.yaml") for k in record["files"]) and not any("__w" in k for k in record["files"])


@pytest.mark.parametrize("base, width", [("sim3", 0.16), ("sim3", 0.26), ("sim4", 0.20), ("sim4_mirror", 0.24)])
def test_a_derived_world_has_its_gaps_at_the_width_on_the_same_centre_lines(base, width):
    from hybrid_sa.protocol.world import load_world

    for world in (derived_worlds.at_width(base, width), load_world(base)):
        pieces = sorted(
            (o["position"][1] - o["size"][1] / 2, o["position"][1] + o["size"][1] / 2) for o in world["obstacles"]
        )
        gaps = [(a[1], b[0]) for a, b in zip(pieces, pieces[1:])]
        if world["name"] == base:
            centres = [(lo + hi) / 2 for lo, hi in gaps]
            assert np.allclose([hi - lo for lo, hi in gaps], 0.20)
        else:
            assert np.allclose([hi - lo for lo, hi in gaps], width)
            got = [(lo + hi) / 2 for lo, hi in gaps]
        assert pieces[0][0] == pytest.approx(-0.60) and pieces[-1][1] == pytest.approx(0.60)
    assert np.allclose(got, centres)
    with pytest.raises(ValueError, match="wall piece block_center would be"):
        derived_worlds.at_width("sim4", 0.48)
    with pytest.raises(ValueError, match="has no passages"):
        derived_worlds.at_width("sim1_central", 0.2)


# --- the analysis on synthetic outputs ----------------------------------------------------------------------
def synthetic(method, n):
    names = ["a", "b", "c", "d"]
    factors = [(x, ["k/%s" % x], "uniform", [0.0, 1.0], "x") for x in names]
    spec = {
        "method": method,
        "trajectories": n,
        "levels": 4,
        "base_samples": n,
        "seed": 5,
        "factor_list": factors,
        "problem": sensitivity.problem_of(factors),
    }
    X = sensitivity.salib_sample(spec, factors)
    return spec, X


@pytest.mark.parametrize("method, n", [("morris", 20), ("sobol", 256)])
def test_an_output_of_one_factor_gets_the_largest_index_and_the_others_none(method, n):
    spec, X = synthetic(method, n)
    Y = np.column_stack([3.0 * X[:, 1] ** 2, X[:, 2] + 0.1 * X[:, 0], np.ones(len(X))])
    rows = sensitivity.analyse_outputs(spec, X, Y, ["only_b", "mostly_c", "constant"])
    key = "mu_star" if method == "morris" else "ST"
    by = {(r["output"], r["factor"]): r[key] for r in rows}
    assert max("abcd", key=lambda f: by[("only_b", f)]) == "b"
    assert all(abs(by[("only_b", f)]) < 0.05 for f in "acd")
    assert max("abcd", key=lambda f: by[("mostly_c", f)]) == "c" and by[("mostly_c", "a")] > by[("mostly_c", "d")]
    assert all(by[("constant", f)] == 0 for f in "abcd")
    if method == "sobol":
        s1 = {r["factor"]: r["S1"] for r in rows if r["output"] == "only_b"}
        assert s1["b"] == pytest.approx(1.0, abs=0.1)
    assert sensitivity.influence(spec, rows)[0][0] in ("b", "c")


def test_an_output_with_a_gap_is_left_out_and_only_whole_trajectories_are_used():
    spec, X = synthetic("morris", 4)
    Y = np.column_stack([X[:, 0], X[:, 0]])
    Y[3, 1] = np.nan
    rows = sensitivity.analyse_outputs(spec, X, Y, ["whole", "gap"])
    assert {r["output"] for r in rows} == {"whole"}
    spec["points"] = [type("P", (), {"id": "p%04d" % i})() for i in range(len(X))]
    outputs = {"p%04d" % i: {} for i in range(len(X)) if i not in (6,)}  # trajectory 2 (rows 5-9) incomplete
    assert sensitivity.usable_rows(spec, outputs) == [0, 1, 2, 3, 4] + list(range(10, 20))
    spec["method"], spec["problem"] = "sobol", spec["problem"]
    outputs = {"p%04d" % i: {} for i in range(len(X)) if i != 7}  # blocks of 6: the second incomplete
    assert sensitivity.usable_rows(spec, outputs) == list(range(6))


def test_a_subset_scales_the_thesis_counts_and_the_tolerance():
    spec = sweep.load_sweep(
        os.path.join(os.path.dirname(__file__), "..", "..", "config", "experiments", "sensitivity.yaml"),
        check_launch=False,
    )
    point = spec["points"][0]
    point.trials = [t for t in point.trials if t.error_index in (-2, 0, 2)]
    data = sensitivity.subset_findings(thesis_findings.load_findings(), point)
    by = {f["finding"]: f for f in data["findings"]}
    assert by["sim3 failures, SC to CA"]["count"] == pytest.approx(9 * 0.6)
    assert by["sim3 failures, SC to CA"]["tolerance"] == pytest.approx(2 * 0.6)
    assert by["sim1: SC to CA conflicts"]["at_least"] == pytest.approx(10 * 0.6)
    ctx = {
        "rows": [
            {"sim": "sim3", "arch": "direct", "world": "sim3", "success": s, "trial_id": "t%d" % i}
            for i, s in enumerate([0] * 5 + [1])
        ],
        "tolerance": 2,
        "mechanisms": {},
    }
    assert thesis_findings.failures(ctx, "sim3", "direct", 5.4, tolerance=1.2)[1] is True
    ctx["rows"][1]["success"] = 1
    assert thesis_findings.failures(ctx, "sim3", "direct", 5.4, tolerance=1.2)[1] is False


# --- a run on the local pool with a stand-in batch ------------------------------------------------------------
def test_a_study_runs_through_the_sweep_resumes_and_reports(tmp_path, monkeypatch):
    calls = []

    def batch(trials, launch, timeout, record, node_params, declared, trial_engine, *world_files):
        speed = node_params["sim_input"]["speed"]
        out = []
        for t in trials:
            calls.append(t.trial_id)
            out.append(
                (
                    sweep.results.result_row(
                        t,
                        {
                            "success": speed > 0.1,
                            "time_s": 0.5 / speed,
                            "collisions": 0,
                            "direction_changes": 0,
                            "final_distance_m": 0.01,
                            "reason": "success" if speed > 0.1 else "timeout",
                        },
                    ),
                    {"trial_id": t.trial_id},
                )
            )
        return out, {"series/%s.json" % t.trial_id: b"{}" for t in trials}

    monkeypatch.setattr(sweep.runner, "declared_args", lambda launch: {"trials", "params", "provenance"})
    monkeypatch.setattr(sweep, "run_batch", batch)
    spec = load(tmp_path, trajectories=4, only={"arch": ["hybrid"]})
    engine = LocalEngine(1)
    sweep.run_sweep(spec, engine, str(tmp_path / "o"), progress=False, limit=6)  # 2 of 4 trajectories
    engine.close()
    assert len(calls) == 6
    report = sensitivity.analyse(spec, str(tmp_path / "o"))
    text = open(report).read()
    assert "6 of 12 points complete, 6 used (whole trajectories)" in text
    rows = list(__import__("csv").DictReader(open(tmp_path / "o" / "s" / "indices.csv")))
    best = max((r for r in rows if r["output"] == "success: hybrid smoke"), key=lambda r: float(r["mu_star"]))
    assert best["factor"] == "v"  # success depends on the speed only
    assert (tmp_path / "o" / "s" / "figures" / "morris_success.png").exists()
    engine = LocalEngine(1)
    sweep.run_sweep(spec, engine, str(tmp_path / "o"), progress=False)  # resumes: only the other 6
    engine.close()
    assert len(calls) == 12


def test_a_finding_is_robust_hinges_or_rarely_holds_by_its_share_of_points():
    assert [sensitivity.robustness(s) for s in (1.0, 0.95, 0.5, 0.05, 0.0)] == [
        "holds at every point",
        "robust",
        "hinges",
        "rarely holds",
        "never holds",
    ]
    spec, X = synthetic("morris", 20)
    Y = np.column_stack([(X[:, 1] > 0.5).astype(float), np.ones(len(X))])
    rows = sensitivity.analyse_outputs(spec, X, Y, ["finding: b high", "finding: always"])
    table = {i: {"finding: b high": Y[i, 0], "finding: always": 1.0} for i in range(len(X))}
    by = {f: (share, word, tops) for f, share, _, word, tops in sensitivity.finding_rows(spec, table, rows)}
    assert by["always"][:3] == (1.0, "holds at every point", "none")
    assert by["b high"][1] == "hinges" and by["b high"][2].startswith("b ")


def test_fresh_keeps_the_derived_worlds_the_specs_points_run_in(tmp_path, monkeypatch):
    """--fresh moves the old results folder aside; the derived worlds the spec's load wrote there stay."""
    factors = {
        "w": {"keys": ["geometry/passage_width"], "uniform": [0.16, 0.26], "why": "x"},
        "k": {"keys": ["blend/k"], "uniform": [5.0, 20.0], "why": "x"},
    }
    spec = load(
        tmp_path,
        factors,
        suite="thesis",
        only={"sim": ["sim3"], "arch": ["hybrid"], "goal": ["box0"], "error_index": [2]},
    )
    worlds = {t.world for p in spec["points"] for t in p.trials}
    ran = []

    def batch(trials, *args):
        ran.extend(os.path.exists(t.world) for t in trials)
        return [(sweep.results.result_row(t, error="stand-in"), {"trial_id": t.trial_id}) for t in trials], {}

    monkeypatch.setattr(sweep, "run_batch", batch)
    from hybrid_sa.sim import world_check

    monkeypatch.setattr(world_check, "refuse_unfit", lambda args: None)
    engine = LocalEngine(1)
    sweep.run_sweep(spec, engine, str(tmp_path / "o"), progress=False, fresh=True, limit=1)
    engine.close()
    assert ran and all(ran) and all(os.path.exists(w) for w in worlds)


def test_the_points_where_every_judged_finding_holds_are_counted():
    table = {
        "p0": {"finding: a": 1.0, "finding: b": 1.0, "success: x": 0.2},
        "p1": {"finding: a": 1.0, "finding: b": 0.0},
        "p2": {"finding: a": 1.0, "finding: b": float("nan")},
    }
    assert sensitivity.all_hold_line(table) == "2 of the 3 points (p0, p2); the most at one point: 2 of 2 (p0)"
    assert sensitivity.all_hold_line({"p0": {"success: x": 1.0}}) == "no point judges a finding"


def test_a_count_no_whole_number_of_the_subsets_trials_can_match_is_not_judged():
    spec = sweep.load_sweep(
        os.path.join(os.path.dirname(__file__), "..", "..", "config", "experiments", "sensitivity.yaml"),
        check_launch=False,
    )
    point = spec["points"][0]
    every = list(point.trials)
    point.trials = [t for t in every if t.goal == "box0" and t.error_index == 2]  # one trial a cell
    one = sensitivity.subset_findings(thesis_findings.load_findings(), point)
    assert "sim4 failures, Hybrid" in one["unjudgeable"]  # 3 of 10 -> 0.3 +- 0.2
    assert "sim4 failures, Hybrid" not in {f["finding"] for f in one["findings"]}
    assert "sim3 failures, SC to CA" not in one["unjudgeable"]  # 9 of 10 -> 0.9 +- 0.2: 1 fits
    point.trials = [t for t in every if t.error_index in (-2, 0, 2)]
    assert sensitivity.subset_findings(thesis_findings.load_findings(), point)["unjudgeable"] == []

"""Calibration (hybrid_sa.campaigns.calibration, Optuna): the spec's checks before anything starts, Optuna's params
mapped to sweep points, and the search on the local pool with a stand-in batch: told objectives, the best
validated on held-out trials (mirrored worlds), resume from the RDB storage, the report labelled calibration."""

import os

import pytest
import yaml

from hybrid_sa.campaigns import calibration, sweep
from hybrid_sa.campaigns.engines import LocalEngine

pytest.importorskip("optuna")
pytest.importorskip("SALib")

FACTORS = {
    "v": {"keys": ["sim_input/speed"], "uniform": [0.05, 0.15], "why": "x"},
    "w": {"keys": ["geometry/passage_width"], "uniform": [0.16, 0.26], "why": "x"},
    "s": {"keys": ["ca/samples"], "values": [[11, 11], [21, 21]], "why": "x"},
}


def spec_file(tmp_path, **top):
    data = dict(
        {
            "name": "cal",
            "suite": "thesis",
            "factors": FACTORS,
            "search": {"sim": ["sim3"], "arch": ["hybrid"], "goal": ["box1"], "error_index": [0]},
            "validate": {
                "other": {"only": {"sim": ["sim3"], "arch": ["hybrid"], "goal": ["box1"], "error_index": [-2]}},
                "mirrored": {
                    "only": {"sim": ["sim3"], "arch": ["hybrid"], "goal": ["box1"], "error_index": [0]},
                    "worlds": {"sim3": "sim3_mirror"},
                },
            },
            "trials": 4,
            "parallel": 2,
            "top": 1,
            "seed": 7,
            "objective": {"findings": ["sim3 failures, Hybrid"]},
        },
        **top,
    )
    path = tmp_path / "cal.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return str(path)


def load(tmp_path, **top):
    return calibration.load_calibration(spec_file(tmp_path, **top), check_launch=False, out_root=str(tmp_path / "o"))


def test_an_objective_naming_an_unknown_finding_is_refused_naming_it(tmp_path):
    with pytest.raises(calibration.CalibrationError, match="objective names an unknown finding: 'sim5 failures'"):
        load(tmp_path, objective={"findings": ["sim3 failures, Hybrid", "sim5 failures"]})
    assert (
        calibration.main(
            [spec_file(tmp_path, objective={"findings": ["nope"]}), "--out", str(tmp_path / "out"), "--pool", "local"]
        )
        == 2
    )
    assert not (tmp_path / "out").exists()


def test_a_range_outside_its_schema_and_a_bad_selection_are_refused(tmp_path):
    bad = dict(FACTORS, r={"keys": ["ca/inscribed_radius"], "uniform": [0.06, 0.9], "why": "x"})
    with pytest.raises(calibration.CalibrationError, match="ca/inscribed_radius: inscribed_radius = 0.9"):
        load(tmp_path, factors=bad)
    with pytest.raises(calibration.CalibrationError, match="error_index"):
        load(tmp_path, search={"error_index": [7]})
    with pytest.raises(calibration.CalibrationError, match="no config/worlds/nowhere.yaml|nowhere"):
        load(tmp_path, validate={"m": {"only": {"sim": ["sim3"]}, "worlds": {"sim3": "nowhere"}}})


def test_optuna_params_map_to_the_sweep_keys(tmp_path):
    spec = load(tmp_path)
    dists = calibration.distributions(spec["factor_list"])
    assert dists["v"].low == 0.05 and dists["s"].choices == (0, 1)
    values = calibration.values_of(spec["factor_list"], {"v": 0.123456, "w": 0.2, "s": 1})
    assert values == {"sim_input/speed": 0.1235, "geometry/passage_width": 0.2, "ca/samples": [21, 21]}


def test_the_search_tells_resumes_and_validates_on_held_out_trials(tmp_path, monkeypatch):
    calls = []

    def batch(trials, launch, timeout, record, node_params, declared, trial_engine, *world_files):
        speed = node_params["sim_input"]["speed"]
        out = []
        for t in trials:
            calls.append((t.trial_id, speed))
            ok = speed > 0.1
            out.append(
                (
                    sweep.results.result_row(
                        t,
                        {
                            "success": ok,
                            "time_s": 0.5 / speed,
                            "collisions": 0,
                            "direction_changes": 0,
                            "final_distance_m": 0.01,
                            "reason": "success" if ok else "timeout",
                        },
                    ),
                    {"trial_id": t.trial_id},
                )
            )
        return out, {"series/%s.json" % t.trial_id: b"{}" for t in trials}

    monkeypatch.setattr(sweep.runner, "declared_args", lambda launch: {"trials", "params", "provenance"})
    monkeypatch.setattr(sweep, "run_batch", batch)
    spec = load(tmp_path)
    args = type(
        "A",
        (),
        dict(
            out=str(tmp_path / "o"), batch=10, timeout=60.0, no_progress=True, fresh=False, limit=None, engine="inproc"
        ),
    )()
    engine = LocalEngine(1)
    study, status = calibration.search(spec, args, engine)
    assert status is None and len(study.trials) == 4 and len(calls) == 4
    assert all(t.value is not None for t in study.trials)
    for t in study.trials:  # objective: 1 (Hybrid reaches, the thesis's 0 failures) when the speed > 0.1
        assert (t.value == 1.0) == (t.params["v"] > 0.1)
    assert os.path.exists(tmp_path / "o" / "cal" / "optuna.db")
    best = calibration.best_trials(study, 1)
    spec["points"] = calibration.validation_points(spec, best)
    assert {t.world.rsplit("/", 1)[-1].split("__w")[0] for p in spec["points"] for t in p.trials} == {
        "sim3",
        "sim3_mirror",
    }  # derived at the point's width from both
    sweep.run_sweep(spec, engine, args.out, progress=False)
    engine.close()
    assert len(calls) == 6
    text = open(calibration.report(spec, study, args.out)).read()
    assert text.startswith("# Calibration `cal`") and "**Calibration**" in text
    assert "c%04d other" % best[0].number in text and "c%04d mirrored" % best[0].number in text
    # a rerun with the same budget asks nothing new and runs nothing
    engine = LocalEngine(1)
    spec = load(tmp_path)
    study, status = calibration.search(spec, args, engine)
    engine.close()
    assert len(study.trials) == 4 and len(calls) == 6
    # --fresh moves the old study aside before the new one opens its database (it wrote into a moved one)
    engine = LocalEngine(1)
    spec = load(tmp_path)
    args.fresh = True
    study, status = calibration.search(spec, args, engine)
    engine.close()
    assert status is None and len(study.trials) == 4 and len(calls) == 10
    assert [p for p in os.listdir(tmp_path / "o") if p.startswith("cal.")]  # the old results kept

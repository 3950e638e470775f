"""A trial whose perception failed did not run (issue 30): its reason, its error row (never a time-out
or a failure of an architecture), one retry by the runner, and the refusal of a suite whose world is unfit."""

import json
import math
import os
import stat

import pytest
from world_variants import variant

from hybrid_sa.campaigns import runner
from hybrid_sa.campaigns.results import ok_rows, pending, result_row
from hybrid_sa.campaigns.suite import load_suite
from hybrid_sa.protocol.readiness import DID_NOT_RUN, not_run_reason
from hybrid_sa.sim.world_check import WorldUnfit

NOT_RUN = {
    "success": False,
    "time_s": 0.0,
    "collisions": 0,
    "direction_changes": 0,
    "final_distance_m": math.nan,
    "reason": not_run_reason(["/goals", "/octomap/projected_map"], 60.0),
    "wall": {},
}


def test_the_reason_names_the_limits_and_what_is_missing():
    reason = not_run_reason(["/goals", "/octomap/projected_map", "/x"], 60.0)
    assert reason.startswith(DID_NOT_RUN + ": perception not ready within 60 s wall (0 s sim")
    assert "/goals: no goal detected" in reason and "/octomap/projected_map: the map was not built" in reason
    assert reason.endswith("; /x")


def test_a_trial_that_did_not_run_is_an_error_row_and_in_no_table():
    trial = load_suite("smoke")["trials"][0]
    row = result_row(trial, NOT_RUN)
    assert row["status"] == "error" and row["reason"].startswith(DID_NOT_RUN)
    assert ok_rows([row]) == [] and pending([trial], [row]) == [trial]


def _fake_roslaunch(tmp_path, monkeypatch, results):
    """A stand-in roslaunch writing results[k] as its k-th launch's trial JSON (the last one from then on)."""
    fake = tmp_path / "bin" / "roslaunch"
    fake.parent.mkdir()
    lines = [
        "#!/bin/sh",
        'n=$(cat "$0.count" 2>/dev/null || echo 0); echo $((n + 1)) > "$0.count"',
        'echo "auto-starting new master"; echo "ROS_MASTER_URI=http://localhost:$2"',
        'for a in "$@"; do case "$a" in results:=*) out="${a#results:=}";; trial_name:=*) '
        'name="${a#trial_name:=}";; esac; done',
    ]
    for k, result in enumerate(results):
        (tmp_path / ("result%d.json" % k)).write_text(json.dumps(result))
        test = '[ "$n" -ge %d ]' % k if k == len(results) - 1 else '[ "$n" -eq %d ]' % k
        lines.append('%s && cp %s "$out/series/$name.json"' % (test, tmp_path / ("result%d.json" % k)))
    fake.write_text("\n".join(lines) + "\nexit 0\n")
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setenv("PATH", "%s:%s" % (fake.parent, os.environ["PATH"]))
    return str(fake) + ".count"


def test_the_runner_retries_a_trial_that_did_not_run_once(tmp_path, monkeypatch):
    done = dict(NOT_RUN, success=True, time_s=4.0, final_distance_m=0.01, reason="success")
    count = _fake_roslaunch(tmp_path, monkeypatch, [NOT_RUN, done])
    trial = load_suite("smoke")["trials"][0]
    [(row, _)] = runner.run_trials_retried([trial], str(tmp_path / "out"), runner.DEFAULT_LAUNCH, 60.0)
    assert (row["status"], row["reason"]) == ("ok", "success") and open(count).read().strip() == "2"


def test_twice_without_perception_stays_an_error_row(tmp_path, monkeypatch):
    count = _fake_roslaunch(tmp_path, monkeypatch, [NOT_RUN])
    trials = load_suite("smoke")["trials"][:1]
    [(row, _)] = runner.run_trials_retried(trials, str(tmp_path / "out"), runner.DEFAULT_LAUNCH, 60.0)
    assert row["status"] == "error" and row["reason"] == NOT_RUN["reason"]
    assert open(count).read().strip() == "2"  # one retry, no more


def test_a_suite_with_an_unfit_world_is_refused_before_any_launch(tmp_path, monkeypatch):
    count = _fake_roslaunch(tmp_path, monkeypatch, [NOT_RUN])
    world = variant("on_goal", str(tmp_path))
    suite_file = tmp_path / "mine.yaml"
    suite_file.write_text(
        "experiments:\n  - {sim: s, input: sim_tick, goals: [box0], errors: [0], worlds: {%s: [sc]}}\n" % world
    )
    with pytest.raises(WorldUnfit, match=r"obstacles\[2\]: post overlaps goals\[0\]"):
        runner.run_suite(load_suite(str(suite_file)), str(tmp_path / "out"), progress=False)
    assert not os.path.exists(count)

"""Provenance (ROS-free): records of code, config and versions, and the runner's resume rules on them
(a config change refuses a rerun before anything runs, the same state resumes, --fresh keeps the old
results, --allow-mixed is recorded and shown, an old trials.csv is refused, a change during a run
turns the trials finishing after it into error rows)."""

import json
import os
import shutil
import subprocess
import time

import pytest

from hybrid_sa.campaigns import runner
from hybrid_sa.campaigns.campaign import ProvenanceError
from hybrid_sa.campaigns.report import analyse
from hybrid_sa.campaigns.results import (
    COLUMNS,
    read_results,
    result_row,
    run_provenance,
    write_trials_csv,
)
from hybrid_sa.campaigns.run_experiments import main
from hybrid_sa.campaigns.runner import DEFAULT_LAUNCH, run_suite
from hybrid_sa.campaigns.suite import load_suite, parse_only
from hybrid_sa.protocol import provenance as prov

GIT = ["git", "-c", "user.email=test@example.org", "-c", "user.name=test"]


def _tree(root, files):
    for rel, text in files.items():
        path = os.path.join(root, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            f.write(text)


def _git_tree(root):
    _tree(root, {"config/ca.yaml": "c_scale: 1.0\n", "src/hybrid_sa/x.py": "X = 1\n", ".gitignore": "results/\n"})
    for cmd in (["init", "-q"], ["add", "-A"], ["commit", "-qm", "start"]):
        subprocess.run(GIT + ["-C", str(root)] + cmd, check=True)
    return subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()


def test_git_state_names_changed_and_untracked_files_but_not_ignored_ones(tmp_path):
    if shutil.which("git") is None:
        pytest.fail("git not on PATH")
    commit = _git_tree(tmp_path)
    root = str(tmp_path)
    assert prov.code_state(root) == {"commit": commit, "dirty": False, "diff_sha256": "", "changes": {}}
    _tree(root, {"config/ca.yaml": "c_scale: 2.0\n", "src/hybrid_sa/new.py": "Y = 2\n", "results/t.csv": "1\n"})
    dirty = prov.code_state(root)
    assert dirty["commit"] == commit and dirty["dirty"] is True
    assert sorted(dirty["changes"]) == ["config/ca.yaml", "src/hybrid_sa/new.py"]
    assert dirty["changes"]["config/ca.yaml"] == prov.sha256_file(os.path.join(root, "config/ca.yaml"))
    assert prov.code_state(root)["diff_sha256"] == dirty["diff_sha256"]  # the same tree, the same hash
    _tree(root, {"src/hybrid_sa/new.py": "Y = 3\n"})
    again = prov.code_state(root)
    assert again["diff_sha256"] != dirty["diff_sha256"]
    assert prov.differences({"code": dirty}, {"code": again}) == ["uncommitted change to src/hybrid_sa/new.py: differs"]
    os.remove(os.path.join(root, "src/hybrid_sa/x.py"))
    assert prov.code_state(root)["changes"]["src/hybrid_sa/x.py"] == "deleted"


def test_without_git_the_source_is_hashed_and_nothing_crashes(tmp_path, monkeypatch):
    _tree(tmp_path, {"src/hybrid_sa/x.py": "X = 1\n", "src/hybrid_sa/__pycache__/x.pyc": "", "notes.txt": "n\n"})
    tarball = prov.code_state(str(tmp_path))  # no .git at all
    assert tarball["commit"] == tarball["dirty"] == prov.UNKNOWN
    assert list(tarball["source"]) == ["src/hybrid_sa/x.py"]
    _tree(tmp_path, {"src/hybrid_sa/x.py": "X = 2\n"})
    assert prov.differences({"code": tarball}, {"code": prov.code_state(str(tmp_path))}) == [
        "source file src/hybrid_sa/x.py: changed"
    ]
    if shutil.which("git"):  # unpacked inside another repository: that repository's commit is not ours
        _git_tree(tmp_path / "outer")
        _tree(tmp_path / "outer", {"pkg/src/a.py": "A = 1\n"})
        assert prov.code_state(str(tmp_path / "outer" / "pkg"))["commit"] == prov.UNKNOWN
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))  # no git, rosversion or dpkg-query
    prov.versions.cache_clear()
    try:
        assert prov.code_state(str(tmp_path))["commit"] == prov.UNKNOWN
        record = prov.make_record(prov.code_state(str(tmp_path)), {}, {})
        assert record["versions"]["ros"] == prov.UNKNOWN and record["versions"]["python"] != prov.UNKNOWN
    finally:
        prov.versions.cache_clear()


def test_differences_name_files_commit_and_versions_and_the_id_ignores_the_context(tmp_path):
    _tree(tmp_path, {"config/ca.yaml": "a: 1\n", "config/sc.yaml": "b: 1\n"})
    files = [str(tmp_path / "config/ca.yaml"), str(tmp_path / "config/sc.yaml")]
    code = {"commit": "a" * 40, "dirty": False, "diff_sha256": "", "changes": {}}
    old = prov.make_record(code, prov.file_hashes(files, str(tmp_path)), {"command": ["roslaunch", "x"]}, by="a")
    same = prov.make_record(code, prov.file_hashes(files, str(tmp_path)), {"command": ["roslaunch", "x"]}, by="b")
    assert same["id"] == old["id"] and len(old["id"]) == prov.ID_LENGTH and prov.differences(old, same) == []
    _tree(tmp_path, {"config/ca.yaml": "a: 2\n"})
    more = prov.file_hashes(files + [str(tmp_path / "w.yaml")], str(tmp_path))
    new = prov.make_record(dict(code, commit="b" * 40), more, {"command": ["roslaunch", "x"]})
    new["versions"] = dict(new["versions"], numpy="9.9")
    assert prov.differences(old, new) == [
        "config/ca.yaml: changed",
        "w.yaml: added",
        "commit: aaaaaaaaaa -> bbbbbbbbbb",
        "numpy: %s -> 9.9" % old["versions"]["numpy"],
    ]
    path = prov.save_record(str(tmp_path / "records"), old)
    assert prov.load_record(path) == old and prov.load_records(str(tmp_path / "records")) == {old["id"]: old}
    with open(path, "w") as f:
        json.dump(dict(old, files={}), f)  # edited: its id no longer describes it
    with pytest.raises(ValueError, match="does not match"):
        prov.load_record(path)


# --- the runner's resume rules ---------------------------------------------------------------------
def _suite(tmp_path, profile="not_attracted"):
    path = tmp_path / "mini.yaml"
    path.write_text(
        "name: mini\nexperiments:\n  - {sim: s, input: sim_periodic, sc_profile: %s, goals: [box1],\n"
        "     errors: [0, 1], worlds: {sim1_central: [sc, hybrid]}}\n" % profile
    )
    return load_suite(str(path))


def _finished(suite, record, out_root):
    """results/<suite>/ with a finished row of every trial, of the given provenance."""
    out_dir = os.path.join(out_root, suite["name"])
    os.makedirs(out_dir, exist_ok=True)
    rows = [
        dict(
            result_row(
                t,
                {
                    "success": True,
                    "time_s": 4.0,
                    "collisions": 0,
                    "direction_changes": 0,
                    "final_distance_m": 0.01,
                    "reason": "success",
                },
            ),
            provenance=record["id"],
        )
        for t in suite["trials"]
    ]
    write_trials_csv(os.path.join(out_dir, "trials.csv"), rows, suite["trials"])
    prov.save_record(os.path.join(out_dir, "provenance"), record)
    return out_dir


def test_same_code_and_config_resume_and_a_changed_config_value_refuses_before_running(tmp_path):
    suite = _suite(tmp_path)
    out_dir = _finished(suite, run_provenance(suite, DEFAULT_LAUNCH), str(tmp_path))
    csv_path = os.path.join(out_dir, "trials.csv")
    before = open(csv_path).read()
    rows, timings = run_suite(suite, str(tmp_path), progress=False)  # nothing pending: runs nothing
    assert timings == [] and len(rows) == 4 and open(csv_path).read() == before

    changed = _suite(tmp_path, profile="always_attracted")  # same trial ids, another configuration
    with pytest.raises(ProvenanceError) as err:
        run_suite(changed, str(tmp_path), progress=False)
    message = str(err.value)
    assert "4 row(s) of provenance %s" % rows[0]["provenance"] in message
    assert "%s: changed" % changed["path"] in message and "--fresh" in message and "--allow-mixed" in message
    assert "Nothing was run" in message and open(csv_path).read() == before
    assert not os.path.exists(os.path.join(out_dir, "logs"))

    run_suite(changed, str(tmp_path), progress=False, allow_mixed=True)  # explicit: recorded
    [note] = prov.mixed_notes(os.path.join(out_dir, "provenance"))
    assert note["next_to"] == {rows[0]["provenance"]: 4}
    assert note["added"] == run_provenance(changed, DEFAULT_LAUNCH)["id"]
    report = open(analyse("mini", str(tmp_path))).read()  # no row of the new provenance yet: not mixed
    assert "All 4 finished rows have provenance `%s`" % rows[0]["provenance"] in report


def test_fresh_moves_the_old_results_to_a_dated_directory(tmp_path):
    suite = _suite(tmp_path)
    out_dir = _finished(suite, run_provenance(suite, DEFAULT_LAUNCH), str(tmp_path))
    before = open(os.path.join(out_dir, "trials.csv")).read()
    nothing = parse_only(["trial_id=no-such-trial"])  # so that nothing runs after the move
    run_suite(_suite(tmp_path, profile="always_attracted"), str(tmp_path), only=nothing, progress=False, fresh=True)
    [kept] = [d for d in os.listdir(tmp_path) if d.startswith("mini.") and os.path.isdir(tmp_path / d)]
    assert len(kept) == len("mini.20261215-102335")
    assert open(tmp_path / kept / "trials.csv").read() == before
    assert os.listdir(tmp_path / kept / "provenance")  # its records went with it
    assert not os.path.exists(os.path.join(out_dir, "trials.csv"))


def test_a_trials_csv_without_provenance_is_refused_with_the_way_out(tmp_path):
    suite = _suite(tmp_path)
    out_dir = tmp_path / "mini"
    out_dir.mkdir()
    old_columns = [c for c in COLUMNS if c != "provenance"]
    lines = [",".join(old_columns)] + [
        ",".join({"trial_id": t.trial_id, "status": "ok"}.get(c, "1") for c in old_columns) for t in suite["trials"]
    ]
    (out_dir / "trials.csv").write_text("\n".join(lines) + "\n")
    for run in (lambda: run_suite(suite, str(tmp_path), progress=False), lambda: analyse("mini", str(tmp_path))):
        with pytest.raises(ProvenanceError, match="no provenance column.*--fresh"):
            run()
    assert main([str(tmp_path / "mini.yaml"), "--out", str(tmp_path), "--analyse-only"]) == 2


def test_a_change_during_the_run_makes_error_rows_and_stops(tmp_path, monkeypatch):
    suite = _suite(tmp_path)
    calls = []

    def trials_that_edit_the_suite(trials, out_dir, launch, wall_timeout, record, extra_args):
        if not calls:
            _suite(tmp_path, profile="always_attracted")  # someone edits the configuration mid-run
        else:  # hold the next trial until the runner has handled the first (it writes trials.csv then)
            deadline = time.monotonic() + 30.0
            while not os.path.exists(os.path.join(out_dir, "trials.csv")) and time.monotonic() < deadline:
                time.sleep(0.01)
        calls.append(trials)
        return [
            (
                result_row(
                    t,
                    {
                        "success": True,
                        "time_s": 4.0,
                        "collisions": 0,
                        "direction_changes": 0,
                        "final_distance_m": 0.01,
                        "reason": "success",
                    },
                ),
                {"trial_id": t.trial_id},
            )
            for t in trials
        ]

    monkeypatch.setattr(runner, "run_trials", trials_that_edit_the_suite)
    monkeypatch.setattr(runner, "declared_args", lambda launch: {"trials", "provenance"})
    rows, _ = run_suite(suite, str(tmp_path), progress=False, batch=1)
    assert rows and all(
        r["status"] == "error" and "changed during the run" in r["reason"] and suite["path"] in r["reason"]
        for r in rows
    )
    assert len(calls) == 2  # the one running when the change was seen ends; the others never start


def test_the_report_states_the_provenance_and_marks_mixed_tables(tmp_path):
    suite = _suite(tmp_path)
    first = run_provenance(suite, DEFAULT_LAUNCH)
    out_dir = _finished(suite, first, str(tmp_path))
    text = open(analyse("mini", str(tmp_path))).read()
    assert "All 4 finished rows have provenance `%s`" % first["id"] in text and "Mixed" not in text
    assert first["code"]["commit"][:10] in text and "numpy %s" % first["versions"]["numpy"] in text

    second = run_provenance(_suite(tmp_path, profile="always_attracted"), DEFAULT_LAUNCH)
    prov.save_record(os.path.join(out_dir, "provenance"), second)
    rows = read_results(out_dir)
    rows[-1]["provenance"] = second["id"]  # one row of the new configuration (hybrid, e+1)
    write_trials_csv(os.path.join(out_dir, "trials.csv"), rows, suite["trials"])
    text = open(analyse("mini", str(tmp_path))).read()
    assert "**Mixed provenance**" in text and "mixed without `--allow-mixed`" in text
    assert "%s: changed" % suite["path"] in text  # what differs
    assert "| s | Hybrid | 2 | 2 | 4.00 | 0 | %s (1), %s (1) |" % (first["id"], second["id"]) in text
    assert "| s | SC Only | 2 | 2 | 4.00 | 0 | %s (2) |" % first["id"] in text
    assert "*Mixed provenance: the normalised and paired times come from" in text
    prov.note_mixed(os.path.join(out_dir, "provenance"), second["id"], {first["id"]: 3})
    [note] = prov.mixed_notes(os.path.join(out_dir, "provenance"))
    assert "mixed explicitly with `--allow-mixed` (%s" % note["time"] in open(analyse("mini", str(tmp_path))).read()

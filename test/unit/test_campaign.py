"""The campaign base (hybrid_sa.campaigns.campaign): the results folder's provenance check, --fresh, rows, exit codes."""

import json
import os

import pytest

from hybrid_sa.campaigns.campaign import (
    INTERRUPTED,
    REFUSED,
    ProvenanceError,
    ResultsFolder,
    interrupted,
    refused,
    write_rows,
)
from hybrid_sa.protocol import provenance as prov


def record(tag):
    return prov.make_record({"commit": tag}, {}, {}, by="test")


def test_rows_of_another_provenance_are_refused_naming_only_the_options_the_campaign_offers(tmp_path):
    old, new = record("a"), record("b")
    folder = ResultsFolder(str(tmp_path), "sweep.csv", "sweep", options=("fresh",))
    folder.open(old, [])
    with pytest.raises(ProvenanceError) as e:
        folder.open(new, [{"status": "ok", "provenance": old["id"]}])
    text = str(e.value)
    assert "sweep.csv holds results of another provenance" in text and "Nothing was run" in text
    assert "--fresh" in text and "--allow-mixed" not in text
    assert not os.path.exists(os.path.join(str(tmp_path), "provenance", new["id"] + ".json"))


def test_allow_mixed_resumes_and_notes_it(tmp_path, capsys):
    old, new = record("a"), record("b")
    folder = ResultsFolder(str(tmp_path), "trials.csv", "run_experiments")
    folder.open(old, [])
    path = folder.open(new, [{"status": "ok", "provenance": old["id"]}], allow_mixed=True)
    assert os.path.exists(path)
    assert "--allow-mixed" in capsys.readouterr().err
    with open(os.path.join(str(tmp_path), "provenance", "mixed.json")) as f:
        assert json.load(f)


def test_fresh_moves_the_old_folder_aside(tmp_path, capsys):
    out = tmp_path / "suite"
    out.mkdir()
    (out / "trials.csv").write_text("trial_id\n")
    ResultsFolder(str(out), "trials.csv", "run_experiments").move_aside()
    assert not out.exists() and "--fresh: the old results are kept in" in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith("suite.")]


def test_rows_are_written_whole_in_the_columns_given(tmp_path):
    path = str(tmp_path / "rows.csv")
    write_rows(path, ("a", "b"), [{"a": 1, "b": 2, "c": 3}, {"a": 4}])
    assert open(path).read() == "a,b\n1,2\n4,\n" and not os.path.exists(path + ".tmp")


def test_exit_codes_and_their_lines(capsys):
    assert refused("sweep", "no such spec") == REFUSED == 2
    assert interrupted("sweep", "sweep.csv") == INTERRUPTED == 130
    err = capsys.readouterr().err
    assert "sweep: no such spec" in err and "the finished rows are in sweep.csv: a rerun resumes" in err

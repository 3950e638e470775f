"""trials.csv (one row a trial, in suite order) and the provenance of the rows it holds."""

import csv
import glob
import os

from hybrid_sa.campaigns.campaign import ProvenanceError, write_rows
from hybrid_sa.protocol import provenance as prov
from hybrid_sa.protocol.params import CONFIG_DIR
from hybrid_sa.protocol.world import world_path

RESULTS_DIR = os.path.join(os.path.dirname(CONFIG_DIR), "results")
COLUMNS = (
    "sim",
    "world",
    "arch",
    "input",
    "goal",
    "error_index",
    "success",
    "time_s",
    "collisions",
    "direction_changes",
    "final_distance_m",
    "sc_profile",
    "status",
    "reason",
    "trial_id",
    "provenance",
)
FINISHED = ("success", "timeout")  # the supervisor's reasons for a trial that ran to its end


def result_row(trial, result=None, error=None):
    """The trials.csv row of a trial from its supervisor's result dict, or an error row."""
    row = {
        "sim": trial.sim,
        "world": trial.world,
        "arch": trial.arch,
        "input": trial.input,
        "goal": trial.goal,
        "error_index": trial.error_index,
        "sc_profile": trial.sc_profile,
        "trial_id": trial.trial_id,
    }
    if result is None:
        row.update(
            success="",
            time_s="",
            collisions="",
            direction_changes="",
            final_distance_m="",
            status="error",
            reason=error or "no result",
        )
    else:
        finished = result["reason"] in FINISHED  # else the graph stalled: the trial did not really run
        row.update(
            success=int(bool(result["success"])),
            time_s="%.4f" % result["time_s"],
            collisions=int(result["collisions"]),
            direction_changes=int(result["direction_changes"]),
            final_distance_m="%.4f" % result["final_distance_m"],
            status="ok" if finished else "error",
            reason=result["reason"],
        )
    return row


def write_trials_csv(path, rows, trials):
    """Write rows in the suite's trial order (rows of trials not in the suite go last, by id)."""
    rank = {t.trial_id: k for k, t in enumerate(trials)}
    write_rows(path, COLUMNS, sorted(rows, key=lambda r: (rank.get(r["trial_id"], len(rank)), r["trial_id"])))


def read_trials_csv(path):
    """Rows of trials.csv as dicts ([] when the file does not exist)."""
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def read_timing_csv(path):
    """Rows of a timing.csv (the runner's per-trial timing) with its numbers as numbers, an empty cell None."""

    def value(text):
        for kind in (int, float):
            try:
                return kind(text)
            except ValueError:
                pass
        return text or None

    return [{k: v if k == "trial_id" else value(v) for k, v in row.items()} for row in read_trials_csv(path)]


def pending(trials, rows):
    """Trials without a finished row (status ok): these run; error rows are retried."""
    done = {r["trial_id"] for r in rows if r.get("status") == "ok"}
    return [t for t in trials if t.trial_id not in done]


def ok_rows(rows):
    """Finished rows with numeric fields converted."""
    out = []
    for r in rows:
        if r.get("status") != "ok":
            continue
        r = dict(r)
        r["error_index"] = int(r["error_index"])
        r["success"] = int(r["success"])
        r["collisions"] = int(r["collisions"])
        r["direction_changes"] = int(r["direction_changes"])
        r["time_s"] = float(r["time_s"])
        r["final_distance_m"] = float(r["final_distance_m"])
        out.append(r)
    return out


def launch_files(launch):
    """Files of a launch that go into the provenance: a path as given; for `hybrid_sa FILE` the package's
    launch/ files (it includes some of them); none for another package's (the record names it)."""
    if len(launch) == 1:
        return [os.path.abspath(launch[0])]
    if launch[0] == "hybrid_sa":
        return sorted(glob.glob(os.path.join(prov.PACKAGE_ROOT, "launch", "*.launch")))
    return []


def run_provenance(suite, launch, **context):
    """The provenance of a suite run, one record for all its trials: the code, every node YAML, the
    worlds of all the suite's trials, the suite file and the launch files. A change to any of them
    makes a new provenance for every row (a world changed for sim4 also refuses resuming sim1's rows):
    a table of one provenance then means one state of everything. Per trial the launch adds
    Trial.launch_args(), given by the row's columns and the suite file. Not in it: --jobs, --batch
    (test_runner_batch: same rows), --timeout and --bags (a passive recorder in lockstep); the
    record's context notes --bags."""
    worlds = sorted({t.world for t in suite["trials"]})
    files = prov.node_config_files() + [world_path(w) for w in worlds] + [suite["path"]] + launch_files(launch)
    return prov.make_record(
        prov.code_state(),
        prov.file_hashes(files),
        {
            "command": ["roslaunch"] + list(launch),
            "per_trial": "arch world input goal error sc_profile (Trial.launch_args)",
        },
        by="run_experiments",
        suite=suite["name"],
        **context,
    )


def read_results(out_dir):
    """Rows of <out_dir>/trials.csv; ProvenanceError for one without a provenance column (older version)."""
    rows = read_trials_csv(os.path.join(out_dir, "trials.csv"))
    if rows and "provenance" not in rows[0]:
        raise ProvenanceError(
            "%s has no provenance column: an older run_experiments wrote it, and nothing says which code and "
            "configuration produced its %d rows, so they are neither resumed nor analysed. Start over with "
            "--fresh: the old results stay, moved to %s.<date of that trials.csv>/."
            % (os.path.join(out_dir, "trials.csv"), len(rows), out_dir)
        )
    return rows


ROW_EXEMPT = ("provenance",)  # the run's record id (the engine is in its context)


def changed_columns(a, b):
    """[(column, a's text, b's text)] of two trials.csv rows of one trial, every column but ROW_EXEMPT."""
    columns = list(a) + [c for c in b if c not in a]  # a's order, as the CSV has them
    return [(c, a.get(c), b.get(c)) for c in columns if c not in ROW_EXEMPT and a.get(c) != b.get(c)]


def point_label(values):
    """A sweep point's values as one line: k=v, ..."""
    return ", ".join("%s=%s" % kv for kv in values.items())

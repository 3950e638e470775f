"""The base every campaign stands on (a suite, a sweep, the study; sensitivity and calibration run sweeps): its
results folder, --fresh and --allow-mixed, the provenance check before it resumes, its rows CSV, and the exit
codes and one-line errors of its command line.

A campaign's folder <out>/<name>/ holds its rows (trials.csv or sweep.csv, one row a trial, each naming its run's
provenance record) and provenance/ (the records). A run resumes only on rows of its own provenance: rows of
another are refused before anything runs (naming what changed), unless the campaign offers --allow-mixed and it
is given (noted in provenance/mixed.json, which the reports show); --fresh moves the old folder aside first.
"""

import csv
import os
import sys

from hybrid_sa.protocol import provenance as prov
from hybrid_sa.protocol.arguments import BAD_COMMAND_LINE

# Exit codes of every campaign command: trials that did not run are 1; a refused command line, configuration or
# results folder 2 (nothing ran); Ctrl-C 130 (the finished rows are kept: a rerun resumes).
OK, TRIALS_FAILED, REFUSED, INTERRUPTED = 0, 1, BAD_COMMAND_LINE, 130


class CampaignError(RuntimeError):
    """What a campaign refuses to run or analyse (exit REFUSED); the message says why and how to proceed."""


class ProvenanceError(CampaignError):
    """Results on disk this run must not resume or analyse as they are; the message says how to proceed."""


def refused(prog, error):
    """The command's one line for a refusal (stderr); REFUSED."""
    print("%s: %s" % (prog, error), file=sys.stderr)
    return REFUSED


def interrupted(prog, rows_file):
    """The command's line after Ctrl-C (stderr); INTERRUPTED."""
    print(
        "%s: interrupted; the launches are stopped, the finished rows are in %s: a rerun resumes" % (prog, rows_file),
        file=sys.stderr,
    )
    return INTERRUPTED


def write_rows(path, columns, rows):
    """A rows CSV written whole to a temporary file, then moved: a crash never leaves a truncated one."""
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, lineterminator="\n", extrasaction="ignore")
        w.writeheader()
        w.writerows({c: r.get(c, "") for c in columns} for r in rows)
    os.replace(tmp, path)


class ResultsFolder:
    """One campaign's folder: its rows file, provenance/ and the options it offers ("fresh", "allow_mixed")."""

    def __init__(self, path, rows_file, prog, options=("fresh", "allow_mixed")):
        self.path, self.rows_file, self.prog, self.options = path, rows_file, prog, options
        self.rows_path = os.path.join(path, rows_file)
        self.records = os.path.join(path, "provenance")

    def move_aside(self):
        """--fresh: the old folder moves to <path>.<its date>/ (said on stderr); the folder is then empty."""
        if os.path.exists(self.path):
            print("%s: --fresh: the old results are kept in %s" % (self.prog, prov.archive(self.path)), file=sys.stderr)

    def check_provenance(self, rows, current, allow_mixed=False):
        """Nothing when every finished row has the run's provenance; else ProvenanceError naming what changed and
        the options, or with allow_mixed a note in provenance/mixed.json."""
        counts = prov.foreign(rows, current["id"])
        if not counts:
            return
        lines = prov.conflict_lines(counts, prov.load_records(self.records), current)
        if allow_mixed:
            prov.note_mixed(self.records, current["id"], counts)
            print(
                "%s: --allow-mixed: this run (provenance %s) adds rows next to\n  %s"
                % (self.prog, current["id"], "\n  ".join(lines)),
                file=sys.stderr,
            )
            return
        ways = {
            "fresh": "  --fresh        start over; the old results stay, moved to %s.<date>/" % self.path,
            "allow_mixed": "  --allow-mixed  add this run's rows next to them (the report's header and tables say so)",
        }
        raise ProvenanceError(
            "%s holds results of another provenance than this run's (%s):\n  %s\nNothing was run. "
            "Either\n%s" % (self.rows_path, current["id"], "\n  ".join(lines), "\n".join(ways[o] for o in self.options))
        )

    def open(self, current, rows, allow_mixed=False):
        """The run's start once its rows are read: the provenance checked, its record saved; returns the record's path."""
        self.check_provenance(rows, current, allow_mixed)
        return prov.save_record(self.records, current)

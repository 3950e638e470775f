"""Both engines give the same trials: a suite run on the graph and in-process, rows and series compared.

`python3 -m hybrid_sa.campaigns.engine_check [SUITE] [--only KEY=V,..] [--jobs N] [--out DIR]` (make
engine-check; CI) runs the suite's selected trials once per engine into DIR/graph and DIR/inproc and
compares, trial by trial: the trials.csv row (every column but provenance: its id is the same, the record
names the engine), the per-tick series CSV byte for byte, and the series JSON but its wall-clock figures
and provenance. One graph-side race is named, not failed: the supervisor ends a trial without a
guarantee that ur/contacts of the deciding tick has arrived (contacts are events, not a per-tick
channel), so the last row's in_contact can be lower on the graph than in-process, and nothing else differ
(known_race; a contact that opens a collision episode at that tick would change the row: a difference).
`--compare GRAPH INPROC` compares two results folders of a suite already run instead.
`--publish` writes the verdict to docs/results/engines/<suite>.json and regenerates docs/engines.md's block
from every such file (hybrid_sa.campaigns.publish). Exit 0 when everything is equal, 1 with each difference
named, 2 when nothing to compare.
"""

import argparse
import csv
import json
import os
import sys
import time

from hybrid_sa.campaigns.pages import ENGINES_PUBLISHED
from hybrid_sa.campaigns.results import changed_columns

JSON_EXEMPT = ("wall", "provenance")  # wall-clock figures; the record (with the engine)


def read_rows(folder):
    with open(os.path.join(folder, "trials.csv"), newline="") as f:
        return {r["trial_id"]: r for r in csv.DictReader(f)}


def _read(path, mode="rb"):
    try:
        with open(path, mode) as f:
            return f.read()
    except FileNotFoundError:
        return None


def known_race(csv_g, csv_i):
    """Whether two series CSVs differ only in the last row's in_contact, lower on the graph (module docstring)."""
    lines_g, lines_i = csv_g.decode().splitlines(), csv_i.decode().splitlines()
    if len(lines_g) != len(lines_i) or len(lines_g) < 2 or lines_g[:-1] != lines_i[:-1]:
        return False
    header = lines_g[0].split(",")
    last_g, last_i = lines_g[-1].split(","), lines_i[-1].split(",")
    differ = [header[k] for k, (a, b) in enumerate(zip(last_g, last_i)) if a != b]
    if differ != ["in_contact"]:
        return False
    k = header.index("in_contact")
    return float(last_g[k]) < float(last_i[k])


def differences(graph_dir, inproc_dir, races=None):
    """[(trial id, what differs)] between two results folders of one suite (empty: equal); the trials whose
    series differ only by the known race are appended to `races` instead."""
    out = []
    rows_g, rows_i = read_rows(graph_dir), read_rows(inproc_dir)
    for trial in sorted(set(rows_g) | set(rows_i)):
        g, i = rows_g.get(trial), rows_i.get(trial)
        if g is None or i is None:
            out.append((trial, "row only on the %s engine" % ("graph" if i is None else "inproc")))
            continue
        out += [(trial, "column %s: graph %r, inproc %r" % (c, a, b)) for c, a, b in changed_columns(g, i)]
        if g.get("status") != "ok":
            out.append((trial, "did not run on the graph: %s" % g.get("reason")))
            continue
        series_g = os.path.join(graph_dir, "series", trial)
        series_i = os.path.join(inproc_dir, "series", trial)
        csv_g, csv_i = _read(series_g + ".csv"), _read(series_i + ".csv")
        if csv_g != csv_i:
            if csv_g is not None and csv_i is not None and known_race(csv_g, csv_i):
                if races is not None:
                    races.append(trial)
            else:
                out.append((trial, "series CSV %s" % _first_difference(csv_g, csv_i)))
        json_g, json_i = (_json(_read(p + ".json", "r")) for p in (series_g, series_i))
        for key in sorted(set(json_g) | set(json_i)):
            if key not in JSON_EXEMPT and json_g.get(key) != json_i.get(key):
                out.append((trial, "series JSON %s: graph %r, inproc %r" % (key, json_g.get(key), json_i.get(key))))
    return out


def _json(text):
    return json.loads(text) if text is not None else {}


def _first_difference(a, b):
    """Where two series CSVs first differ: missing, or the line and both texts."""
    if a is None or b is None:
        return "missing on the %s engine" % ("graph" if a is None else "inproc")
    lines_a, lines_b = a.decode().splitlines(), b.decode().splitlines()
    header = lines_a[0].split(",") if lines_a else []
    for n, (x, y) in enumerate(zip(lines_a, lines_b)):
        if x != y:
            cols = [header[k] for k, (u, v) in enumerate(zip(x.split(","), y.split(","))) if u != v and k < len(header)]
            return "line %d differs (columns %s)" % (n + 1, ", ".join(cols[:6]))
    return "lengths differ: %d vs %d lines" % (len(lines_a), len(lines_b))


def verdict(suite, graph_dir, inproc_dir, walls=None, jobs=None, notes=()):
    """The comparison of one suite's two runs as a record: trials, differences, provenance of each run, and
    notes on how the runs were made (e.g. trials rerun)."""
    rows = {"graph": read_rows(graph_dir), "inproc": read_rows(inproc_dir)}
    races = []
    found = differences(graph_dir, inproc_dir, races)
    return {
        "suite": suite,
        "trials": len(rows["graph"]),
        "ok": sum(r.get("status") == "ok" for r in rows["graph"].values()),
        "differences": ["%s: %s" % d for d in found],
        "known_races": races,
        "provenance": {e: sorted({r.get("provenance", "") for r in rows[e].values()}) for e in rows},
        "wall_s": walls,
        "jobs": jobs,
        "notes": list(notes),
    }


def publish(record, root="."):
    """docs/results/engines/<suite>.json, then docs/engines.md's generated block from every such record."""
    from hybrid_sa.campaigns.publish import write_docs

    folder = os.path.join(root, ENGINES_PUBLISHED)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, record["suite"] + ".json"), "w") as f:
        json.dump(record, f, indent=1, sort_keys=True)
        f.write("\n")
    write_docs(root, ("docs/engines.md",))


def main(argv=None):
    from hybrid_sa.campaigns.runner import interruptible, run_suite
    from hybrid_sa.campaigns.suite import load_suite, parse_only, select

    ap = argparse.ArgumentParser(prog="engine_check", description=__doc__.splitlines()[0])
    ap.add_argument("suite", nargs="?", default="engine_sample", help="name under config/experiments/ or a YAML path")
    ap.add_argument("--only", action="append", default=[], metavar="KEY=V1,V2")
    ap.add_argument("--jobs", "-j", type=int, default=2)
    ap.add_argument("--out", default=os.path.join("results", "engine_check"))
    ap.add_argument(
        "--compare",
        nargs=2,
        metavar=("GRAPH_DIR", "INPROC_DIR"),
        help="compare these results folders of the suite instead of running it",
    )
    ap.add_argument("--publish", action="store_true", help="write docs/results/engines/<suite>.json, docs/engines.md")
    ap.add_argument("--note", action="append", default=[], help="a line on how the runs were made (published)")
    args = ap.parse_args(argv)
    suite = load_suite(args.suite)
    walls = None
    if args.compare:
        graph_dir, inproc_dir = args.compare
        if not all(os.path.exists(os.path.join(d, "trials.csv")) for d in args.compare):
            print("engine_check: --compare needs two folders with a trials.csv", file=sys.stderr)
            return 2
    else:
        only = parse_only(args.only)
        if not select(suite["trials"], only):
            print("engine_check: no trial of %s matches %s" % (suite["name"], args.only), file=sys.stderr)
            return 2
        interruptible()
        walls = {}
        for engine in ("graph", "inproc"):
            start = time.monotonic()
            run_suite(suite, os.path.join(args.out, engine), args.jobs, only, progress=False, fresh=True, engine=engine)
            walls[engine] = round(time.monotonic() - start, 1)
        graph_dir, inproc_dir = (os.path.join(args.out, e, suite["name"]) for e in ("graph", "inproc"))
    record = verdict(suite["name"], graph_dir, inproc_dir, walls, None if args.compare else args.jobs, args.note)
    for line in record["differences"]:
        print("engine_check: %s" % line)
    for trial in record["known_races"]:
        print(
            "engine_check: %s: the deciding tick's contact came late on the graph (its last in_contact only; "
            "a graph-side race, not a difference)" % trial
        )
    print(
        "engine_check: %d trial(s) of %s%s: %s"
        % (
            record["trials"],
            suite["name"],
            ", graph %.0f s, inproc %.0f s (%d jobs)" % (walls["graph"], walls["inproc"], args.jobs) if walls else "",
            "rows, series and results equal"
            if not record["differences"]
            else "%d difference(s)" % len(record["differences"]),
        )
    )
    if args.publish:
        publish(record)
    return 1 if record["differences"] else 0


if __name__ == "__main__":
    sys.exit(main())

"""Experiment runner of chapter 3 (ROS-free): suites, trials, trials.csv, analysis, figures, report.

A suite (config/experiments/<name>.yaml) lists simulations (sim1..sim4 in the thesis), each with an
input schedule, an SC profile and, per world, its architectures; every combination runs for each
goal and error index. A trial is one `roslaunch hybrid_sa sim.launch ...` in its own ROS master
(`roslaunch -p PORT`); workers run them in parallel. Results go under results/<suite>/:
trials.csv (one row a trial, in suite order, so the same suite gives the same file), series/
(per-trial time series and results from the trial supervisor), logs/, bags/ (optional),
figures/ and report.md. Analysis and figures read only trials.csv and series/.

Provenance (hybrid_sa.provenance): a run has one record (code, config files, launch, versions) in
provenance/<id>.json; each row's `provenance` column names it, and the trial's series JSON (and a
recorded bag's <stem>.provenance.json) holds it whole. A rerun resumes only where the finished rows
have the run's provenance, otherwise it stops before running anything and names what changed;
--fresh moves the old results to results/<suite>.<date>/, --allow-mixed resumes anyway, noted in
provenance/mixed.json. report.md states the provenance in its header; with rows of several, every
table and figure says which it mixes. A trials.csv without the column (an older version) is refused.

Statistics: times are min-max normalised per (sim, world, goal) across architectures (thesis 3.5,
Fig. 3.18); two architectures are compared on the trials both ran (same sim, world, goal, error)
with the Wilcoxon signed-rank test (scipy.stats.wilcoxon, two-sided): the trials are paired, and
times cut at the 20 s limit are far from normal.
"""
import argparse
import csv
import glob
import json
import math
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
import warnings
from collections import OrderedDict, defaultdict
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass

import numpy as np

from hybrid_sa import findings as thesis_findings
from hybrid_sa import provenance as prov
from hybrid_sa.mechanisms import VELOCITIES, mean_finite, mechanism_counts, mechanisms, planar_speed
from hybrid_sa.params import CONFIG_DIR, config_path, load_defaults, load_yaml
from hybrid_sa.trial import read_series_csv
from hybrid_sa.world import world_path

RESULTS_DIR = os.path.join(os.path.dirname(CONFIG_DIR), "results")
DEFAULT_LAUNCH = ("hybrid_sa", "sim.launch")
COLUMNS = ("sim", "world", "arch", "input", "goal", "error_index", "success", "time_s", "collisions",
           "direction_changes", "final_distance_m", "sc_profile", "status", "reason", "trial_id", "provenance")
ARCH_ORDER = ("none", "sc", "direct", "hybrid")
ARCH_LABELS = {"none": "No Assist", "sc": "SC Only", "direct": "SC to CA", "hybrid": "Hybrid"}
GOAL_COLOURS = {"box0": "tab:red", "box1": "tab:blue"}
TIMING_COLUMNS = ("trial_id", "launch_wall_s", "trials_in_launch", "startup_wall_s", "ticking_wall_s", "ticks",
                  "exit_code", "port", "port_retries")
FINISHED = ("success", "timeout")  # the supervisor's reasons for a trial that ran to its end
PAIRS = (("sc", "direct"), ("direct", "hybrid"), ("sc", "hybrid"))
PROTOCOL_SUITES = ("thesis", "physical")   # the two protocols, side by side in every report
FAILED_PANELS = 3                          # failed trials drawn per sim and architecture (mechanisms figure)


# --- suites and trials ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Trial:
    """One trial of a suite: what sim.launch is given."""
    sim: str
    world: str
    arch: str
    input: str
    goal: str
    error_index: int
    sc_profile: str
    launch_extra: tuple = ()   # ((name, value), ...): the suite's / experiment's launch_args

    @property
    def trial_id(self):
        """File-safe unique name, e.g. sim1-sim1_central-hybrid-box0-e+1."""
        return "%s-%s-%s-%s-e%+d" % (self.sim, self.world, self.arch, self.goal, self.error_index)

    def launch_args(self):
        """sim.launch arguments of this trial."""
        return ["arch:=" + self.arch, "world:=" + self.world, "input:=" + self.input, "goal:=" + self.goal,
                "error:=%d" % self.error_index, "sc_profile:=" + self.sc_profile] + [
                    "%s:=%s" % kv for kv in self.launch_extra]


def suite_path(name):
    """config/experiments/<name>.yaml, or name itself when it is a path to a YAML file."""
    return name if name.endswith((".yaml", ".yml")) else config_path("experiments", name + ".yaml")


def load_suite(name):
    """A suite as a dict with its `name` (the file stem unless set) and its expanded `trials`."""
    path = suite_path(name)
    suite = load_yaml(path)
    suite.setdefault("name", os.path.splitext(os.path.basename(path))[0])
    suite["path"] = os.path.abspath(path)
    suite["trials"] = expand_trials(suite)
    return suite


def launch_extra(suite, exp):
    """The experiment's launch_args over the suite's, as sorted (name, value) pairs (booleans lower case)."""
    args = dict(suite.get("launch_args") or {}, **(exp.get("launch_args") or {}))
    return tuple(sorted((k, str(v).lower() if isinstance(v, bool) else str(v)) for k, v in args.items()))


def ablations(suite):
    """{sim: the sim it is an ablation of} for the suite's experiments with ablation_of."""
    return {exp["sim"]: exp["ablation_of"] for exp in suite.get("experiments", []) if exp.get("ablation_of")}


def expand_trials(suite):
    """The suite's trials in a fixed order: sims, worlds, architectures, goals, error indices."""
    trials = []
    for exp in suite["experiments"]:
        goals = exp.get("goals", suite.get("goals", ["box0", "box1"]))
        errors = exp.get("errors", suite.get("errors", [-2, -1, 0, 1, 2]))
        extra = launch_extra(suite, exp)
        for world, archs in exp["worlds"].items():
            for arch in archs:
                if arch not in ARCH_ORDER:
                    raise ValueError("suite %s, %s/%s: unknown architecture %r (one of %s)"
                                     % (suite.get("name"), exp["sim"], world, arch, ", ".join(ARCH_ORDER)))
                for goal in goals:
                    for i in errors:
                        trials.append(Trial(exp["sim"], world, arch, exp["input"], goal, int(i),
                                            exp.get("sc_profile", "not_attracted"), extra))
    ids = [t.trial_id for t in trials]
    if len(set(ids)) != len(ids):
        raise ValueError("suite %s lists a trial twice" % suite.get("name"))
    return trials


def parse_only(specs):
    """--only key=v1,v2 ... -> {key: {v1, v2}}; keys are Trial fields or trial_id (a substring)."""
    fields = set(Trial.__dataclass_fields__) | {"trial_id"}
    out = {}
    for spec in specs or []:
        key, sep, values = spec.partition("=")
        if not sep or key not in fields:
            raise ValueError("--only %r: expected key=value[,value] with key one of %s" % (spec, ", ".join(sorted(fields))))
        out.setdefault(key, set()).update(values.split(","))
    return out


def select(trials, only):
    """Trials matching every --only key (any of its values; trial_id matches by substring)."""
    def keep(t):
        for key, values in only.items():
            if key == "trial_id":
                if not any(v in t.trial_id for v in values):
                    return False
            elif str(getattr(t, key)) not in values:
                return False
        return True
    return [t for t in trials if keep(t)]


# --- trials.csv ----------------------------------------------------------------------------------
def result_row(trial, result=None, error=None):
    """The trials.csv row of a trial from its supervisor's result dict, or an error row."""
    row = {"sim": trial.sim, "world": trial.world, "arch": trial.arch, "input": trial.input, "goal": trial.goal,
           "error_index": trial.error_index, "sc_profile": trial.sc_profile, "trial_id": trial.trial_id}
    if result is None:
        row.update(success="", time_s="", collisions="", direction_changes="", final_distance_m="",
                   status="error", reason=error or "no result")
    else:
        finished = result["reason"] in FINISHED  # else the graph stalled: the trial did not really run
        row.update(success=int(bool(result["success"])), time_s="%.4f" % result["time_s"],
                   collisions=int(result["collisions"]), direction_changes=int(result["direction_changes"]),
                   final_distance_m="%.4f" % result["final_distance_m"], status="ok" if finished else "error",
                   reason=result["reason"])
    return row


def write_trials_csv(path, rows, trials):
    """Write rows in the suite's trial order (rows of trials not in the suite go last, by id)."""
    rank = {t.trial_id: k for k, t in enumerate(trials)}
    ordered = sorted(rows, key=lambda r: (rank.get(r["trial_id"], len(rank)), r["trial_id"]))
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS, lineterminator="\n")
        w.writeheader()
        for r in ordered:
            w.writerow({c: r.get(c, "") for c in COLUMNS})
    os.replace(tmp, path)  # a crash mid-write never leaves a truncated trials.csv


def read_trials_csv(path):
    """Rows of trials.csv as dicts ([] when the file does not exist)."""
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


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


# --- provenance (hybrid_sa.provenance) ---------------------------------------------------------
class ProvenanceError(RuntimeError):
    """Results on disk this run must not resume or analyse as they are; the message says how to proceed."""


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
    return prov.make_record(prov.code_state(), prov.file_hashes(files),
                            {"command": ["roslaunch"] + list(launch),
                             "per_trial": "arch world input goal error sc_profile (Trial.launch_args)"},
                            by="run_experiments", suite=suite["name"], **context)


def read_results(out_dir):
    """Rows of <out_dir>/trials.csv; ProvenanceError for one without a provenance column (older version)."""
    rows = read_trials_csv(os.path.join(out_dir, "trials.csv"))
    if rows and "provenance" not in rows[0]:
        raise ProvenanceError(
            "%s has no provenance column: an older run_experiments wrote it, and nothing says which code and "
            "configuration produced its %d rows, so they are neither resumed nor analysed. Start over with "
            "--fresh: the old results stay, moved to %s.<date of that trials.csv>/."
            % (os.path.join(out_dir, "trials.csv"), len(rows), out_dir))
    return rows


def check_resume(out_dir, rows, current, allow_mixed=False):
    """Nothing to say when every finished row has the current provenance; else ProvenanceError naming what
    changed, or with allow_mixed a note in provenance/mixed.json (the report's header shows it)."""
    counts = prov.foreign(rows, current["id"])
    if not counts:
        return
    records_dir = os.path.join(out_dir, "provenance")
    lines = prov.conflict_lines(counts, prov.load_records(records_dir), current)
    if allow_mixed:
        prov.note_mixed(records_dir, current["id"], counts)
        print("run_experiments: --allow-mixed: this run (provenance %s) adds rows next to\n  %s"
              % (current["id"], "\n  ".join(lines)), file=sys.stderr)
        return
    raise ProvenanceError(
        "%s holds results of another provenance than this run's (%s):\n  %s\nNothing was run. Either\n"
        "  --fresh        start over; the old results stay, moved to %s.<date>/\n"
        "  --allow-mixed  add this run's rows next to them (the report's header and tables say so)"
        % (os.path.join(out_dir, "trials.csv"), current["id"], "\n  ".join(lines), out_dir))


# --- running trials ------------------------------------------------------------------------------
def ephemeral_ports(path="/proc/sys/net/ipv4/ip_local_port_range"):
    """(low, high) of the kernel's ephemeral port range (Linux's default when it cannot be read)."""
    try:
        with open(path) as f:
            low, high = (int(v) for v in f.read().split()[:2])
        return low, high
    except (OSError, ValueError):
        return 32768, 60999


def port_free(port):
    """Nothing is bound to port on any interface (a port in TIME_WAIT counts as taken)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind(("", port))
        except OSError:
            return False
    return True


class PortPool:
    """Master ports for concurrent trials: free when taken and never one another worker holds.

    (Two workers handed the same port would share one master: roslaunch -p joins a running one.)
    Ports come from below the kernel's ephemeral range, where no bind to port 0 lands (rostest's
    masters, every node's XML-RPC server), so another process taking one between this probe and
    roslaunch's own bind is rare; run_trials detects it and retries on another port (PORT_ATTEMPTS).
    Each pool starts at an offset from its process id, so concurrent runners start apart.
    """

    LOW = 20000

    def __init__(self, low=LOW):
        self.lock = threading.Lock()
        self.taken = set()
        self.low, self.high = low, max(low + 1000, ephemeral_ports()[0])
        self.next = self.low + (os.getpid() * 7) % (self.high - self.low)

    def acquire(self):
        with self.lock:
            for _ in range(self.high - self.low):
                port, self.next = self.next, self.low + (self.next + 1 - self.low) % (self.high - self.low)
                if port not in self.taken and port_free(port):
                    self.taken.add(port)
                    return port
        raise RuntimeError("no free port in [%d, %d)" % (self.low, self.high))

    def release(self, port):
        with self.lock:
            self.taken.discard(port)


PORTS = PortPool()
PORT_ATTEMPTS = 4   # launches of one batch before its trials are given up for a port problem
PORT_TROUBLE = ("is already in use", "could not contact master", "roscore cannot run")
OWN_MASTER = "auto-starting new master"   # roslaunch's line when it starts the master itself
MASTER_UP = "ROS_MASTER_URI="              # ... and once a master (its own or a running one) answers
RUNNING = set()  # roslaunch processes of this run: in their own sessions, so Ctrl-C must stop them here


def batches(trials, size):
    """Consecutive trials that can share one launch (same sim, world, arch, input, SC profile), <= size each."""
    out = []
    for t in trials:
        key = (t.sim, t.world, t.arch, t.input, t.sc_profile, t.launch_extra)
        if out and len(out[-1][1]) < size and out[-1][0] == key:
            out[-1][1].append(t)
        else:
            out.append((key, [t]))
    return [group for _, group in out]


def run_trials(trials, out_dir, launch=DEFAULT_LAUNCH, wall_timeout=120.0, record=False, extra_args=()):
    """Run trials of one batch in one launch with its own ROS master (the supervisor resets the world
    between them); returns [(row, timing)] in order. Never raises for a failed trial."""
    series_dir, log_dir = os.path.join(out_dir, "series"), os.path.join(out_dir, "logs")
    os.makedirs(series_dir, exist_ok=True)
    os.makedirs(log_dir, exist_ok=True)
    if record:
        os.makedirs(os.path.join(out_dir, "bags"), exist_ok=True)
    for t in trials:
        path = os.path.join(series_dir, t.trial_id + ".json")
        if os.path.exists(path):
            os.remove(path)  # a stale result must not pass for this run's
    first = trials[0]
    if len(trials) == 1:
        naming = ["trial_name:=" + first.trial_id]
    else:
        naming = ["trial_name:=%s-%s-%s" % (first.sim, first.world, first.arch),
                  "trials:=" + " ".join("%s:%d" % (t.goal, t.error_index) for t in trials)]
    args = (list(launch) + first.launch_args() + naming
            + ["results:=" + os.path.abspath(out_dir), "record:=" + ("true" if record else "false")] + list(extra_args))
    log_path = os.path.join(log_dir, first.trial_id + ".log")
    start = time.monotonic()
    timeout = wall_timeout * len(trials)
    for retries in range(PORT_ATTEMPTS):
        port = PORTS.acquire()
        with open(log_path, "w" if retries == 0 else "a") as log:
            code, timed_out, master = _launch(["roslaunch", "-p", str(port)] + args, log, log_path, timeout, env=dict(
                os.environ, ROS_MASTER_URI="http://localhost:%d" % port, ROS_HOSTNAME="localhost",
                ROS_LOG_DIR=os.path.abspath(os.path.join(log_dir, first.trial_id))))   # node logs with the trial
        PORTS.release(port)
        if master != "taken":
            break
        with open(log_path, "a") as log:
            log.write("run_experiments: port %d was not ours (another process bound it, or a master already "
                      "ran there); %s\n" % (port, "retrying on another" if retries + 1 < PORT_ATTEMPTS else "giving up"))
    wall = time.monotonic() - start
    if timed_out:
        why = "wall time-out after %.0f s (roslaunch killed)" % timeout
    else:
        why = "roslaunch exited with %s and no trial result: %s" % (code, last_problem(log_path))
    why += "; log: " + os.path.relpath(log_path, out_dir)
    out = []
    for t in trials:
        timing = {"trial_id": t.trial_id, "launch_wall_s": round(wall, 2), "trials_in_launch": len(trials),
                  "exit_code": code, "port": port, "port_retries": retries}
        path = os.path.join(series_dir, t.trial_id + ".json")
        if os.path.exists(path):
            with open(path) as f:
                result = json.load(f)
            timing.update(result.get("wall") or {})  # the supervisor's startup and ticking wall times
            out.append((result_row(t, result), timing))
        else:
            out.append((result_row(t, error=why), timing))
    return out


def _master_state(log_path, offset):
    """From the log after offset: 'own' once it shows the launch started the master it uses, 'taken'
    when the port was bound by another process or a master already ran there (roslaunch -p then joins
    it), None while it shows neither yet."""
    with open(log_path, errors="replace") as f:
        f.seek(offset)
        text = f.read()
    up = text.find(MASTER_UP)
    if up >= 0:
        return "own" if OWN_MASTER in text[:up] else "taken"
    return "taken" if any(k in text for k in PORT_TROUBLE) else None


def _launch(cmd, log, log_path, timeout, env):
    """Runs one roslaunch into log; returns (exit code, timed out, master state). A launch whose master
    is not its own is stopped at once: its nodes must not join another run's graph."""
    log.write("$ %s\n" % " ".join(cmd))
    log.flush()
    offset = log.tell()
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
    RUNNING.add(proc)
    deadline, master = time.monotonic() + timeout, None
    try:
        while True:
            try:
                code = proc.wait(timeout=0.5 if master is None else max(0.0, deadline - time.monotonic()))
                return code, False, master or _master_state(log_path, offset)
            except subprocess.TimeoutExpired:
                pass
            if master is None:
                master = _master_state(log_path, offset)
                if master == "taken":
                    return _stop(proc), False, master
            if time.monotonic() >= deadline:
                return _stop(proc), True, master
    finally:
        RUNNING.discard(proc)


def _stop(proc):
    """SIGINT the launch's process group (roslaunch shuts its nodes down), then SIGKILL."""
    for sig, wait in ((signal.SIGINT, 15.0), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            break
        try:
            return proc.wait(timeout=wait)
        except subprocess.TimeoutExpired:
            continue
    return proc.poll()


def last_problem(log_path, limit=200):
    """The most telling line of a trial log: the last error/died/Traceback-ish line, else the last line."""
    with open(log_path, errors="replace") as f:
        lines = [ln.strip() for ln in f if ln.strip()]
    keys = ("error", "died", "exception", "traceback", "cannot", "not found", "fatal")
    bad = [ln for ln in lines if any(k in ln.lower() for k in keys)]
    line = (bad or lines or ["(empty log)"])[-1]
    return line[:limit].replace(",", ";")


def declared_args(launch):
    """Names of the arguments a launch file declares (roslaunch --ros-args); empty if it cannot be read."""
    try:
        out = subprocess.run(["roslaunch", "--ros-args"] + list(launch), capture_output=True, text=True,
                             timeout=30).stdout
    except (OSError, subprocess.TimeoutExpired):
        return set()
    return set(re.findall(r"^\s+(\w+)(?: \(default|:)", out, flags=re.M))


def run_suite(suite, out_root=RESULTS_DIR, jobs=1, only=None, launch=None, wall_timeout=120.0,
              record=False, progress=True, batch=10, fresh=False, allow_mixed=False):
    """Run the suite's pending trials, up to `batch` per launch; returns (rows, timings of this run).

    Resumes only rows of this run's provenance (ProvenanceError before anything runs otherwise);
    fresh: the old results move to a dated directory first; allow_mixed: resume anyway, noted.
    Every row, series JSON and bag sidecar gets the run's provenance; if the code or configuration
    changes while trials run, the trials finishing from then on are error rows and the rest is not
    started."""
    out_dir = os.path.join(out_root, suite["name"])
    launch = tuple(launch or suite.get("launch") or DEFAULT_LAUNCH)
    if fresh and os.path.exists(out_dir):
        print("run_experiments: --fresh: the old results are kept in %s" % prov.archive(out_dir), file=sys.stderr)
    os.makedirs(out_dir, exist_ok=True)
    csv_path = os.path.join(out_dir, "trials.csv")
    trials = select(suite["trials"], only or {})
    stored = read_results(out_dir)
    current = run_provenance(suite, launch, bags=record)
    check_resume(out_dir, stored, current, allow_mixed)
    record_path = prov.save_record(os.path.join(out_dir, "provenance"), current)
    rows = {r["trial_id"]: r for r in stored}
    todo = pending(trials, stored)
    declared = declared_args(launch) if todo else set()
    if batch > 1 and todo and "trials" not in declared:
        print("run_experiments: %s declares no `trials` argument: one launch per trial" % " ".join(launch),
              file=sys.stderr)
        batch = 1
    extra = ["provenance:=" + os.path.abspath(record_path)] if "provenance" in declared else []
    timings, changed = [], None
    bar = _progress(len(todo), progress)
    pool = ThreadPoolExecutor(max_workers=max(1, jobs))
    futures = {pool.submit(run_trials, group, out_dir, launch, wall_timeout, record, extra): group
               for group in batches(todo, max(1, batch))}
    try:
        for fut in as_completed(futures):
            if fut.cancelled():
                continue
            group = futures[fut]
            try:
                results = fut.result()
            except Exception as e:  # a runner bug must still leave rows
                results = [(result_row(t, error="runner: %s: %s" % (type(e).__name__, e)), {"trial_id": t.trial_id})
                           for t in group]
            now = run_provenance(suite, launch) if changed is None else current
            if now["id"] != current["id"]:
                changed = prov.differences(current, now)
                for f in futures:
                    f.cancel()
                print("run_experiments: the code or configuration changed during the run (%s): trials finishing "
                      "from now on are error rows, the others are not started" % "; ".join(changed), file=sys.stderr)
            for row, timing in results:
                row["provenance"] = current["id"]
                series = os.path.join(out_dir, "series", row["trial_id"] + ".json")
                if os.path.exists(series):
                    prov.stamp_json(series, current)  # also when the launch did not take the record
                if changed:
                    row.update(status="error", reason="code or configuration changed during the run: "
                               + "; ".join(changed)[:300])
                rows[row["trial_id"]] = row  # written after every launch: an interrupted run resumes from here
                timings.append(timing)
                _append_timing(os.path.join(out_dir, "timing.csv"), timing)
            write_trials_csv(csv_path, list(rows.values()), suite["trials"])
            bar.set_postfix_str("%s %s" % (group[-1].trial_id, results[-1][0]["reason"][:24]), refresh=False)
            bar.update(len(group))
    except KeyboardInterrupt:
        for f in futures:
            f.cancel()
        for proc in list(RUNNING):
            _stop(proc)
        raise
    finally:
        pool.shutdown(wait=True)
        bar.close()
    return list(rows.values()), timings


def _append_timing(path, timing):
    new = not os.path.exists(path)
    with open(path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=TIMING_COLUMNS, extrasaction="ignore",
                           lineterminator="\n")
        if new:
            w.writeheader()
        w.writerow(timing)


def _progress(total, enabled):
    from tqdm import tqdm
    return tqdm(total=total, unit="trial", disable=not enabled, dynamic_ncols=True, smoothing=0.1)


# --- analysis ------------------------------------------------------------------------------------
def _archs(rows):
    present = {r["arch"] for r in rows}
    return [a for a in ARCH_ORDER if a in present]


def _unique(seq):
    return list(OrderedDict.fromkeys(seq))


def normalised_times(rows):
    """Adds time_norm: time min-max normalised per (sim, world, goal) over its architectures (Fig. 3.18)."""
    groups = defaultdict(list)
    for r in rows:
        groups[(r["sim"], r["world"], r["goal"])].append(r)
    out = []
    for r in rows:
        times = [g["time_s"] for g in groups[(r["sim"], r["world"], r["goal"])]]
        lo, hi = min(times), max(times)
        out.append(dict(r, time_norm=(r["time_s"] - lo) / (hi - lo) if hi > lo else 0.0))
    return out


def significance(rows, pairs=PAIRS):
    """Wilcoxon signed-rank tests (two-sided) of normalised times between architecture pairs.

    Paired on (sim, world, goal, error_index); all differences zero -> p = 1 (no evidence of a
    difference), fewer than one pair -> NaN.
    """
    from scipy import stats
    norm = normalised_times(rows)
    by_key = {(r["arch"], r["sim"], r["world"], r["goal"], r["error_index"]): r["time_norm"] for r in norm}
    out = []
    for a, b in pairs:
        keys = sorted(k[1:] for k in by_key if k[0] == a and (b,) + k[1:] in by_key)
        x = np.array([by_key[(a,) + k] for k in keys])
        y = np.array([by_key[(b,) + k] for k in keys])
        if len(keys) == 0:
            stat, p = math.nan, math.nan
        elif np.all(x == y):
            stat, p = 0.0, 1.0
        else:
            with warnings.catch_warnings():  # zeros and small n: scipy falls back to the normal approximation
                warnings.simplefilter("ignore", UserWarning)
                res = stats.wilcoxon(x, y, alternative="two-sided")
            stat, p = float(res.statistic), float(res.pvalue)
        out.append({"a": a, "b": b, "n": len(keys), "mean_a": float(np.mean(x)) if len(x) else math.nan,
                    "mean_b": float(np.mean(y)) if len(y) else math.nan, "statistic": stat, "p": p,
                    "test": "Wilcoxon signed-rank (two-sided), paired on sim/world/goal/error"})
    return out


def summary(rows):
    """Per (sim, world, arch, goal): trials, successes, time-outs, mean and std time, collisions, direction changes."""
    groups = OrderedDict()
    for r in sorted(rows, key=_order_key):
        groups.setdefault((r["sim"], r["world"], r["arch"], r["goal"]), []).append(r)
    out = []
    for (sim, world, arch, goal), g in groups.items():
        t = np.array([r["time_s"] for r in g])
        out.append({"sim": sim, "world": world, "arch": arch, "goal": goal, "n": len(g),
                    "successes": sum(r["success"] for r in g), "timeouts": sum(r["reason"] == "timeout" for r in g),
                    "time_mean": float(t.mean()), "time_std": float(t.std(ddof=0)), "provenance": _provenance_cell(g),
                    "collisions": sum(r["collisions"] for r in g),
                    "colliding_trials": sum(r["collisions"] > 0 for r in g),
                    "direction_changes": float(np.mean([r["direction_changes"] for r in g]))})
    return out


def _order_key(r):
    return (r["sim"], r["world"], ARCH_ORDER.index(r["arch"]) if r["arch"] in ARCH_ORDER else 9, r["goal"],
            r["error_index"])


def with_collision_split(rows, out_dir):
    """Rows with obstacle_collisions, gripper_obstacle_collisions (the gripper's own, what the thesis
    marks on the gripper's path, Fig. 3.5/3.7) and cube_collisions from each trial's JSON
    (collisions_by: episodes per "link group/body"); None where the JSON has no such breakdown."""
    from hybrid_sa.world import load_world
    goals, out = {}, []
    for r in rows:
        path = os.path.join(out_dir, "series", r["trial_id"] + ".json")
        by = None
        if os.path.exists(path):
            with open(path) as f:
                by = json.load(f).get("collisions_by")
        if by is None:
            out.append(dict(r, obstacle_collisions=None, gripper_obstacle_collisions=None, cube_collisions=None))
            continue
        if r["world"] not in goals:
            goals[r["world"]] = {g["id"] for g in load_world(r["world"])["goals"]}
        cubes = sum(n for pair, n in by.items() if pair.split("/", 1)[-1] in goals[r["world"]])
        gripper = sum(n for pair, n in by.items() if pair.startswith("gripper/") and pair[8:] not in goals[r["world"]])
        out.append(dict(r, obstacle_collisions=sum(by.values()) - cubes, gripper_obstacle_collisions=gripper,
                        cube_collisions=cubes))
    return out


def load_all_series(out_dir, rows):
    """trial_id -> series dict for the rows whose series CSV exists."""
    out = {}
    for r in rows:
        path = os.path.join(out_dir, "series", r["trial_id"] + ".csv")
        if os.path.exists(path):
            out[r["trial_id"]] = read_series_csv(path)
    return out


# --- figures (matplotlib's object API with the Agg canvas: no display, no global backend) --------
def _figure(nrows, ncols, width=3.2, height=3.0):
    from matplotlib.figure import Figure
    fig = Figure(figsize=(width * ncols, height * nrows), constrained_layout=True)
    axes = np.array(fig.subplots(nrows, ncols, squeeze=False))
    return fig, axes


def _draw_world(ax, world_name):
    """Obstacles (grey) and cubes (goal colours) seen from above: horizontal y (left = +y), vertical x."""
    from matplotlib.patches import Circle, Rectangle
    from hybrid_sa.world import load_world
    try:
        world = load_world(world_name)
    except (OSError, ValueError, KeyError):
        return
    for o in world["obstacles"]:
        x, y = o["position"][:2]
        if o["shape"] == "box":
            sx, sy = o["size"][:2]
            ax.add_patch(Rectangle((y - sy / 2, x - sx / 2), sy, sx, color="0.6", zorder=1))
        else:
            ax.add_patch(Circle((y, x), o["radius"], color="0.6", zorder=1))
    for g in world["goals"]:
        x, y = g["position"][:2]
        s = g["size"]
        ax.add_patch(Rectangle((y - s / 2, x - s / 2), s, s, fill=False, lw=1.5,
                               ec=GOAL_COLOURS.get(g["id"], "k"), zorder=2))


def _panels(rows, sim):
    """(world, arch) panels of one sim, in suite order."""
    g = [r for r in rows if r["sim"] == sim]
    return [(w, a) for w in _unique(r["world"] for r in g) for a in _archs([r for r in g if r["world"] == w])]


def _collision_ticks(s):
    return np.flatnonzero(np.nan_to_num(s.get("collision", np.zeros(0))) > 0)


def figure_trajectories(rows, series, sim, path):
    """Fig. 3.5/3.9/3.14/3.15: top-view paths per world and architecture, coloured by goal,
    a cross where a trial timed out, black squares at collisions."""
    panels = _panels(rows, sim)
    fig, axes = _figure(1, max(1, len(panels)))
    for ax, (world, arch) in zip(axes[0], panels):
        _draw_world(ax, world)
        for r in rows:
            s = series.get(r["trial_id"])
            if r["sim"] != sim or r["world"] != world or r["arch"] != arch or s is None or "x" not in s:
                continue
            colour = GOAL_COLOURS.get(r["goal"], "k")
            ax.plot(s["y"], s["x"], color=colour, lw=1, zorder=3)
            if not r["success"]:
                ax.plot(s["y"][-1], s["x"][-1], "x", color=colour, ms=8, mew=2, zorder=4)
            c = _collision_ticks(s)
            ax.plot(s["y"][c], s["x"][c], "ks", ms=4, zorder=5)
        ax.set_title("%s, %s" % (world, ARCH_LABELS.get(arch, arch)), fontsize=9)
        ax.set_aspect("equal")
        ax.invert_xaxis()
        ax.set_xlabel("y [m]")
        ax.set_ylabel("x [m]")
    fig.suptitle("%s: gripper paths (red box0, blue box1; x time-out, square collision)" % sim, fontsize=10)
    fig.savefig(path, dpi=110)


def _over_normalised_time(rows, series, sim, path, column, ylabel, title):
    panels = _panels(rows, sim)
    fig, axes = _figure(1, max(1, len(panels)), height=2.6)
    for ax, (world, arch) in zip(axes[0], panels):
        for r in rows:
            s = series.get(r["trial_id"])
            if r["sim"] != sim or r["world"] != world or r["arch"] != arch or s is None or column not in s:
                continue
            n = len(s[column])
            tau = np.linspace(0.0, 1.0, n) if n > 1 else np.zeros(n)
            ax.plot(tau, s[column], color=GOAL_COLOURS.get(r["goal"], "k"), lw=1)
            c = _collision_ticks(s)
            ax.plot(tau[c], s[column][c], "ks", ms=4)
        ax.set_title("%s, %s" % (world, ARCH_LABELS.get(arch, arch)), fontsize=9)
        ax.set_xlabel("normalised time")
        ax.set_ylabel(ylabel)
    fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=110)


def figure_z(rows, series, sim, path):
    """Fig. 3.7/3.11: gripper height over normalised time, collisions as black squares."""
    _over_normalised_time(rows, series, sim, path, "z", "z [m]", "%s: gripper height" % sim)


def figure_belief(rows, series, sim, path):
    """Fig. 3.8/3.12/3.17: p(box0) over normalised time (p(box1) is its complement)."""
    _over_normalised_time(rows, series, sim, path, "p_box0", "p(box0)", "%s: belief in box0" % sim)


def figure_times(rows, sim, path):
    """Fig. 3.6/3.10/3.16: mean time (std bars) per world and architecture, one plot per goal,
    and the number of collisions on the right."""
    panels = _panels(rows, sim)
    goals = _unique(r["goal"] for r in rows if r["sim"] == sim)
    fig, axes = _figure(1, 2 * max(1, len(goals)), width=2.8)
    labels = ["%s\n%s" % (w.split("_", 1)[-1], ARCH_LABELS.get(a, a)) for w, a in panels]  # sim1_side -> side
    for k, goal in enumerate(goals):
        sel = [[r for r in rows if r["sim"] == sim and r["world"] == w and r["arch"] == a and r["goal"] == goal]
               for w, a in panels]
        means = [np.mean([r["time_s"] for r in g]) if g else np.nan for g in sel]
        stds = [np.std([r["time_s"] for r in g]) if g else np.nan for g in sel]
        cols = [sum(r["collisions"] for r in g) for g in sel]
        x = np.arange(len(panels))
        ax_t, ax_c = axes[0, 2 * k], axes[0, 2 * k + 1]
        ax_t.bar(x, means, yerr=stds, color=GOAL_COLOURS.get(goal, "0.5"), alpha=0.8, capsize=3)
        ax_t.set_title("%s %s: mean time" % (sim, goal), fontsize=9)
        ax_t.set_ylabel("time [s]")
        ax_c.bar(x, cols, color="0.3")
        ax_c.set_title("%s %s: collisions" % (sim, goal), fontsize=9)
        for ax in (ax_t, ax_c):
            ax.set_xticks(x)
            ax.set_xticklabels(labels, fontsize=6)
    fig.savefig(path, dpi=110)


def figure_normalised(rows, tests, path):
    """Fig. 3.18: mean min-max-normalised time per architecture with the tests' p-values."""
    norm = normalised_times(rows)
    archs = _archs(norm)
    fig, axes = _figure(1, 1, width=4.5, height=3.5)
    ax = axes[0, 0]
    vals = [[r["time_norm"] for r in norm if r["arch"] == a] for a in archs]
    x = np.arange(len(archs))
    ax.bar(x, [np.mean(v) for v in vals], yerr=[np.std(v) for v in vals], capsize=4, color="0.6")
    ax.set_xticks(x)
    ax.set_xticklabels([ARCH_LABELS.get(a, a) for a in archs])
    ax.set_ylabel("normalised time")
    top = 1.15
    for t in tests:
        if t["a"] in archs and t["b"] in archs and t["n"]:
            i, j = archs.index(t["a"]), archs.index(t["b"])
            ax.plot([i, i, j, j], [top, top + 0.03, top + 0.03, top], color="k", lw=1)
            ax.text((i + j) / 2, top + 0.04, "p=%.2g%s" % (t["p"], " *" if t["p"] < 0.05 else ""),
                    ha="center", fontsize=8)
            top += 0.15
    ax.set_ylim(0, top + 0.1)
    ax.set_title("Normalised times (Wilcoxon signed-rank, paired)", fontsize=9)
    fig.savefig(path, dpi=110)


def figure_failures(rows, series, found, sim, path):
    """A row per architecture, its first FAILED_PANELS failed trials: planar speeds of v_in, v_sc, v_ca,
    v_out and w_ca over time."""
    failed = [r for r in sorted(rows, key=_order_key) if r["sim"] == sim and r["trial_id"] in found]
    per_arch = [[r for r in failed if r["arch"] == a][:FAILED_PANELS] for a in _archs(failed)]
    if not failed:
        return False
    fig, axes = _figure(len(per_arch), FAILED_PANELS, width=3.6, height=2.4)
    for ax_row, group in zip(axes, per_arch):
        for ax in ax_row[len(group):]:
            ax.axis("off")
    for ax, r in ((ax, r) for ax_row, group in zip(axes, per_arch) for ax, r in zip(ax_row, group)):
        s = series[r["trial_id"]]
        for name in VELOCITIES:
            ax.plot(s["t"], planar_speed(s, name), lw=1, label="|%s|" % name)
        ax.set_ylim(0, 0.25)
        ax.set_xlabel("t [s]", fontsize=7)
        ax.set_ylabel("planar speed [m/s]", fontsize=7)
        if np.any(np.isfinite(s.get("w_ca", [np.nan]))):
            ax2 = ax.twinx()
            ax2.plot(s["t"], s["w_ca"], "k:", lw=1)
            ax2.set_ylim(-0.05, 1.05)
            ax2.set_ylabel("w_ca (dotted)", fontsize=7)
        ax.set_title("%s %s e%+d: %s" % (ARCH_LABELS.get(r["arch"], r["arch"]), r["goal"], r["error_index"],
                                         found[r["trial_id"]]["mechanism"]), fontsize=8)
    axes[0, 0].legend(fontsize=6, loc="upper right")
    fig.suptitle("%s: failed trials, what each node commanded" % sim, fontsize=10)
    fig.savefig(path, dpi=100)
    return True


def make_figures(rows, series, out_dir, tests=None):
    """All figures of the suite under out_dir/figures; returns {caption: relative path}."""
    fig_dir = os.path.join(out_dir, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    made = OrderedDict()
    for sim in _unique(r["sim"] for r in sorted(rows, key=_order_key)):
        for kind, fn, caption in (("trajectories", figure_trajectories, "paths"),
                                  ("z", figure_z, "gripper height over normalised time"),
                                  ("belief", figure_belief, "p(box0) over normalised time")):
            name = "%s_%s.png" % (sim, kind)
            fn(rows, series, sim, os.path.join(fig_dir, name))
            made["%s: %s" % (sim, caption)] = os.path.join("figures", name)
        name = "%s_times.png" % sim
        figure_times(rows, sim, os.path.join(fig_dir, name))
        made["%s: mean times and collisions" % sim] = os.path.join("figures", name)
    figure_normalised(rows, significance(rows) if tests is None else tests, os.path.join(fig_dir, "normalised_times.png"))
    made["normalised times with significance tests"] = os.path.join("figures", "normalised_times.png")
    return made


# --- report --------------------------------------------------------------------------------------
def _md_table(header, body):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in body]
    return "\n".join(lines)


def headline_table(rows):
    """Per sim and architecture: trials, successes, mean time, collisions (the README's table); rows of
    several provenances add a column naming each group's."""
    mixed = len(_provenances(rows)) > 1
    body = []
    for sim in sorted({r["sim"] for r in rows}):
        for arch in _archs([r for r in rows if r["sim"] == sim]):
            g = [r for r in rows if r["sim"] == sim and r["arch"] == arch]
            body.append((sim, ARCH_LABELS.get(arch, arch), len(g), sum(r["success"] for r in g),
                         "%.2f" % np.mean([r["time_s"] for r in g]), sum(r["collisions"] for r in g))
                        + ((_provenance_cell(g),) if mixed else ()))
    return _md_table(("sim", "architecture", "trials", "successes", "mean time [s]", "collisions")
                     + (("provenance",) if mixed else ()), body)


def _provenances(rows):
    """{provenance id: rows} in order of first appearance."""
    counts = OrderedDict()
    for r in rows:
        counts[r.get("provenance", "")] = counts.get(r.get("provenance", ""), 0) + 1
    return counts


def _provenance_cell(rows):
    return ", ".join("%s (%d)" % kv for kv in _provenances(rows).items())


def _mixed_note(rows, what):
    """A line saying which provenances the rows of one table or figure mix (None for one)."""
    if len(_provenances(rows)) < 2:
        return None
    return "*Mixed provenance: %s come from %s.*\n" % (what, _provenance_cell(rows))


def provenance_section(rows, out_dir):
    """The report's header on provenance: the one record's summary, or a table of the mixed ones and why."""
    records_dir = os.path.join(out_dir, "provenance")
    records = prov.load_records(records_dir)
    ids = _provenances(rows)

    def described(pid):
        rec = records.get(pid)
        return prov.summary(rec) if rec else "its record (provenance/%s.json) is missing" % pid

    if len(ids) == 1:
        [(pid, n)] = ids.items()
        return ["## Provenance\n", "All %d finished rows have provenance `%s` (`provenance/%s.json`): %s.\n"
                % (n, pid, pid, described(pid))]
    notes = prov.mixed_notes(records_dir)
    why = ("mixed explicitly with `--allow-mixed` (%s; `provenance/mixed.json`)" % ", ".join(n["time"] for n in notes)
           if notes else "mixed without `--allow-mixed` (was trials.csv edited by hand?)")
    first = records.get(next(iter(ids)))
    body = []
    for pid, n in ids.items():
        changed = prov.differences(first, records[pid]) if first and pid in records else []
        body.append(("`%s`" % pid, n, described(pid),
                     "; ".join(changed[:8] + (["..."] if len(changed) > 8 else [])) or "-"))
    return ["## Provenance\n",
            "**Mixed provenance**: the %d finished rows come from %d states of code, configuration and software, "
            "%s. Every table and figure below says which it mixes.\n" % (len(rows), len(ids), why),
            _md_table(("provenance", "rows", "code, configuration, versions", "differs from the first by"), body), ""]


def timing_summary(timings):
    """One line: trials, mean wall per trial (launch wall shared by its trials), start-up and ticking."""
    def mean(values):
        values = [v for v in values if v is not None]
        return np.mean(values) if values else math.nan
    per_trial = mean([t["launch_wall_s"] / t["trials_in_launch"] for t in timings if "launch_wall_s" in t])
    ticks, ticking = mean([t.get("ticks") for t in timings]), mean([t.get("ticking_wall_s") for t in timings])
    launches = {(t.get("port"), t.get("launch_wall_s"), t.get("port_retries")) for t in timings}
    return ("%d trials: %.1f s wall per trial on average, of which %.1f s from the supervisor's start (or the "
            "reset) to the first tick and %.1f s ticking (%.0f ticks/s, %.1fx real time at 60 Hz); %d launch "
            "retries for a port another process took" % (len(timings), per_trial, mean([t.get("startup_wall_s") for t in timings]),
                                                         ticking, ticks / ticking, ticks / ticking / 60.0,
                                                         sum(r or 0 for _, _, r in launches)))


def _collisions_text(g):
    """'N coll.' and, where every trial has the breakdown, '(obstacles n, by the gripper m)'."""
    text = "%d coll." % sum(r["collisions"] for r in g)
    if g and all(r.get("obstacle_collisions") is not None for r in g):
        text += " (obst. %d, gripper %d)" % (sum(r["obstacle_collisions"] for r in g),
                                              sum(r["gripper_obstacle_collisions"] for r in g))
    return text


def _cell(g):
    if not g:
        return "not run"
    return "%d/%d, %.2f s, %s" % (sum(r["success"] for r in g), len(g), np.mean([r["time_s"] for r in g]),
                                  _collisions_text(g))


def protocols_table(out_root, stated, suites=PROTOCOL_SUITES):
    """Per sim and architecture: what the thesis states, then successes/trials, mean time, collisions of
    each protocol suite found under out_root (ablations left out)."""
    found = OrderedDict()
    for name in suites:
        rows = ok_rows(read_trials_csv(os.path.join(out_root, name, "trials.csv")))
        found[name] = with_collision_split([r for r in rows if r["sim"] not in ablations(_suite_or_empty(name))],
                                           os.path.join(out_root, name))
    keys = sorted({(r["sim"], r["arch"]) for rows in found.values() for r in rows},
                  key=lambda k: (k[0], ARCH_ORDER.index(k[1]) if k[1] in ARCH_ORDER else 9))
    body = [(sim, ARCH_LABELS.get(arch, arch), (stated.get(sim) or {}).get(arch, "—"))
            + tuple(_cell([r for r in rows if r["sim"] == sim and r["arch"] == arch]) for rows in found.values())
            for sim, arch in keys]
    return _md_table(("sim", "architecture", "thesis (ch. 3)") + tuple("`%s`" % n for n in found), body)


def _suite_or_empty(name):
    try:
        return load_yaml(suite_path(name))
    except OSError:
        return {}


def with_ca_input(rows, suite):
    """Rows with ca_input: v_sc in direct (Fig. 3.2) and where the experiment's launch_args say so, else v_in."""
    fed = {exp["sim"]: dict(launch_extra(suite, exp)).get("ca_input") for exp in suite.get("experiments", [])}
    return [dict(r, ca_input="v_sc" if r["arch"] == "direct" or fed.get(r["sim"]) == "v_sc" else "v_in") for r in rows]


def mechanism_section(rows, found):
    """Per sim: each architecture's failures by mechanism, then one line per failed trial with its numbers."""
    def num(x, fmt="%.2f"):
        return fmt % x if np.isfinite(x) else "—"
    parts = []
    for sim in _unique(r["sim"] for r in sorted(rows, key=_order_key)):
        g = [r for r in rows if r["sim"] == sim]
        lines = ["- %s (CA fed %s): %d of %d failed: %s; %s" % (
            ARCH_LABELS.get(a, a), ", ".join(sorted({r["ca_input"] for r in g if r["arch"] == a})) if a in ("direct", "hybrid")
            else "—", sum(not r["success"] for r in g if r["arch"] == a), sum(r["arch"] == a for r in g),
            mechanism_counts([r for r in g if r["arch"] == a], found),
            _collisions_text([r for r in g if r["arch"] == a]).replace("coll.", "collisions")) for a in _archs(g)]
        failed = [r for r in sorted(g, key=_order_key) if r["trial_id"] in found]
        parts += ["### %s\n" % sim] + lines + [""]
        if failed:
            parts += [_md_table(("trial", "mechanism", "end: xy error [m]", "end: z error [m]",
                                 "closest in xy [m] at t [s], z error then [m]", "mean w_ca", "w_ca > 0.9",
                                 "CA stops", "mean alpha [rad]") + tuple("|%s| [m/s]" % v for v in VELOCITIES),
                                [(r["trial_id"], f["mechanism"], num(f["xy_error_m"], "%.3f"), num(f["z_error_m"], "%+.3f"),
                                  "%.3f at %.1f, %+.3f" % (f["closest_xy_m"], f["closest_t_s"], f["closest_z_error_m"]),
                                  num(f["w_ca_mean"]), num(f["w_ca_high"]),
                                  num(f["ca_stop_share"]), num(f["alpha_mean"]))
                                 + tuple(num(f[v + "_speed"], "%.3f") for v in VELOCITIES)
                                 for r in failed for f in [found[r["trial_id"]]]]), ""]
    return parts


def tradeoff_section(rows, found, suite, series):
    """For each ablation sim: its base sim's architectures and the ablation, what the CA followed, outcome."""
    parts = []
    for ablation, base in ablations(suite).items():
        body = []
        for sim in (base, ablation):
            for arch in ("direct", "hybrid"):
                g = [r for r in rows if r["sim"] == sim and r["arch"] == arch]
                if not g:
                    continue
                series_ca = [mean_finite(planar_speed(series[r["trial_id"]], "v_ca")) for r in g if r["trial_id"] in series]
                body.append((sim, ARCH_LABELS.get(arch, arch), g[0]["ca_input"], "%d/%d" % (sum(r["success"] for r in g), len(g)),
                             "%.2f" % np.mean([r["time_s"] for r in g]), mechanism_counts(g, found),
                             "%.3f" % mean_finite(series_ca) if series_ca else "—"))
        parts += ["### %s: the CA fed v_in or v_sc\n" % base,
                  _md_table(("sim", "architecture", "CA fed", "successes", "mean time [s]", "failures by mechanism",
                             "mean planar |v_ca| [m/s]"), body), ""]
    return parts


def write_report(suite_name, all_rows, out_dir, figures, tests, timings=None, suite=None, series=None, found=None):
    """report.md: provenance, headline, protocols and thesis side by side, findings, failure mechanisms, the
    CA-input trade-off, the values the thesis does not give, per-group table, tests, figures, failed trials."""
    suite = suite or {}
    series = series or {}
    found = found or {}
    abl = ablations(suite)
    every = with_collision_split(with_ca_input(ok_rows(all_rows), suite), out_dir)
    rows = [r for r in every if r["sim"] not in abl]
    errors = [r for r in all_rows if r.get("status") != "ok"]
    mixed = len(_provenances(rows)) > 1
    data = thesis_findings.load_findings()
    protocol = ", ".join("%s:=%s" % kv for kv in launch_extra(suite, {})) or "sim.launch's defaults"
    parts = ["# Suite `%s`: chapter 3 reproduced\n" % suite_name,
             "%d trials finished, %d failed to run. Generated by `run_experiments` from `trials.csv` and "
             "`series/`. Protocol: %s.%s\n" % (len(every), len(errors), protocol,
                                              " Ablations (reported in their own section, not in the statistics): %s."
                                              % ", ".join("%s of %s" % kv for kv in abl.items()) if abl else "")]
    parts += provenance_section(rows, out_dir) + [
             "## Headline\n", headline_table(rows), "",
             "## The thesis and both protocols side by side\n",
             "Each cell: successes/trials, mean time, collisions; `thesis` runs the thesis's protocol (ghost obstacles, "
             "planar CA, gripper just above the table), `physical` today's physics (DESIGN.md \"Two protocols\"); a "
             "suite not yet run shows \"not run\".\n",
             protocols_table(os.path.dirname(out_dir), data.get("headline", {})), "",
             "## The thesis's findings and this run\n", _mixed_note(rows, "the measured values"),
             "Reproduced by each measure's rule (hybrid_sa.findings; a failure count within %d of the thesis's); "
             "*why* is read from the data: the failures' mechanisms (next section) and the time-outs.\n"
             % data.get("failure_tolerance", 2),
             _md_table(("finding", "thesis (ch. 3)", "measured", "reproduced", "why (from the data)"),
                       thesis_findings.compare(data, rows, tests, series, found)), "",
             "## Failure mechanisms, read from the series\n",
             "Each failed trial is classed by where it ended (hybrid_sa.mechanisms: `wrong goal`; `z short`: at the "
             "goal in the plane, not in 3D; `overshot`: it was there in the plane, or ended past the goals' row; `stopped in front` / `moving in front` of the obstacles; `between "
             "obstacles`; `past, too slow`) with what the nodes did: w_ca (hybrid), the share of ticks the CA "
             "stopped a moving input, the mean intervention angle, and the planar speeds of v_in, v_sc, v_ca and "
             "v_out (figures `*_failures.png`: those over time).\n"]
    parts += mechanism_section(every, found)
    if abl:
        parts += ["## Trade-off: the CA fed v_in or v_sc\n",
                  "In Hybrid the CA follows v_in (Fig. 2.3), in SC to CA v_sc (Fig. 3.2); the ablation feeds the "
                  "hybrid's CA v_sc. The CA rescales its answer to its input's planar speed (|v_in| = the user's "
                  "speed, |v_sc| faster where the SC assists).\n"]
        parts += tradeoff_section(every, found, suite, series)
    parts += ["## Values the thesis does not give\n",
              "Ours as the configuration holds them now, and where each comes from (config/experiments/"
              "thesis_findings.yaml). None was tuned towards the thesis's numbers.\n",
              _md_table(("value", "ours", "source"), thesis_findings.unstated_table(data)), "",
             "## Per world, architecture and goal\n",
             _md_table(("sim", "world", "architecture", "goal", "n", "successes", "time-outs", "mean time [s]",
                        "std [s]", "collisions", "colliding trials", "direction changes")
                       + (("provenance",) if mixed else ()),
                       [(s["sim"], s["world"], ARCH_LABELS.get(s["arch"], s["arch"]), s["goal"], s["n"],
                         s["successes"], s["timeouts"], "%.2f" % s["time_mean"], "%.2f" % s["time_std"],
                         s["collisions"], s["colliding_trials"], "%.2f" % s["direction_changes"])
                        + ((s["provenance"],) if mixed else ())
                        for s in summary(rows)]), "",
             "## Significance of normalised times\n",
             "Times min-max normalised per (sim, world, goal) over the architectures (Fig. 3.18); "
             "%s.\n" % (tests[0]["test"] if tests else "Wilcoxon signed-rank"),
             _mixed_note(rows, "the normalised and paired times"),
             _md_table(("pair", "n", "mean a", "mean b", "W", "p"),
                       [("%s vs %s" % (ARCH_LABELS.get(t["a"], t["a"]), ARCH_LABELS.get(t["b"], t["b"])), t["n"],
                         "%.3f" % t["mean_a"], "%.3f" % t["mean_b"], "%.1f" % t["statistic"], "%.3g" % t["p"])
                        for t in tests]), "",
             "## Figures\n"]
    sims = {r["sim"] for r in rows}
    for cap, rel in figures.items():
        sim = cap.split(":")[0]  # "sim1: paths"; the normalised times show every sim
        shown = [r for r in rows if r["sim"] == sim] if sim in sims else rows
        parts.append("**%s**\n\n%s![%s](%s)\n" % (cap, _mixed_note(shown, "its rows") or "", cap, rel))
    if errors:
        parts += ["## Trials that failed to run\n",
                  _md_table(("trial", "reason"), [(r["trial_id"], r["reason"]) for r in errors]), ""]
    if timings:
        parts += ["## Timing of this run\n", timing_summary(timings) + "\n"]
    with open(os.path.join(out_dir, "report.md"), "w") as f:
        f.write("\n".join(p for p in parts if p is not None))


def analyse(suite_name, out_root=RESULTS_DIR, timings=None, suite=None):
    """Figures and report.md from results/<suite>/trials.csv and series/ (the suite's YAML, by name
    unless given, tells its ablations and launch_args)."""
    out_dir = os.path.join(out_root, suite_name)
    all_rows = read_results(out_dir)
    suite = suite if suite is not None else _suite_or_empty(suite_name)
    every = with_ca_input(ok_rows(all_rows), suite)
    if not every:
        return None
    rows = [r for r in every if r["sim"] not in ablations(suite)]
    tests = significance(rows)
    series = load_all_series(out_dir, every)
    trial = load_defaults("trial")
    found = mechanisms(every, series, trial["pick_offset"], trial["success_radius"])
    figures = make_figures(rows, series, out_dir, tests)
    for sim in _unique(r["sim"] for r in sorted(every, key=_order_key)):
        name = "%s_failures.png" % sim
        if figure_failures(every, series, found, sim, os.path.join(out_dir, "figures", name)):
            figures["%s: failed trials, speeds and w_ca over time" % sim] = os.path.join("figures", name)
    write_report(suite_name, all_rows, out_dir, figures, tests, timings, suite, series, found)
    return os.path.join(out_dir, "report.md")


# --- command line --------------------------------------------------------------------------------
def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["sweep"]:   # run_experiments sweep <spec>: hybrid_sa.sweep
        from hybrid_sa import sweep
        return sweep.main(argv[1:])
    ap = argparse.ArgumentParser(prog="run_experiments", description="Runs an experiment suite through "
                                 "sim.launch (resumable) and writes results/<suite>/: trials.csv, series/, "
                                 "figures/, report.md.")
    ap.add_argument("suite", nargs="?", default="thesis", help="name under config/experiments/ or a YAML path")
    ap.add_argument("--jobs", "-j", type=int, default=1, help="parallel trials, each with its own ROS master")
    ap.add_argument("--only", action="append", default=[], metavar="KEY=V1,V2",
                    help="run only matching trials (sim, world, arch, input, goal, error_index, trial_id)")
    ap.add_argument("--out", default=RESULTS_DIR, help="results root (default: the package's results/)")
    ap.add_argument("--launch", nargs="+", default=None, metavar="ARG",
                    help="what roslaunch runs per trial: 'PKG FILE' or a path (default hybrid_sa sim.launch)")
    ap.add_argument("--batch", type=int, default=10, metavar="N",
                    help="up to N trials of the same sim/world/arch per launch, the world reset between them "
                         "(default 10; 1, or a launch without a `trials` argument: a fresh launch per trial)")
    ap.add_argument("--bags", action="store_true", help="record a bag per trial (record:=true): <out>/bags/<trial_id>.bag")
    ap.add_argument("--timeout", type=float, default=120.0, help="wall seconds before a trial is killed")
    ap.add_argument("--analyse-only", action="store_true", help="only figures and report from trials.csv")
    ap.add_argument("--list", action="store_true", help="print the selected trials and exit")
    ap.add_argument("--no-progress", action="store_true")
    mixing = ap.add_mutually_exclusive_group()
    mixing.add_argument("--fresh", action="store_true",
                        help="start over: the old results/<suite>/ moves to results/<suite>.<its date>/ first")
    mixing.add_argument("--allow-mixed", action="store_true",
                        help="resume although the results on disk have another provenance (code, config, "
                             "versions); recorded, and the report says so")
    args = ap.parse_args(argv)
    suite = load_suite(args.suite)
    only = parse_only(args.only)
    if args.list:
        for t in select(suite["trials"], only):
            print(t.trial_id)
        return 0
    timings = None
    if not args.analyse_only:
        if shutil.which("roslaunch") is None:
            print("run_experiments: roslaunch not on PATH (source the workspace: make experiments)", file=sys.stderr)
            return 2
        start = time.monotonic()
        try:
            rows, timings = run_suite(suite, args.out, args.jobs, only, args.launch, args.timeout, args.bags,
                                      progress=not args.no_progress, batch=args.batch, fresh=args.fresh,
                                      allow_mixed=args.allow_mixed)
        except ProvenanceError as e:
            print("run_experiments: %s" % e, file=sys.stderr)
            return 2
        wall = time.monotonic() - start
        ran = len(timings)
        errors = [r for r in rows if r.get("status") != "ok"]
        sim_s = sum(float(r["time_s"]) for r in rows if r.get("status") == "ok" and
                    r["trial_id"] in {t["trial_id"] for t in timings})
        print("run_experiments: %d trials run in %.1f s wall (%.1f s per trial, %d jobs; %.1fx real time), "
              "%d failed to run" % (ran, wall, wall / ran if ran else 0.0, args.jobs, sim_s / wall if wall else 0.0,
                                    len(errors)))
        if ran:
            print("run_experiments: " + timing_summary(timings))
    try:
        report = analyse(suite["name"], args.out, timings, suite)
    except ProvenanceError as e:
        print("run_experiments: %s" % e, file=sys.stderr)
        return 2
    out_dir = os.path.join(args.out, suite["name"])
    print("run_experiments: %s" % (report or "no finished trials in %s" % os.path.join(out_dir, "trials.csv")))
    all_rows = read_trials_csv(os.path.join(out_dir, "trials.csv"))
    return 1 if any(r.get("status") != "ok" for r in all_rows) else 0  # trials that failed to run

"""Running trials: one roslaunch per batch of trials, each with its own ROS master on a port of
PortPool; workers in parallel; rows written to trials.csv after every launch (resumable)."""

import csv
import functools
import json
import multiprocessing
import os
import re
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor, as_completed

from hybrid_sa.campaigns.campaign import ResultsFolder
from hybrid_sa.campaigns.results import RESULTS_DIR, pending, read_results, result_row, run_provenance, write_trials_csv
from hybrid_sa.campaigns.suite import select
from hybrid_sa.protocol import provenance as prov
from hybrid_sa.protocol.arguments import DEFAULT_LAUNCH
from hybrid_sa.protocol.ports import ephemeral_ports, port_free
from hybrid_sa.protocol.world import world_stem

TIMING_COLUMNS = (
    "trial_id",
    "launch_wall_s",
    "trials_in_launch",
    "startup_wall_s",
    "ticking_wall_s",
    "ticks",
    "exit_code",
    "port",
    "port_retries",
)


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
PORT_ATTEMPTS = 4  # launches of one batch before its trials are given up for a port problem
PORT_TROUBLE = ("is already in use", "could not contact master", "roscore cannot run")
OWN_MASTER = "auto-starting new master"  # roslaunch's line when it starts the master itself
MASTER_UP = "ROS_MASTER_URI="  # ... and once a master (its own or a running one) answers
RUNNING = set()  # roslaunch processes of this run: in their own sessions, so Ctrl-C must stop them here
LAUNCHING = threading.Lock()  # RUNNING and STOPPING change together
STOPPING = threading.Event()  # set by stop_launches: no launch starts until allow_launches()
NODE_SIGINT_S = 5.0  # [s] roslaunch SIGTERMs a node that sits out its SIGINT this long (its default: 15)
STOP_WAIT_S = 15.0  # [s] for roslaunch to stop its nodes after our SIGINT, before SIGKILL


def batch_key(t):
    """What trials sharing one launch have in common."""
    return (t.sim, t.world, t.arch, t.input, t.sc_profile, t.launch_extra)


def batches(trials, size):
    """Consecutive trials that can share one launch (same sim, world, arch, input, SC profile), <= size each;
    a live map's trial has a launch of its own (its map would start from where the last trial left the
    world's moving obstacles; the thesis's static map is the first frame's, the same after every reset)."""
    out = []
    for t in trials:
        key = batch_key(t)
        shared = ("map", "live") not in t.launch_extra
        if out and shared and len(out[-1][1]) < size and out[-1][0] == key:
            out[-1][1].append(t)
        else:
            out.append((key, [t]))
    return [group for _, group in out]


ENGINES = ("graph", "inproc")  # roslaunch of the node graph; the same stages in one process (hybrid_sa.ros.inproc)


def launch_arguments(trials, out_dir, record=False, extra_args=()):
    """The sim.launch arguments of one batch: the first trial's, its naming (one trial, or `trials`), results."""
    first = trials[0]
    if len(trials) == 1:
        naming = ["trial_name:=" + first.trial_id]
    else:
        naming = [
            "trial_name:=%s-%s-%s" % (first.sim, world_stem(first.world), first.arch),  # a path: its stem
            "trials:=" + " ".join("%s:%d" % (t.goal, t.error_index) for t in trials),
        ]
    return (
        first.launch_args()
        + naming
        + ["results:=" + os.path.abspath(out_dir), "record:=" + ("true" if record else "false")]
        + list(extra_args)
    )


def _prepare(trials, out_dir, record):
    """The batch's folders, without a stale result of its trials; (series dir, log dir)."""
    series_dir, log_dir = os.path.join(out_dir, "series"), os.path.join(out_dir, "logs")
    os.makedirs(series_dir, exist_ok=True)
    os.makedirs(log_dir, exist_ok=True)
    if record:
        os.makedirs(os.path.join(out_dir, "bags"), exist_ok=True)
    for t in trials:
        path = os.path.join(series_dir, t.trial_id + ".json")
        if os.path.exists(path):
            os.remove(path)  # a stale result must not pass for this run's
    return series_dir, log_dir


def _collect(trials, series_dir, why, timing_base):
    """[(row, timing)] of a batch from its trials' series JSON; error rows (why) for trials without one."""
    out = []
    for t in trials:
        timing = dict(timing_base, trial_id=t.trial_id)
        path = os.path.join(series_dir, t.trial_id + ".json")
        if os.path.exists(path):
            with open(path) as f:
                result = json.load(f)
            timing.update(result.get("wall") or {})  # the supervisor's startup and ticking wall times
            out.append((result_row(t, result), timing))
        else:
            out.append((result_row(t, error=why), timing))
    return out


def run_trials_inproc(trials, out_dir, launch=DEFAULT_LAUNCH, wall_timeout=120.0, record=False, extra_args=()):
    """run_trials on the in-process engine (hybrid_sa.ros.inproc): the same arguments, rows and series;
    the batch's log holds what the stages logged. Never raises for a failed trial."""
    from hybrid_sa.ros import inproc

    series_dir, log_dir = _prepare(trials, out_dir, record)
    args = launch_arguments(trials, out_dir, record, extra_args)
    log_path = os.path.join(log_dir, trials[0].trial_id + ".log")
    start = time.monotonic()
    with open(log_path, "w") as log:
        log.write("$ inproc %s\n" % " ".join(args))
        try:
            _results, problem, _wall = inproc.run_launch(args, wall_timeout=wall_timeout, log=log)
            code = 0 if problem is None else 1
        except Exception as e:  # a bad launch or an engine bug must still leave rows
            problem, code = "%s: %s" % (type(e).__name__, e), 1
        if problem:
            log.write("inproc: %s\n" % problem)
    why = "in-process engine: %s; log: %s" % (
        (problem or "no trial result").replace(",", ";")[:300],
        os.path.relpath(log_path, out_dir),
    )
    return _collect(
        trials,
        series_dir,
        why,
        {
            "launch_wall_s": round(time.monotonic() - start, 2),
            "trials_in_launch": len(trials),
            "exit_code": code,
            "port": "",
            "port_retries": 0,
        },
    )


def engine_problem(engine, trials, launch=DEFAULT_LAUNCH, record=False):
    """Why these trials cannot run on this engine, or None (checked before any trial runs)."""
    if engine not in ENGINES:
        return "unknown engine %r; engines: %s" % (engine, ", ".join(ENGINES))
    if engine == "graph":
        return None
    if tuple(launch) != DEFAULT_LAUNCH:
        return (
            "the in-process engine runs hybrid_sa sim.launch only, not a custom launch (%s): use --engine graph"
            % " ".join(launch)
        )
    if record:
        return "bags record the graph's topics: use --engine graph with --bags"
    from hybrid_sa.ros import inproc

    firsts = {}  # one check per launch configuration (sim, world, arch, ...), wherever its trials stand
    for group in batches(trials, len(trials)):
        firsts.setdefault(batch_key(group[0]), group[0])
    for first in firsts.values():
        try:
            inproc.check_supported(launch_arguments([first], RESULTS_DIR))
        except ValueError as e:
            return "trial %s: %s" % (first.trial_id, e)
    return None


def run_trials(trials, out_dir, launch=DEFAULT_LAUNCH, wall_timeout=120.0, record=False, extra_args=()):
    """Run trials of one batch in one launch with its own ROS master (the supervisor resets the world
    between them); returns [(row, timing)] in order. Never raises for a failed trial."""
    series_dir, log_dir = _prepare(trials, out_dir, record)
    first = trials[0]
    args = list(launch) + launch_arguments(trials, out_dir, record, extra_args)
    log_path = os.path.join(log_dir, first.trial_id + ".log")
    start = time.monotonic()
    timeout = wall_timeout * len(trials)
    for retries in range(PORT_ATTEMPTS):
        port = PORTS.acquire()
        cmd = ["roslaunch", "-p", str(port), "--sigint-timeout", str(NODE_SIGINT_S)] + args
        with open(log_path, "w" if retries == 0 else "a") as log:
            code, timed_out, master = _launch(
                cmd,
                log,
                log_path,
                timeout,
                env=dict(
                    os.environ,
                    ROS_MASTER_URI="http://localhost:%d" % port,
                    ROS_HOSTNAME="localhost",
                    ROS_LOG_DIR=os.path.abspath(os.path.join(log_dir, first.trial_id)),
                ),
            )  # node logs with the trial
        PORTS.release(port)
        if master != "taken":
            break
        with open(log_path, "a") as log:
            log.write(
                "run_experiments: port %d was not ours (another process bound it, or a master already "
                "ran there); %s\n" % (port, "retrying on another" if retries + 1 < PORT_ATTEMPTS else "giving up")
            )
    wall = time.monotonic() - start
    if timed_out:
        why = "wall time-out after %.0f s (roslaunch killed)" % timeout
    else:
        why = "roslaunch exited with %s and no trial result: %s" % (code, last_problem(log_path))
    why += "; log: " + os.path.relpath(log_path, out_dir)
    return _collect(
        trials,
        series_dir,
        why,
        {
            "launch_wall_s": round(wall, 2),
            "trials_in_launch": len(trials),
            "exit_code": code,
            "port": port,
            "port_retries": retries,
        },
    )


def run_trials_retried(trials, out_dir, *args, run=run_trials):
    """run (run_trials, or run_trials_inproc), then once more for its trials that did not run (an error row:
    perception not ready, a stalled graph, a wall time-out): a trial that fails to run twice keeps its error
    row (named at the end of the run, never counted as an outcome)."""
    out = run(trials, out_dir, *args)
    again = [t for t, (row, _) in zip(trials, out) if row["status"] != "ok"]
    if not again:
        return out
    redone = dict(zip((t.trial_id for t in again), run(again, out_dir, *args)))
    return [redone.get(t.trial_id, first) for t, first in zip(trials, out)]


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
    with LAUNCHING:
        if STOPPING.is_set():
            log.write("run_experiments: interrupted; not launched\n")
            return None, False, "interrupted"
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
                    return stop_processes(proc), False, master
            if time.monotonic() >= deadline:
                return stop_processes(proc), True, master
    finally:
        RUNNING.discard(proc)


def stop_processes(*procs):
    """SIGINT each launch's process group (roslaunch shuts its nodes down), all at once, then SIGKILL what
    is left; returns the first one's exit code."""
    for sig, wait in ((signal.SIGINT, STOP_WAIT_S), (signal.SIGKILL, 5.0)):
        for proc in procs:
            try:
                os.killpg(proc.pid, sig)
            except ProcessLookupError:
                pass
        deadline = time.monotonic() + wait
        for proc in procs:
            try:
                proc.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass
        if all(proc.poll() is not None for proc in procs):
            break
    return procs[0].poll()


def stop_launches():
    """Ctrl-C, a cancelled task: no launch starts from now on in this process (a retry of an interrupted
    trial would run it whole), and the running ones stop together."""
    with LAUNCHING:
        STOPPING.set()
        procs = list(RUNNING)
    if procs:
        stop_processes(*procs)


def allow_launches():
    """A new run in this process may launch again after an interrupt."""
    STOPPING.clear()


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def interruptible():
    """SIGTERM (kill, a job scheduler) stops a run as Ctrl-C does; and SIGINT is handled even when this
    process was started with it ignored (a background job of a non-interactive shell): an ignored SIGINT
    is inherited by roslaunch and its nodes, which then shut down only by SIGTERM, 15 s per launch."""
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, _interrupt)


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
        out = subprocess.run(
            ["roslaunch", "--ros-args"] + list(launch), capture_output=True, text=True, timeout=30
        ).stdout
    except (OSError, subprocess.TimeoutExpired):
        return set()
    return set(re.findall(r"^\s+(\w+)(?: \(default|:)", out, flags=re.M))


def run_suite(
    suite,
    out_root=RESULTS_DIR,
    jobs=1,
    only=None,
    launch=None,
    wall_timeout=120.0,
    record=False,
    progress=True,
    batch=10,
    fresh=False,
    allow_mixed=False,
    engine="graph",
):
    """Run the suite's pending trials, up to `batch` per launch; returns (rows, timings of this run).

    Resumes only rows of this run's provenance (ProvenanceError before anything runs otherwise);
    fresh: the old results move to a dated directory first; allow_mixed: resume anyway, noted.
    Every row, series JSON and bag sidecar gets the run's provenance; if the code or configuration
    changes while trials run, the trials finishing from then on are error rows and the rest is not
    started. engine: "graph" (a roslaunch per batch) or "inproc" (the batches in `jobs` worker processes,
    hybrid_sa.ros.inproc; check with engine_problem first)."""
    allow_launches()
    out_dir = os.path.join(out_root, suite["name"])
    launch = tuple(launch or suite.get("launch") or DEFAULT_LAUNCH)
    folder = ResultsFolder(out_dir, "trials.csv", "run_experiments")
    if fresh:
        folder.move_aside()
    os.makedirs(out_dir, exist_ok=True)
    csv_path = folder.rows_path
    trials = select(suite["trials"], only or {})
    stored = read_results(out_dir)
    current = run_provenance(suite, launch, bags=record, engine=engine)
    record_path = folder.open(current, stored, allow_mixed)
    rows = {r["trial_id"]: r for r in stored}
    todo = pending(trials, stored)
    from hybrid_sa.sim.world_check import refuse_unfit  # PyBullet only where a world is checked

    refuse_unfit(t.launch_args() for t in todo)  # WorldUnfit before any launch (world_check)
    declared = (declared_args(launch) if engine == "graph" else {"trials", "provenance"}) if todo else set()
    if batch > 1 and todo and "trials" not in declared:
        print(
            "run_experiments: %s declares no `trials` argument: one launch per trial" % " ".join(launch),
            file=sys.stderr,
        )
        batch = 1
    extra = ["provenance:=" + os.path.abspath(record_path)] if "provenance" in declared else []
    timings, changed = [], None
    # fork before the progress bar's thread exists; the workers import the engine themselves
    pool = (
        ThreadPoolExecutor(max_workers=max(1, jobs))
        if engine == "graph"
        else ProcessPoolExecutor(max_workers=max(1, jobs), mp_context=multiprocessing.get_context("fork"))
    )
    bar = _progress(len(todo), progress)
    run = functools.partial(run_trials_retried, run=run_trials if engine == "graph" else run_trials_inproc)
    futures = {
        pool.submit(run, group, out_dir, launch, wall_timeout, record, extra): group
        for group in batches(todo, max(1, batch))
    }
    try:
        for fut in as_completed(futures):
            if fut.cancelled():
                continue
            group = futures[fut]
            try:
                results = fut.result()
            except Exception as e:  # a runner bug must still leave rows
                results = [
                    (result_row(t, error="runner: %s: %s" % (type(e).__name__, e)), {"trial_id": t.trial_id})
                    for t in group
                ]
            now = run_provenance(suite, launch) if changed is None else current
            if now["id"] != current["id"]:
                changed = prov.differences(current, now)
                for f in futures:
                    f.cancel()
                print(
                    "run_experiments: the code or configuration changed during the run (%s): trials finishing "
                    "from now on are error rows, the others are not started" % "; ".join(changed),
                    file=sys.stderr,
                )
            for row, timing in results:
                row["provenance"] = current["id"]
                series = os.path.join(out_dir, "series", row["trial_id"] + ".json")
                if os.path.exists(series):
                    prov.stamp_json(series, current)  # also when the launch did not take the record
                if changed:
                    row.update(
                        status="error",
                        reason="code or configuration changed during the run: " + "; ".join(changed)[:300],
                    )
                rows[row["trial_id"]] = row  # written after every launch: an interrupted run resumes from here
                timings.append(timing)
                _append_timing(os.path.join(out_dir, "timing.csv"), timing)
            write_trials_csv(csv_path, list(rows.values()), suite["trials"])
            bar.set_postfix_str("%s %s" % (group[-1].trial_id, results[-1][0]["reason"][:24]), refresh=False)
            bar.update(len(group))
    except KeyboardInterrupt:
        for f in futures:
            f.cancel()
        stop_launches()
        raise
    finally:
        pool.shutdown(wait=True)
        bar.close()
    return list(rows.values()), timings


def _append_timing(path, timing):
    new = not os.path.exists(path)
    with open(path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=TIMING_COLUMNS, extrasaction="ignore", lineterminator="\n")
        if new:
            w.writeheader()
        w.writerow(timing)


def _progress(total, enabled):
    from tqdm import tqdm

    return tqdm(total=total, unit="trial", disable=not enabled, dynamic_ncols=True, smoothing=0.1)

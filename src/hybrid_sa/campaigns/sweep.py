"""Sensitivity sweeps (ROS-free): `run_experiments sweep <spec>` over node parameters, launch
arguments, worlds and suites, each point a set of suite trials run as the suites run them.

A spec (config/experiments/<name>.yaml or a path):

    name: sensitivity            # results/<name>/ (default: the file stem)
    suite: thesis                # the suite whose trials every point runs (or a `suite` parameter)
    only: {sim: [sim1, sim2]}    # optional: run_experiments --only of every point
    sampling: random             # grid (every combination) | random (`samples` points, seeded)
    samples: 10
    seed: 16
    parameters:
      sim_input/speed: {uniform: [0.07, 0.14]}  # <node>/<key>[/<sub key>...]: a node's parameter
      ca/u_scale: {log_uniform: [3000, 30000]}
      blend/h: [0.3, 0.5, 0.7]                   # a list: these values (random: one of them)
      launch/obstacles: [ghost, blocking]        # a sim.launch argument, as a suite's launch_args
      world: [sim1_central, sim1_side]           # only the suite's trials in this world
      suite: [thesis, physical]

A point's node parameters go to its trials' launch as one YAML file (sim.launch `params`), loaded
after every node's config: each trial is the same `roslaunch sim.launch ...` as a suite trial, with
the same batching (run_experiments.batches) and its own master (experiments.run_trials), so a
point's rows are those of the same configuration run by `run_experiments --jobs`. Everything is
checked before anything starts (SweepError): the key against the node's schema
(hybrid_sa.protocol.param_schema) and the timeouts' order, each range's ends and every sampled point's
values, keys the launch sets from its own arguments (sweep the argument instead), launch
arguments with the launch's own argument check (`roslaunch --nodes`).

Outputs in results/<name>/: sweep.csv (a row a trial: point, its parameter values, the trials.csv
columns), timing.csv, points/<point>/ (params.yaml, series/, logs/), provenance/ and, from
hybrid_sa.campaigns.sweep_report, figures/ and report.md.

Decisions: random values are rounded to 4 significant digits (readable, and a rerun of the spec
gives the same points); a trial that failed to run is retried once in a batch of its own point, and
if it fails again its error row stays (named at the end, exit 1); a sweep resumes the finished rows
of its own provenance (code, configs, worlds, suites, the spec), and refuses others unless --fresh.
"""

import csv
import dataclasses
import functools
import itertools
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from concurrent.futures import FIRST_COMPLETED, wait

import numpy as np
import yaml

from hybrid_sa.campaigns import analysis, derived_worlds, results, runner
from hybrid_sa.campaigns import suite as suites
from hybrid_sa.campaigns.campaign import (
    OK,
    TRIALS_FAILED,
    CampaignError,
    ResultsFolder,
    interrupted,
    refused,
    write_rows,
)
from hybrid_sa.campaigns.engines import EngineError, check_address, make_engine
from hybrid_sa.protocol import orders, param_schema
from hybrid_sa.protocol import provenance as prov
from hybrid_sa.protocol.arguments import Parser, launch_arguments, launch_file, nearest, one_of, positive
from hybrid_sa.protocol.params import config_path, load_defaults, load_yaml, merge
from hybrid_sa.protocol.world import world_path

SWEEP_DIR = config_path("experiments")
SPECIAL = ("suite", "world")
LAUNCH_PREFIX = "launch/"
GEOMETRY_PREFIX = "geometry/"  # a world property: geometry/passage_width (hybrid_sa.campaigns.derived_worlds)
PER_TRIAL_ARGS = {
    "arch",
    "world",
    "input",
    "goal",
    "error",
    "sc_profile",
    "trials",
    "trial_name",
    "results",
    "provenance",
    "record",
    "status_file",
    "params",
    "gui",
    "rviz",
}  # the runner's, or interactive
DISTRIBUTIONS = ("uniform", "log_uniform", "integers")
SIGNIFICANT = 4


class SweepError(CampaignError, ValueError):
    """A spec that must not start; the message names every problem."""


@dataclasses.dataclass
class Point:
    """One point of the sweep: its values, the suite it runs and the trials it runs."""

    id: str
    values: dict
    suite: dict
    trials: list
    node_params: dict  # {launch node name: nested overrides}, the launch's `params` file


# --- what the launch file says -------------------------------------------------------------------
def launch_info(launch):
    """{config: node}, {node: params the launch sets}, {argument: default or None}, {arg: (config, key)}
    from the launch XML: which node loads config/<config>.yaml, which of its parameters the launch sets
    itself (from an argument: sweep that one), the arguments a user may give, and which node parameter
    an argument sets (its schema checks the argument's value)."""
    path = launch_file(launch)
    if path is None or not os.path.exists(path):
        return {}, {}, {}, {}
    root = ET.parse(path).getroot()
    nodes, owned, via = {}, {}, {}
    for node in root.iter("node"):
        name = node.get("name")
        configs = [
            os.path.splitext(os.path.basename(r.get("file", "")))[0]
            for r in node.iter("rosparam")
            if "/config/" in r.get("file", "")
        ]
        for config in configs:
            nodes[config] = name
        for p in node.iter("param"):
            value = p.get("value", "")
            if (p.get("if") or p.get("unless")) and "$(arg" not in value:
                continue  # a constant for some inputs only (trial_supervisor's human mode): the params file,
                # loaded last, wins there too; docs/sweeps.md
            owned.setdefault(name, set()).add(p.get("name"))
            if configs and value.startswith("$(arg ") and value.endswith(")"):
                via[value[6:-1].strip()] = (configs[0], p.get("name"))
    return nodes, owned, launch_arguments(path), via


# --- the spec -------------------------------------------------------------------------------------
def spec_path(name):
    """config/experiments/<name>.yaml, or name itself when it is a path to a YAML file."""
    return name if name.endswith((".yaml", ".yml")) else os.path.join(SWEEP_DIR, name + ".yaml")


def no_spec(what, name, key):
    """Why `name` names no `what` spec (config/experiments/<name>.yaml with `key`), with the nearest and the list."""
    if name.endswith((".yaml", ".yml")):
        return "no %s spec file %s" % (what, name)
    specs = suites.config_names(key)
    return "no %s spec %r (%s); specs: %s, or a YAML path" % (what, name, nearest(name, specs), ", ".join(specs))


def round_value(value):
    return float("%.*g" % (SIGNIFICANT, value))


def sample_values(parameters, sampling, samples, seed):
    """[{name: value}] of the points: every combination of the lists (grid), or `samples` draws
    (random: a list's value uniformly, uniform / log_uniform / integers [lo, hi] inclusive), drawn point
    by point, so the first k points are the same whatever `samples` is (a spec can be resized)."""
    names = list(parameters)
    if sampling == "grid":
        return [dict(zip(names, combo)) for combo in itertools.product(*(parameters[n] for n in names))]
    rng = np.random.default_rng(seed)
    return [{n: _draw(rng, parameters[n]) for n in names} for _ in range(samples)]


def _draw(rng, dist):
    if isinstance(dist, list):
        return dist[int(rng.integers(0, len(dist)))]
    kind, (lo, hi) = next(iter(dist.items()))
    if kind == "uniform":
        return round_value(rng.uniform(lo, hi))
    if kind == "log_uniform":
        return round_value(math.exp(rng.uniform(math.log(lo), math.log(hi))))
    return int(rng.integers(lo, hi + 1))


def _nested(key_path, value):
    out = value
    for part in reversed(key_path):
        out = {part: out}
    return out


def _shape_problems(spec):
    out = []
    sampling = spec.get("sampling", "grid")
    if sampling not in ("grid", "random"):
        out.append("sampling: %r; allowed: grid, random" % sampling)
    if sampling == "random" and not (isinstance(spec.get("samples"), int) and spec["samples"] >= 1):
        out.append("samples: %r; random sampling needs an integer >= 1" % spec.get("samples"))
    params = spec.get("parameters")
    if not isinstance(params, dict) or not params:
        return out + ["parameters: a dict of at least one parameter to sweep"]
    for name, dist in params.items():
        if isinstance(dist, list):
            if not dist:
                out.append("%s: an empty list" % name)
        elif sampling == "random" and isinstance(dist, dict) and len(dist) == 1 and next(iter(dist)) in DISTRIBUTIONS:
            kind, ends = next(iter(dist.items()))
            if not (
                isinstance(ends, list)
                and len(ends) == 2
                and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in ends)
                and ends[0] <= ends[1]
            ):
                out.append("%s: %s: %r; expected [lo, hi] with lo <= hi" % (name, kind, ends))
            elif kind == "log_uniform" and ends[0] <= 0:
                out.append("%s: log_uniform needs lo > 0, got %r" % (name, ends[0]))
        else:
            out.append(
                "%s: %r; expected a list of values%s"
                % (
                    name,
                    dist,
                    " or {%s: [lo, hi]}" % " | ".join(DISTRIBUTIONS)
                    if sampling == "random"
                    else " (ranges need sampling: random)",
                )
            )
    return out


def _value_problems(name, value, nodes, owned, args, via):
    """Problems of one parameter's value (a node parameter, a launch argument or a special key)."""
    if name in SPECIAL:
        if not isinstance(value, str):
            return ["%s: %r; expected a name" % (name, value)]
        if name == "world" and not os.path.exists(world_path(value)):
            return ["world: %r: no config/worlds/%s.yaml" % (value, value)]
        if name == "suite" and not os.path.exists(suites.suite_path(value)):
            return ["suite: %r: no %s" % (value, suites.suite_path(value))]
        return []
    if name.startswith(GEOMETRY_PREFIX):
        return derived_worlds.problems(name, value, nodes.get(GEOMETRY_PREFIX, ()))
    if name.startswith(LAUNCH_PREFIX):
        arg = name[len(LAUNCH_PREFIX) :]
        if arg in PER_TRIAL_ARGS or arg not in args:
            return [
                "%s: the launch has no argument %r a sweep may set (it may: %s)"
                % (name, arg, ", ".join(sorted(set(args) - PER_TRIAL_ARGS)))
            ]
        if arg in via:
            config, key = via[arg]
            typed = yaml.safe_load(str(value).lower() if isinstance(value, bool) else str(value))
            return [
                "%s: %r: %s" % (name, value, allowed)
                for _, _, allowed in param_schema.SCHEMAS[config].fields[key].problems(key, typed)
            ]
        return []
    config, _, key = name.partition("/")
    if config not in param_schema.SCHEMAS:
        return [
            "%s: no node config %r (one of %s, or launch/<argument>, suite, world)"
            % (name, config, ", ".join(sorted(param_schema.SCHEMAS)))
        ]
    if config not in nodes:
        return ["%s: no node of the launch loads config/%s.yaml" % (name, config)]
    path = [p for p in key.split("/") if p]
    if not path:
        return ["%s: no key after %s/" % (name, config)]
    if path[0] in owned.get(nodes[config], ()):
        return [
            "%s: the launch sets %s's %r itself (from its arguments): sweep that argument instead "
            "(launch/<argument>)" % (name, nodes[config], path[0])
        ]
    return config_problems({config: _nested(path, value)}, name)


_defaults = functools.lru_cache(maxsize=None)(load_defaults)  # read only: merge() copies


def config_problems(overrides, name):
    """Schema problems of every node config with its overrides {config: nested}, and the timeouts' order
    across the nodes (orders.TIMEOUT_ORDER); `name` says which parameter(s) the message is about."""
    merged = {c: merge(_defaults(c), o) for c, o in overrides.items()}
    found = [
        "%s: %s = %r; allowed: %s" % (name, k, v, a)
        for c, m in merged.items()
        for k, v, a in param_schema.problems(c, m)
    ]
    values = {}
    for k in orders.TIMEOUT_ORDER:
        config, key = k.split("/")
        values[k] = (merged.get(config) or _defaults(config)).get(key)
    timeouts = orders.timeout_order_problem(values)
    return found + (["%s: %s" % (name, timeouts)] if timeouts else [])


def _ends(dist):
    """Values whose check covers a parameter's range: a list's values, a range's two ends."""
    return dist if isinstance(dist, list) else list(next(iter(dist.values())))


def check_launch_args(launch, combos):
    """The launch's own argument check (`roslaunch --nodes`) on each distinct launch-argument combination."""
    out = []
    for combo in combos:
        cmd = ["roslaunch", "--nodes"] + list(launch) + ["%s:=%s" % kv for kv in combo]
        try:
            res = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
        except (OSError, subprocess.TimeoutExpired) as e:
            out.append("%s: %s" % (" ".join(cmd), e))
            continue
        if res.returncode != 0:
            lines = [ln for ln in (res.stderr + res.stdout).splitlines() if ln.strip()]
            out.append("%s: %s" % (", ".join("launch/%s=%s" % kv for kv in combo), (lines or ["failed"])[0]))
    return out


def load_sweep(name, launch=None, check_launch=True, out_root=None):
    """The spec as a dict with its `points`; SweepError naming every problem before anything runs.
    out_root: the results root (derived worlds go to <out_root>/<name>/worlds/)."""
    path = spec_path(name)
    if not os.path.exists(path):
        raise SweepError(no_spec("sweep", name, "parameters"))
    spec = load_yaml(path)
    if not isinstance(spec, dict) or "experiments" in spec:
        raise SweepError(
            "%s is not a sweep spec (a YAML mapping with `parameters`)%s"
            % (path, "; it is a suite: run_experiments %s" % name if isinstance(spec, dict) else "")
        )
    prepare_spec(spec, path, launch, out_root)
    problems = _shape_problems(spec)
    if problems:
        raise SweepError("sweep %s: %s" % (spec["name"], "; ".join(problems)))
    params = spec["parameters"]
    info = spec_info(spec, params)
    problems = check_ends(spec, {n: _ends(d) for n, d in params.items()}, info)
    values = sample_values(params, spec.get("sampling", "grid"), spec.get("samples", 1), spec.get("seed", 0))
    spec["points"] = build_points(spec, values, info, check_launch)
    return spec


def prepare_spec(spec, path, launch=None, out_root=None):
    """A spec's name (default: the file stem), path, launch and derived-world folder, set in place."""
    spec.setdefault("name", os.path.splitext(os.path.basename(path))[0])
    spec["path"] = os.path.abspath(path)
    spec["launch"] = tuple(launch or spec.get("launch") or runner.DEFAULT_LAUNCH)
    spec["derived_dir"] = os.path.join(os.path.abspath(out_root or results.RESULTS_DIR), spec["name"], "worlds")
    return spec


def spec_info(spec, names):
    """launch_info of the spec's launch, plus (under GEOMETRY_PREFIX) the worlds with passages of its suite(s)
    when a geometry parameter is swept (their derived worlds must exist at every value)."""
    info = launch_info(spec["launch"])
    if any(n.startswith(GEOMETRY_PREFIX) for n in names):
        try:
            suite = suites.load_suite(spec["suite"]) if spec.get("suite") else None
        except suites.SuiteError as e:
            raise SweepError("sweep %s: %s" % (spec["name"], e)) from None
        world_map = spec.get("world_map") or {}
        worlds = sorted({world_map.get(t.world, t.world) for t in suite["trials"]}) if suite else []
        info[0][GEOMETRY_PREFIX] = [w for w in worlds if derived_worlds.has_passages(w)]
    return info


def check_ends(spec, ends, info):
    """SweepError naming every value of {name: [values]} (a range's ends, a list) outside its schema."""
    problems = []
    if "suite" not in ends and not spec.get("suite"):
        problems.append("no suite: give `suite: NAME` or sweep a `suite` parameter")
    for n, vs in ends.items():
        problems += [p for v in vs for p in _value_problems(n, v, *info)]
    if problems:
        raise SweepError("sweep %s: %s" % (spec["name"], "; ".join(analysis.unique_in_order(problems))))
    return problems


def build_points(spec, values, info=None, check_launch=True, ids=None):
    """[Point] of the values [{name: value}] (ids: their point ids, default p000, p001, ...), each value and
    each point's values together checked against the schemas and the timeouts' order, the launch
    arguments by the launch; SweepError naming every problem."""
    params = list(values[0]) if values else []
    info = info or spec_info(spec, params)
    ids = ids or ["p%03d" % i for i in range(len(values))]
    problems = [p for v in values for n in params for p in _value_problems(n, v[n], *info)]
    if not problems:  # the point's values together (two timeouts of one order, two keys of one node)
        for v in values:
            overrides = {}
            for n in params:
                if n not in SPECIAL and not n.startswith((LAUNCH_PREFIX, GEOMETRY_PREFIX)):
                    config, _, key = n.partition("/")
                    overrides = merge(overrides, {config: _nested([k for k in key.split("/") if k], v[n])})
            problems += config_problems(overrides, results.point_label(v)) if overrides else []
    points, loaded = [], {}
    for pid, v in zip(ids, values):
        try:
            points.append(make_point(pid, v, spec, info[0], loaded))
        except (ValueError, OSError) as e:
            problems.append("point %s (%s): %s" % (pid, results.point_label(v), e))
    combos = sorted({t.launch_extra for p in points for t in p.trials})
    if check_launch and not problems and launch_file(spec["launch"]):
        problems += check_launch_args(spec["launch"], combos)
    if problems:
        raise SweepError("sweep %s: %s" % (spec["name"], "; ".join(analysis.unique_in_order(problems))))
    return points


def make_point(pid, values, spec, nodes, loaded):
    """The point's trials: its suite's (--only of the spec, its world), with its launch arguments;
    loaded: {suite name: suite} of the points so far."""
    name = values.get("suite", spec.get("suite"))
    suite = loaded[name] = loaded.get(name) or suites.load_suite(name)
    only = suites.parse_only(
        [
            "%s=%s" % (k, ",".join(map(str, v if isinstance(v, list) else [v])))
            for k, v in (spec.get("only") or {}).items()
        ]
    )
    problems = suites.only_problems(suite["trials"], only)
    if problems:
        raise ValueError("only: " + "; ".join(problems))
    trials = suites.select(suite["trials"], only)
    world_map = spec.get("world_map") or {}  # {world: another}: e.g. a calibration's mirrored validation
    if world_map:
        trials = [dataclasses.replace(t, world=world_map.get(t.world, t.world)) for t in trials]
    if "world" in values:
        trials = [t for t in trials if t.world == values["world"]]
    launch_args = {
        k[len(LAUNCH_PREFIX) :]: str(v).lower() if isinstance(v, bool) else str(v)
        for k, v in values.items()
        if k.startswith(LAUNCH_PREFIX)
    }
    if launch_args:
        trials = [
            dataclasses.replace(t, launch_extra=tuple(sorted(dict(t.launch_extra, **launch_args).items())))
            for t in trials
        ]
    width = values.get(derived_worlds.PARAMETER)
    if width is not None:  # the passage worlds at this width, written into the study's worlds/ folder
        bases = set(nodes.get(GEOMETRY_PREFIX, ()))
        trials = [
            dataclasses.replace(t, world=derived_worlds.write(t.world, float(width), spec["derived_dir"]))
            if t.world in bases
            else t
            for t in trials
        ]
    if not trials:
        raise ValueError(
            "no trials of suite %s%s" % (suite["name"], " in world " + values["world"] if "world" in values else "")
        )
    node_params = {}
    for k, v in values.items():
        if k not in SPECIAL and not k.startswith((LAUNCH_PREFIX, GEOMETRY_PREFIX)):
            config, _, key = k.partition("/")
            node_params = merge(node_params, {nodes[config]: _nested([p for p in key.split("/") if p], v)})
    return Point(pid, values, suite, trials, node_params)


# --- running --------------------------------------------------------------------------------------
def sweep_provenance(spec, engine=None, trial_engine=None):
    """One record for the sweep: code, every node YAML, the worlds and suites of all its points, the spec
    and the launch files (a point's values are in the spec, its params.yaml made from them); the engine (and
    Ray's version) as context only: every engine gives the same rows (make sweep-test)."""
    worlds = sorted(
        {derived_worlds.source_world(t.world) for p in spec["points"] for t in p.trials}
        | set(spec.get("provenance_worlds", ()))
    )  # a study adding points later names all it will use
    suites = sorted({p.suite["path"] for p in spec["points"]})
    files = (
        prov.node_config_files()
        + [world_path(w) for w in worlds]
        + suites
        + [spec["path"]]
        + list(spec.get("provenance_files", ()))
        + results.launch_files(spec["launch"])
    )
    return prov.make_record(
        prov.code_state(),
        prov.file_hashes(files),
        {
            "command": ["roslaunch"] + list(spec["launch"]),
            "per_trial": "Trial.launch_args() and params:=<the point's params.yaml>",
        },
        by="run_experiments sweep",
        sweep=spec["name"],
        engine=engine.describe() if engine is not None else prov.UNKNOWN,
        trial_engine=trial_engine or prov.UNKNOWN,
    )


def run_batch(trials, launch, wall_timeout, record, node_params, declared, trial_engine="graph", world_files=None):
    """One batch of one point in a scratch folder of the node it runs on (experiments.run_trials, or
    run_trials_inproc for the in-process engine):
    ([(row, timing)], {relative path: bytes} of its series/ and logs/). Returns the files rather
    than writing them so that a task on another node of a cluster hands back all it made. world_files:
    {path: text} of derived worlds (hybrid_sa.campaigns.derived_worlds), written where that node lacks them."""
    derived_worlds.ensure(world_files)
    with tempfile.TemporaryDirectory(prefix="hybrid_sa_sweep_") as tmp:
        extra = []
        if "provenance" in declared:
            extra.append("provenance:=" + prov.save_record(os.path.join(tmp, "provenance"), record))
        if node_params:
            path = os.path.join(tmp, "params.yaml")
            with open(path, "w") as f:
                yaml.safe_dump(node_params, f, default_flow_style=False)
            extra.append("params:=" + path)
        try:
            run = runner.run_trials if trial_engine == "graph" else runner.run_trials_inproc
            outcome = run(trials, tmp, launch, wall_timeout, False, extra)
        finally:
            end_leftovers(tmp)
        files = {}
        for sub in ("series", "logs"):
            for folder, _, names in os.walk(os.path.join(tmp, sub)):
                for n in names:
                    with open(os.path.join(folder, n), "rb") as f:
                        files[os.path.relpath(os.path.join(folder, n), tmp)] = f.read()
    return outcome, files


def _named(folder):
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit() and int(entry) != os.getpid():
            try:
                with open("/proc/%s/cmdline" % entry, "rb") as f:
                    if folder.encode() in f.read():
                        out.append(int(entry))
            except OSError:
                pass
    return out


def end_leftovers(folder, grace=5.0):
    """End every process whose command line names folder, a batch's scratch folder: its launch's master
    and nodes (each in its own session) outlive a roslaunch killed before it stopped them (Ctrl-C or a
    wall time-out on a loaded machine); SIGTERM, then SIGKILL after `grace` s. After a normal end there
    are none."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        pids = _named(folder)
        for pid in pids:
            try:
                os.kill(pid, sig)
            except OSError:
                pass
        deadline = time.monotonic() + grace
        while pids and _named(folder) and time.monotonic() < deadline:
            time.sleep(0.2)


def columns(spec):
    return ("point",) + tuple(spec["parameters"]) + results.COLUMNS


def write_sweep_csv(path, spec, rows):
    """sweep.csv in point order, each point's rows in its suite's order."""
    rank = {(p.id, t.trial_id): (i, k) for i, p in enumerate(spec["points"]) for k, t in enumerate(p.trials)}
    write_rows(
        path,
        columns(spec),
        sorted(rows, key=lambda r: (rank.get((r["point"], r["trial_id"]), (len(rank), 0)), r["trial_id"])),
    )


def _write_files(point_dir, files, record):
    for rel, data in files.items():
        path = os.path.join(point_dir, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "wb") as f:
            f.write(data)
        if rel.startswith("series" + os.sep) and rel.endswith(".json"):
            prov.stamp_json(path, record)


def _append_timing(path, timing):
    new = not os.path.exists(path)
    with open(path, "a", newline="") as f:
        w = csv.DictWriter(
            f,
            fieldnames=("point", "node", "attempt") + runner.TIMING_COLUMNS,
            extrasaction="ignore",
            lineterminator="\n",
        )
        if new:
            w.writeheader()
        w.writerow(timing)


def run_sweep(
    spec,
    engine,
    out_root=results.RESULTS_DIR,
    batch=10,
    wall_timeout=120.0,
    progress=True,
    fresh=False,
    limit=None,
    trial_engine="inproc",
):
    """Run the pending trials of the sweep's points (the first `limit` points when given) on the pool `engine`,
    each batch on the trial engine (graph: a roslaunch; inproc: hybrid_sa.ros.inproc);
    returns (rows, timings of this run, [rows that failed twice, or finished after the code or configuration
    changed]). Rows are written after every batch."""
    out_dir = os.path.join(out_root, spec["name"])
    folder = ResultsFolder(out_dir, "sweep.csv", "sweep", options=("fresh",))
    if fresh and os.path.exists(out_dir):
        derived = derived_worlds.files([t for p in spec["points"] for t in p.trials])  # written by the spec's load
        folder.move_aside()
        derived_worlds.ensure(derived)
    os.makedirs(out_dir, exist_ok=True)
    csv_path = folder.rows_path
    stored = results.read_trials_csv(csv_path)
    current = sweep_provenance(spec, engine, trial_engine)
    folder.open(current, stored)
    rows = {(r["point"], r["trial_id"]): r for r in stored}
    points = spec["points"][:limit] if limit else spec["points"]
    done = {k for k, r in rows.items() if r.get("status") == "ok"}
    work = [
        (p, g)
        for p in points
        for g in runner.batches([t for t in p.trials if (p.id, t.trial_id) not in done], max(1, batch))
    ]
    from hybrid_sa.sim import world_check  # PyBullet only where a world is checked

    try:
        world_check.refuse_unfit(t.launch_args() for _, g in work for t in g)  # before any batch starts
    except world_check.WorldUnfit as e:
        raise SweepError(str(e)) from None
    declared = (
        (runner.declared_args(spec["launch"]) if trial_engine == "graph" else {"trials", "provenance", "params"})
        if work
        else set()
    )
    if batch > 1 and work and "trials" not in declared:
        batch = 1
        work = [(p, [t]) for p, g in work for t in g]
    if any(p.node_params for p, _ in work) and "params" not in declared:
        raise SweepError(
            "%s declares no `params` argument: node parameters cannot reach its nodes" % " ".join(spec["launch"])
        )
    for p in points:
        os.makedirs(os.path.join(out_dir, "points", p.id), exist_ok=True)
        with open(os.path.join(out_dir, "points", p.id, "params.yaml"), "w") as f:
            yaml.safe_dump({"values": p.values, "params": p.node_params}, f, default_flow_style=False)
    from tqdm import tqdm

    bar = tqdm(
        total=sum(len(g) for _, g in work), unit="trial", disable=not progress, dynamic_ncols=True, smoothing=0.1
    )
    futures, timings, failed, changed = {}, [], [], None

    def submit(point, group, attempt):
        world_files = derived_worlds.files(group)
        fut = engine.submit(
            run_batch,
            group,
            spec["launch"],
            wall_timeout,
            current,
            point.node_params,
            declared,
            trial_engine,
            *([world_files] if world_files else []),
        )
        futures[fut] = (point, group, attempt)

    for point, group in work:
        submit(point, group, 1)
    try:
        while futures:
            finished, _ = wait(list(futures), return_when=FIRST_COMPLETED)
            for fut in finished:
                point, group, attempt = futures.pop(fut)
                if fut.cancelled():
                    continue
                try:
                    node, (outcome, files) = fut.result()
                except Exception as e:  # a task that died (worker lost, import error) still leaves rows
                    node, files = "?", {}
                    outcome = [
                        (
                            results.result_row(t, error="runner: %s: %s" % (type(e).__name__, str(e)[:200])),
                            {"trial_id": t.trial_id},
                        )
                        for t in group
                    ]
                _write_files(os.path.join(out_dir, "points", point.id), files, current)
                if changed is None:
                    now = sweep_provenance(spec, engine, trial_engine)
                    if now["id"] != current["id"]:
                        changed = "; ".join(prov.differences(current, now))
                        for f in futures:
                            f.cancel()
                        print(
                            "sweep: the code or configuration changed during the run (%s): trials finishing from "
                            "now on are error rows, the others are not started" % changed,
                            file=sys.stderr,
                        )
                if changed:
                    for row, _ in outcome:
                        row.update(
                            status="error", reason="code or configuration changed during the run: " + changed[:300]
                        )
                retry = [t for t, (row, _) in zip(group, outcome) if row["status"] != "ok" and not changed]
                for row, timing in outcome:
                    row.update(point.values, point=point.id, provenance=current["id"])
                    rows[(point.id, row["trial_id"])] = row
                    timing.update(point=point.id, node=node, attempt=attempt)
                    timings.append(timing)
                    _append_timing(os.path.join(out_dir, "timing.csv"), timing)
                write_sweep_csv(csv_path, spec, list(rows.values()))
                if retry and attempt == 1:
                    submit(point, retry, 2)
                else:
                    failed += [rows[(point.id, t.trial_id)] for t in retry]
                if changed:
                    failed += [rows[(point.id, t.trial_id)] for t in group]
                bar.set_postfix_str("%s %s" % (point.id, outcome[-1][0]["reason"][:24]), refresh=False)
                bar.update(len(group) - (len(retry) if attempt == 1 else 0))
    except KeyboardInterrupt:
        engine.interrupt()
        raise
    finally:
        bar.close()
    return list(rows.values()), timings, failed


# --- command line -----------------------------------------------------------------------------------
def add_run_arguments(ap, what="point"):
    """The options every study of points shares (sweep, sensitivity, calibrate): engine, pool, jobs, ..."""
    ap.add_argument(
        "--engine",
        default="inproc",
        type=one_of(runner.ENGINES),
        metavar="inproc|graph",
        help="what runs a batch: inproc (default): the in-process engine; graph: a roslaunch of the "
        'node graph (docs/experiments.md "Two engines")',
    )
    ap.add_argument(
        "--pool",
        type=one_of(("ray", "local")),
        default="ray",
        metavar="ray|local",
        help="where batches run: ray (default): an embedded Ray, or the cluster of --address; local: "
        "a pool of --jobs workers",
    )
    ap.add_argument("--address", default=None, metavar="auto|HOST:PORT", help="join this Ray cluster")
    ap.add_argument(
        "--jobs", "-j", type=positive(int), default=1, help="parallel batches on this machine (not with --address)"
    )
    ap.add_argument("--limit", type=positive(int), default=None, metavar="N", help="run only the first N %ss" % what)
    ap.add_argument("--out", default=results.RESULTS_DIR, help="results root (default: the package's results/)")
    ap.add_argument("--launch", nargs="+", default=None, metavar="ARG", help="as run_experiments --launch")
    ap.add_argument("--batch", type=positive(int), default=10, metavar="N", help="as run_experiments --batch")
    ap.add_argument("--timeout", type=positive(float), default=120.0, help="wall seconds per trial before it is killed")
    ap.add_argument("--fresh", action="store_true", help="start over: the old results/<name>/ is moved aside")
    ap.add_argument("--list", action="store_true", help="print the %ss and the estimated cost, and exit" % what)
    ap.add_argument("--analyse-only", action="store_true", help="only figures and report from the rows on disk")
    ap.add_argument("--no-progress", action="store_true")


def check_start(args, prog):
    """2 (printed) when the environment or the cluster address cannot run anything, else None."""
    if shutil.which("roslaunch") is None:
        return refused(prog, "roslaunch not on PATH (source the workspace: make experiments)")
    if args.address and not args.list:
        try:
            check_address(args.address)  # the quickest check first
        except EngineError as e:
            return refused(prog, e)
    return None


def start(args, prog, load):
    """(spec, None) once the environment checks (check_start) and load(args.spec, ...) gives a spec; else
    (None, the exit status), the refusal printed."""
    status = check_start(args, prog)
    if status:
        return None, status
    try:
        return load(args.spec, args.launch, check_launch=not args.list, out_root=args.out), None
    except SweepError as e:
        return None, refused(prog, e)


def check_engine(spec, args, prog, points=None):
    """2 (printed) when the trial engine cannot run the points' trials, else None."""
    problem = (
        None
        if args.list
        else runner.engine_problem(
            args.engine,
            [t for p in (points if points is not None else spec["points"]) for t in p.trials],
            spec["launch"],
        )
    )
    if problem:
        return refused(prog, "--engine %s: %s" % (args.engine, problem))
    return None


def open_engine(args, prog):
    """(engine, None) or (None, 2) with the reason printed."""
    try:
        return make_engine(args.pool, args.jobs, args.address, processes=args.engine == "inproc"), None
    except EngineError as e:
        return None, refused(prog, e)


def run_points(spec, args, prog, engine, limit=None, fresh=None):
    """run_sweep of the spec's points (the first `limit`) on an open engine, with the summary line;
    (rows, timings, failed, status): status 2 (refused), 130 (interrupted) or None."""
    start = time.monotonic()
    try:
        rows, timings, failed = run_sweep(
            spec,
            engine,
            args.out,
            args.batch,
            args.timeout,
            not args.no_progress,
            args.fresh if fresh is None else fresh,
            limit,
            args.engine,
        )
    except CampaignError as e:
        return None, None, None, refused(prog, e)
    except KeyboardInterrupt:
        return None, None, None, interrupted(prog, "sweep.csv")
    wall = time.monotonic() - start
    ran = len({(t["point"], t["trial_id"]) for t in timings})
    print(
        "%s: %d trials run in %.1f s wall (%.2f s per trial, %s)"
        % (
            prog,
            ran,
            wall,
            wall / ran if ran else 0.0,
            engine.describe() if engine.name == "local" else "Ray, %d CPU(s)" % engine.jobs,
        )
    )
    for r in failed:
        print("%s: not finished: %s %s: %s" % (prog, r["point"], r["trial_id"], r["reason"]), file=sys.stderr)
    return rows, timings, failed, None


def main(argv=None):
    ap = Parser(
        prog="run_experiments sweep",
        description="Runs a sensitivity sweep (a YAML "
        "spec over node parameters, launch arguments, worlds and suites) through "
        "sim.launch, resumable; writes results/<sweep>/: sweep.csv, figures/, report.md.",
    )
    ap.add_argument("spec", help="name under config/experiments/ or a YAML path")
    add_run_arguments(ap)
    args = ap.parse_args(argv)
    spec, status = start(args, "sweep", load_sweep)
    if status:
        return status
    status = check_engine(spec, args, "sweep")
    if status:
        return status
    if args.list:
        for p in spec["points"][: args.limit] if args.limit else spec["points"]:
            print("%s  %d trials  %s" % (p.id, len(p.trials), results.point_label(p.values)))
        return 0
    from hybrid_sa.campaigns import sweep_report

    runner.interruptible()
    failed = []
    if not args.analyse_only:
        engine, status = open_engine(args, "sweep")
        if status:
            return status
        print(
            "sweep: %s: %d points, %s engine, pool: %s"
            % (spec["name"], len(spec["points"]), args.engine, engine.describe())
        )
        try:
            _, _, failed, status = run_points(spec, args, "sweep", engine, args.limit)
        finally:
            engine.close()
        if status:
            return status
    report = sweep_report.analyse(spec, args.out)
    print("sweep: %s" % (report or "no finished trials"))
    return TRIALS_FAILED if failed else OK

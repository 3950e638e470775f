"""Global sensitivity of chapter 3's findings (ROS-free): `run_experiments sensitivity <spec>` (issue 31).

SALib draws the points (Morris elementary-effect trajectories, or Sobol' / Saltelli samples) over
factors given in a spec; each point is a sweep point (hybrid_sa.campaigns.sweep): the same schema checks before
anything starts, the same batches on Ray or a local pool, the same resume, provenance and sweep.csv.
The analysis maps each complete point's rows to outputs and SALib analyses each output:

- per finding of config/experiments/thesis_findings.yaml (hybrid_sa.campaigns.findings.compare, through
  sweep_report.point_findings, series included): 1 where it holds ("reproduced", or "holds by
  construction of the protocol"), 0 where not; a finding not measured by the point's trials is
  no output. A point running a subset of the suite's trials (`only:`) is judged by counts scaled to
  that subset (subset_findings);
- per (architecture, sim): the success rate and the mean time.

A spec (config/experiments/<name>.yaml or a path):

    name: morris                 # results/<name>/ (default: the file stem)
    method: morris               # morris | sobol (SALib.sample / SALib.analyze of that name)
    suite: thesis                # every point runs this suite's trials ...
    only: {sim: [sim1, sim2, sim3, sim4]}   # ... selected as with --only
    trajectories: 10             # morris: r (>= 2); points = r x (factors + 1)
    levels: 4                    # morris: p, the grid levels (even, >= 2)
    base_samples: 64             # sobol: N (a power of 2, >= 16); points = N x (factors + 2), or
    second_order: false          #   N x (2 factors + 2) with second-order indices
    seed: 31
    factors:
      v_o:                       # a short name (tables, figures)
        keys: [sim_input/speed]  # the sweep parameter(s) it sets, all to the same value
        uniform: [0.05, 0.15]    # uniform | log_uniform | integers: [lo, hi]; values: [a, b, ...] (ordered)
        why: ...                 # required: the range's basis in the thesis's text or in physics

Keys are those of a sweep (`<node>/<key>`, `launch/<argument>`, `geometry/passage_width`). Points
are p0000, p0001, ... in SALib's order (a Morris trajectory is factors + 1 consecutive points, a
Sobol' block factors + 2); `--limit N` runs the first N points, and the analysis uses the complete
trajectories (Morris) or the leading complete blocks (Sobol'). Values are rounded to 4 significant
digits, integers and listed values taken from the factor's interval as floor (the top end clamped).

Outputs in results/<name>/: the sweep's files, outputs.csv (a row a complete point: its factor
values, its outputs), indices.csv and indices.json (per output and factor: Morris mu, mu*, mu*_conf,
sigma; Sobol S1, S1_conf, ST, ST_conf), figures/ (mu*-sigma or S1/ST bars per output group, success
rate along the one or two most influential factors) and report.md.

Cost: points x trials per point x PER_TRIAL_S[engine] / jobs, printed before anything runs and by
--list (PER_TRIAL_S measured on this 2-core machine; --per-trial gives another).
"""

import copy
import csv
import json
import math
import os
import pkgutil

import numpy as np

from hybrid_sa.campaigns import findings as thesis_findings
from hybrid_sa.campaigns import results, sweep
from hybrid_sa.campaigns import suite as suites
from hybrid_sa.campaigns.campaign import OK, TRIALS_FAILED
from hybrid_sa.protocol.arguments import Parser, nearest, positive
from hybrid_sa.protocol.params import load_yaml

METHODS = ("morris", "sobol")
DISTRIBUTIONS = ("uniform", "log_uniform", "integers", "values")
MIN_TRAJECTORIES = 2  # Morris: sigma needs two elementary effects per factor
MIN_SOBOL_N = 16  # Sobol': fewer base samples make the bootstrap intervals meaningless
# [s wall] per trial and job, measured here (2 cores): the in-process engine 1.8 s (morris.yaml's first 4
# points, 64 single-trial batches in 57.6 s with --jobs 2: ~1.5 s ticking + ~0.8 s a batch's start-up with
# the first cloud's map memoised, hybrid_sa.ros.inproc.perceived_map); the graph from the sensitivity
# sweep of docs/sweeps.md (2.49 s a trial with 2 jobs, i.e. ~5 s a trial per job).
PER_TRIAL_S = {"inproc": 1.8, "graph": 5.0}
OUTPUT_GROUPS = ("finding", "success", "time")
TOP = 3


class StudyError(sweep.SweepError):
    """A study spec that must not start; the message names every problem."""


# --- the spec -------------------------------------------------------------------------------------
def salib_methods():
    """The analysis methods SALib offers (its SALib.analyze modules)."""
    import SALib.analyze

    return sorted(m.name for m in pkgutil.iter_modules(SALib.analyze.__path__) if not m.name.startswith("_"))


def method_problems(spec):
    method = spec.get("method")
    if method in METHODS:
        return []
    offered = salib_methods()
    if method in offered:
        return ["method: %r: offered by SALib, but this tool runs %s" % (method, " and ".join(METHODS))]
    return [
        "method: %r: SALib offers no such method (%s; its methods: %s; here: %s)"
        % (method, nearest(str(method), offered), ", ".join(offered), ", ".join(METHODS))
    ]


def is_integer(v):
    return isinstance(v, int) and not isinstance(v, bool)


def sample_problems(spec):
    """Too few samples for the method, named."""
    out = []
    if spec.get("method") == "morris":
        r, p = spec.get("trajectories"), spec.get("levels", 4)
        if not (is_integer(r) and r >= MIN_TRAJECTORIES):
            out.append(
                "trajectories: %r; Morris needs an integer r >= %d (sigma needs two elementary effects "
                "per factor)" % (r, MIN_TRAJECTORIES)
            )
        if not (is_integer(p) and p >= 2 and p % 2 == 0):
            out.append("levels: %r; Morris needs an even integer >= 2" % p)
    elif spec.get("method") == "sobol":
        n = spec.get("base_samples")
        if not (is_integer(n) and n >= MIN_SOBOL_N and n & (n - 1) == 0):
            out.append(
                "base_samples: %r; Sobol' needs N a power of 2 and >= %d (the Sobol' sequence's balance "
                "holds at powers of 2)" % (n, MIN_SOBOL_N)
            )
        if not isinstance(spec.get("second_order", False), bool):
            out.append("second_order: %r; expected true or false" % spec.get("second_order"))
    return out


def parse_factors(spec):
    """[(name, keys, kind, args, why)] of the spec's factors; problems (a list) of their shapes."""
    factors, problems = [], []
    raw = spec.get("factors")
    if not isinstance(raw, dict) or len(raw) < 2:
        return [], ["factors: a mapping of at least two factors (name: {keys, a distribution, why})"]
    for name, f in raw.items():
        if not isinstance(f, dict):
            problems.append(
                "factors.%s: expected {keys: [...], uniform|log_uniform|integers|values: ..., why: ...}" % name
            )
            continue
        keys = f.get("keys", [f["key"]] if "key" in f else None)
        kinds = [k for k in DISTRIBUTIONS if k in f]
        unknown = set(f) - set(DISTRIBUTIONS) - {"keys", "key", "why", "group"}
        if unknown:
            problems.append("factors.%s: unknown field(s) %s" % (name, ", ".join(sorted(unknown))))
        if not (isinstance(keys, list) and keys and all(isinstance(k, str) for k in keys)):
            problems.append("factors.%s: keys: a list of sweep parameters (e.g. [ca/t_max])" % name)
            continue
        if len(kinds) != 1:
            problems.append("factors.%s: exactly one of %s" % (name, ", ".join(DISTRIBUTIONS)))
            continue
        if not isinstance(f.get("why"), str) or not f["why"].strip():
            problems.append("factors.%s: why: the range's basis (the thesis's text or physics) is required" % name)
        kind, args = kinds[0], f[kinds[0]]
        if kind == "values":
            if not (isinstance(args, list) and len(args) >= 2):
                problems.append("factors.%s: values: a list of at least two values" % name)
                continue
            bad = [v for v in args if isinstance(v, dict) and set(v) != set(keys)]
            if bad:
                problems.append(
                    "factors.%s: values: a mapping value must give each of its keys (%s): %r"
                    % (name, ", ".join(keys), bad[0])
                )
                continue
        else:
            number = (
                (lambda v: is_integer(v))
                if kind == "integers"
                else (lambda v: isinstance(v, (int, float)) and not isinstance(v, bool))
            )
            if not (isinstance(args, list) and len(args) == 2 and all(number(v) for v in args) and args[0] < args[1]):
                problems.append(
                    "factors.%s: %s: %r; expected [lo, hi] with lo < hi%s"
                    % (name, kind, args, " (integers)" if kind == "integers" else "")
                )
                continue
            if kind == "log_uniform" and args[0] <= 0:
                problems.append("factors.%s: log_uniform needs lo > 0, got %r" % (name, args[0]))
                continue
        factors.append((name, keys, kind, args, f.get("why", "")))
        if "group" in f:
            spec.setdefault("_groups", {})[name] = str(f["group"])
    seen = {}
    for name, keys, *_ in factors:
        for k in keys:
            if k in seen:
                problems.append("factors %s and %s both set %s" % (seen[k], name, k))
            seen[k] = name
    return factors, problems


def bounds(kind, args):
    """The factor's interval in SALib's space."""
    if kind == "uniform":
        return [float(args[0]), float(args[1])]
    if kind == "log_uniform":
        return [math.log(args[0]), math.log(args[1])]
    if kind == "integers":
        return [float(args[0]), float(args[1]) + 1.0]
    return [0.0, float(len(args))]


def to_value(kind, args, u):
    """A SALib sample's coordinate u -> the factor's value."""
    if kind == "uniform":
        return sweep.round_value(u)
    if kind == "log_uniform":
        return sweep.round_value(math.exp(u))
    if kind == "integers":
        return int(min(args[1], math.floor(u + 1e-9)))
    return args[int(min(len(args) - 1, math.floor(u + 1e-9)))]


def ends(kind, args):
    """The values whose schema check covers the factor's range."""
    if kind == "values" and isinstance(args[0], dict):
        return args  # mappings {key: value}: checked key by key (load_study)
    return list(args)


def problem_of(factors, groups=None):
    """SALib's problem dict; groups {factor: group} (Morris and Sobol' then move and judge each group as one,
    a factor without a group being its own)."""
    problem = {
        "num_vars": len(factors),
        "names": [f[0] for f in factors],
        "bounds": [bounds(f[2], f[3]) for f in factors],
    }
    if groups:
        problem["groups"] = [groups.get(f[0], f[0]) for f in factors]
    return problem


def effect_names(problem):
    """The names SALib reports indices for: the groups, in order of first appearance, else the factors."""
    return list(dict.fromkeys(problem["groups"])) if problem.get("groups") else list(problem["names"])


def salib_sample(spec, factors):
    """SALib's sample matrix (rows: points, columns: factors, in SALib's space)."""
    problem = problem_of(factors, spec.get("_groups"))
    seed = spec.get("seed", 0)
    if spec["method"] == "morris":
        from SALib.sample import morris

        return morris.sample(problem, spec["trajectories"], num_levels=spec.get("levels", 4), seed=seed)
    from SALib.sample import sobol

    return sobol.sample(
        problem, spec["base_samples"], calc_second_order=spec.get("second_order", False), scramble=True, seed=seed
    )


def values_of(factors, row):
    """{sweep key: value} of one sample row."""
    out = {}
    for (_name, keys, kind, args, _), u in zip(factors, row):
        v = to_value(kind, args, float(u))
        for k in keys:
            out[k] = v[k] if isinstance(v, dict) else v
    return out


def factor_values(factors, values):
    """{factor name: value} from a point's {sweep key: value}."""
    return {
        name: values[keys[0]]
        if len(keys) == 1 or kind != "values" or not isinstance(args[0], dict)
        else "/".join(str(values[k]) for k in keys)
        for name, keys, kind, args, _ in factors
    }


def load_box(spec, kind):
    """Shape checks and factors of a study or calibration spec (its own or those of `factors_from`)."""
    problems = []
    if "factors_from" in spec:
        other = sweep.spec_path(str(spec["factors_from"]))
        if not os.path.exists(other):
            raise StudyError("%s %s: factors_from: no spec %s" % (kind, spec["name"], other))
        spec["factors"] = (load_yaml(other) or {}).get("factors")
        spec["provenance_files"] = [os.path.abspath(other)]
    if "use" in spec:  # a subset of the factors (e.g. Sobol' on those Morris found to matter)
        given = spec.get("factors") or {}
        unknown = [u for u in spec["use"] if u not in given]
        if unknown:
            problems.append("use: no factor %s (factors: %s)" % (", ".join(map(str, unknown)), ", ".join(given)))
        spec["factors"] = {n: f for n, f in given.items() if n in spec["use"]}
    factors, more = parse_factors(spec)
    problems += more
    if not spec.get("suite") or not os.path.exists(suites.suite_path(str(spec["suite"]))):
        problems.append("suite: %r: give the suite whose trials every point runs" % spec.get("suite"))
    return factors, problems


def load_study(name, launch=None, check_launch=True, out_root=None):
    """The spec as a dict with its factors, SALib `problem`, sample `X` and `points`; StudyError naming every
    problem before anything runs."""
    path = sweep.spec_path(name)
    if not os.path.exists(path):
        raise StudyError(sweep.no_spec("sensitivity", name, "method"))
    spec = load_yaml(path)
    if not isinstance(spec, dict) or "method" not in spec:
        raise StudyError("%s is not a sensitivity spec (a YAML mapping with `method` and `factors`)" % path)
    sweep.prepare_spec(spec, path, launch, out_root)
    problems = method_problems(spec) + sample_problems(spec)
    factors, more = load_box(spec, "sensitivity")
    problems += more
    if problems:
        raise StudyError("sensitivity %s: %s" % (spec["name"], "; ".join(problems)))
    spec["factor_list"] = factors
    spec["parameters"] = {
        k: [v[k] if isinstance(v, dict) else v for v in ends(kind, args)]
        for _, keys, kind, args, _ in factors
        for k in keys
    }
    info = sweep.spec_info(spec, spec["parameters"])
    try:
        sweep.check_ends(spec, spec["parameters"], info)
    except sweep.SweepError as e:
        raise StudyError(str(e).replace("sweep %s:" % spec["name"], "sensitivity %s:" % spec["name"], 1)) from None
    spec["problem"] = problem_of(factors, spec.get("_groups"))
    spec["X"] = salib_sample(spec, factors)
    values = [values_of(factors, row) for row in spec["X"]]
    spec["points"] = sweep.build_points(spec, values, info, False, ["p%04d" % i for i in range(len(values))])
    if check_launch:
        check_launch_ends(spec, factors)
    return spec


def check_launch_ends(spec, factors):
    """The launch's own argument check (roslaunch --nodes) at each end of every launch factor, the others as
    the first point has them: a range's ends bound what the launch's checks see, without a roslaunch per point
    (every point has its own values)."""
    from hybrid_sa.protocol.arguments import launch_file

    if not launch_file(spec["launch"]) or not spec["points"]:
        return
    base = dict(spec["points"][0].trials[0].launch_extra)
    combos = set()
    for _, keys, kind, args, _ in factors:
        for k in keys:
            if k.startswith(sweep.LAUNCH_PREFIX):
                for v in ends(kind, args):
                    v = v[k] if isinstance(v, dict) else v
                    value = str(v).lower() if isinstance(v, bool) else str(v)
                    combos.add(tuple(sorted(dict(base, **{k[len(sweep.LAUNCH_PREFIX) :]: value}).items())))
    problems = sweep.check_launch_args(spec["launch"], sorted(combos or {tuple(sorted(base.items()))}))
    if problems:
        raise StudyError("%s %s: %s" % ("sensitivity", spec["name"], "; ".join(problems)))


def block_size(spec):
    k = len(effect_names(spec["problem"]))
    if spec["method"] == "morris":
        return k + 1
    return 2 * k + 2 if spec.get("second_order") else k + 2


# --- cost ------------------------------------------------------------------------------------------
def estimate(points, per_trial, jobs, done=0):
    """(trials, seconds) of running the points' trials (less `done` finished ones) on `jobs` workers."""
    trials = sum(len(p.trials) for p in points) - done
    return trials, trials * per_trial / max(1, jobs)


def cost_line(prog, points, args, done=0):
    per = args.per_trial or PER_TRIAL_S[args.engine]
    trials, seconds = estimate(points, per, args.jobs, done)
    return "%s: %d points, %d trials to run; estimated %s at %.2f s a trial per job (%s engine), %d job(s)" % (
        prog,
        len(points),
        trials,
        duration(seconds),
        per,
        args.engine,
        args.jobs,
    )


def duration(seconds):
    return "%.0f min" % (seconds / 60) if seconds < 5400 else "%.1f h" % (seconds / 3600)


# --- outputs of a point ----------------------------------------------------------------------------
def _trial_rows(trials):
    from hybrid_sa.campaigns.derived_worlds import source_world

    return [{"sim": t.sim, "arch": t.arch, "world": source_world(t.world)} for t in trials]


def subset_findings(data, point):
    """findings data for a point running part of its suite's trials: a failures / timeouts finding's count
    (and the failure tolerance) scaled by the share of the suite's trials of its group the point runs. A
    failures finding no whole number of the subset's trials can match (the thesis's 3 of 10 on one trial:
    0.3 +- 0.2) is left out, named in `unjudgeable`: the subset cannot judge it, which is not a failure."""
    full = _trial_rows([t for t in point.suite["trials"] if t.sim not in suites.ablations(point.suite)])
    mine = _trial_rows(point.trials)
    out = copy.deepcopy(data)
    tolerance = data.get("failure_tolerance", 2)
    out["unjudgeable"] = []
    for f in out["findings"]:
        if f["measure"] not in ("failures", "timeouts"):
            continue
        sel = {k: f.get(k) for k in ("sim", "arch", "world")}
        n_full = len(thesis_findings.select_rows(full, **sel))
        n_mine = len(thesis_findings.select_rows(mine, **sel))
        if n_full and n_mine and n_mine != n_full:
            share = n_mine / n_full
            if f["measure"] == "failures":
                f["count"] = f["count"] * share
                f["tolerance"] = tolerance * share
                if not any(abs(k - f["count"]) <= f["tolerance"] + 1e-9 for k in range(n_mine + 1)):
                    out["unjudgeable"].append(f["finding"])  # e.g. 3 of 10 on one trial: no count fits
            else:
                f["at_least"] = f["at_least"] * share
    out["findings"] = [f for f in out["findings"] if f["finding"] not in out["unjudgeable"]]
    return out


def holds(verdict):
    """1 / 0 / nan of a finding's verdict."""
    if verdict in (thesis_findings.REPRODUCED, thesis_findings.BY_CONSTRUCTION):
        return 1.0
    return 0.0 if verdict == thesis_findings.NOT_REPRODUCED else float("nan")


def point_outputs(point, rows, point_dir, data):
    """{output: value} of one complete point: 'finding: <finding>' 0/1 (nan: not measured), 'success: <arch>
    <sim>' (rate) and 'time: <arch> <sim>' (mean, s) per architecture and sim of the point's trials."""
    from hybrid_sa.campaigns import sweep_report

    out = {}
    for finding, _, _, verdict, _ in sweep_report.point_findings(point, rows, point_dir, subset_findings(data, point)):
        out["finding: " + finding] = holds(verdict)
    ok = results.ok_rows(rows)
    ablations = suites.ablations(point.suite)
    for arch in suites.ARCH_ORDER:
        for sim in sorted({r["sim"] for r in ok if r["sim"] not in ablations}):
            g = [r for r in ok if r["arch"] == arch and r["sim"] == sim]
            if g:
                out["success: %s %s" % (arch, sim)] = float(np.mean([float(r["success"]) for r in g]))
                out["time: %s %s" % (arch, sim)] = float(np.mean([float(r["time_s"]) for r in g]))
    return out


def outputs_table(spec, out_dir, data=None):
    """({point id: {output: value}} of the complete points, [incomplete point ids])."""
    from hybrid_sa.campaigns import sweep_report

    data = data or thesis_findings.load_findings()
    rows = results.read_trials_csv(os.path.join(out_dir, "sweep.csv"))
    complete, incomplete = sweep_report.complete_points(spec, rows)
    return {p.id: point_outputs(p, g, os.path.join(out_dir, "points", p.id), data) for p, g in complete}, incomplete


# --- the analysis ------------------------------------------------------------------------------------
def usable_rows(spec, outputs):
    """Indices of the sample rows the analysis may use: whole Morris trajectories / leading Sobol' blocks."""
    size, ids = block_size(spec), [p.id for p in spec["points"]]
    blocks = [list(range(i, i + size)) for i in range(0, len(ids) - size + 1, size)]
    whole = [b for b in blocks if all(ids[i] in outputs for i in b)]
    if spec["method"] == "sobol":  # Saltelli's estimator pairs rows within a block; keep the leading run
        lead = []
        for b in blocks:
            if b not in whole:
                break
            lead.append(b)
        whole = lead
    return [i for b in whole for i in b]


def analyse_outputs(spec, X, Y, names):
    """[{output, factor, method, ...indices}] from SALib for each output column of Y without a nan."""
    problem = spec["problem"]
    rows = []
    seed = spec.get("seed", 0)
    for j, name in enumerate(names):
        y = Y[:, j]
        if not len(y) or not np.all(np.isfinite(y)):
            continue
        if spec["method"] == "morris":
            from SALib.analyze import morris

            res = morris.analyze(problem, X, y, num_levels=spec.get("levels", 4), seed=seed, print_to_console=False)
            for i, f in enumerate(effect_names(problem)):
                rows.append(
                    {
                        "output": name,
                        "factor": f,
                        "method": "morris",
                        "mu": float(res["mu"][i]),
                        "mu_star": float(res["mu_star"][i]),
                        "mu_star_conf": float(res["mu_star_conf"][i]),
                        "sigma": float(res["sigma"][i]),
                    }
                )
        else:
            from SALib.analyze import sobol

            if np.ptp(y) == 0:  # a constant output: no variance to share out
                res = {k: np.zeros(len(effect_names(problem))) for k in ("S1", "S1_conf", "ST", "ST_conf")}
            else:
                res = sobol.analyze(
                    problem, y, calc_second_order=spec.get("second_order", False), seed=seed, print_to_console=False
                )
            for i, f in enumerate(effect_names(problem)):
                rows.append(
                    {
                        "output": name,
                        "factor": f,
                        "method": "sobol",
                        "S1": float(res["S1"][i]),
                        "S1_conf": float(res["S1_conf"][i]),
                        "ST": float(res["ST"][i]),
                        "ST_conf": float(res["ST_conf"][i]),
                    }
                )
    return rows


def influence(spec, indices, group=None):
    """[(factor, score)] most influential first: the mean over outputs (of a group) of mu* scaled by the
    output's largest mu* (Morris) or of ST (Sobol')."""
    key = "mu_star" if spec["method"] == "morris" else "ST"
    by_output = {}
    for r in indices:
        if group is None or r["output"].startswith(group + ":"):
            by_output.setdefault(r["output"], {})[r["factor"]] = r[key]
    scores = {f: [] for f in effect_names(spec["problem"])}
    for per in by_output.values():
        top = max(per.values()) if spec["method"] == "morris" else 1.0
        for f, v in per.items():
            scores[f].append(v / top if top > 0 else 0.0)
    return sorted(((f, float(np.mean(v)) if v else 0.0) for f, v in scores.items()), key=lambda x: -x[1])


ROBUST = 0.9  # a finding holding at >= this share of the points is robust over the box, <= 1 - it rarely holds


def robustness(share):
    """A finding's word for the share of points at which it holds."""
    if share == 1.0:
        return "holds at every point"
    if share == 0.0:
        return "never holds"
    if share >= ROBUST:
        return "robust"
    return "rarely holds" if share <= 1.0 - ROBUST else "hinges"


def finding_rows(spec, table, indices, top=TOP):
    """[(finding, share of points where it holds, points judged, word, top factors)] of every finding output:
    how often it holds over the points, and the factors that change it most (mu* or ST, with the interval)."""
    key, conf = ("mu_star", "mu_star_conf") if spec["method"] == "morris" else ("ST", "ST_conf")
    out = []
    for o in sorted({o for t in table.values() for o in t if o.startswith("finding: ")}):
        values = [t[o] for t in table.values() if o in t and np.isfinite(t[o])]
        if not values:
            continue
        share = float(np.mean(values))
        rs = sorted([r for r in indices if r["output"] == o and r[key] > 0], key=lambda r: -r[key])[:top]
        word = robustness(share)
        out.append(
            (
                o[len("finding: ") :],
                share,
                len(values),
                word,
                "; ".join("%s %.2f ± %.2f" % (r["factor"], r[key], r[conf]) for r in rs) or "none",
            )
        )
    return out


def unjudgeable(spec, data=None):
    """The findings a spec's points cannot judge on their subset of the suite's trials (subset_findings)."""
    if not spec.get("points"):
        return []
    return subset_findings(data or thesis_findings.load_findings(), spec["points"][0])["unjudgeable"]


def all_hold_line(table):
    """How many points have every finding they judge holding, and the most findings any point has."""
    judged = {i: [v for o, v in t.items() if o.startswith("finding: ") and np.isfinite(v)] for i, t in table.items()}
    judged = {i: v for i, v in judged.items() if v}
    if not judged:
        return "no point judges a finding"
    every = sorted(i for i, v in judged.items() if all(x == 1.0 for x in v))
    best = max(judged, key=lambda i: (sum(judged[i]), -len(judged[i])))
    return "%d of the %d points%s; the most at one point: %d of %d (%s)" % (
        len(every),
        len(judged),
        " (%s)" % ", ".join(every[:10]) if every else "",
        int(sum(judged[best])),
        len(judged[best]),
        best,
    )


GRAPH_ROWS = ("experiments: one smoke trial via sim.launch (wall)", "engines: graph tick, one worker")


def graph_costs(root=None):
    """(s a launch's start-up with a short trial, ms a tick) of the node graph from the published benchmarks
    (docs/results/benchmarks/bench.json), or None."""
    from hybrid_sa.protocol.provenance import PACKAGE_ROOT

    try:
        with open(os.path.join(root or PACKAGE_ROOT, "docs", "results", "benchmarks", "bench.json")) as f:
            rows = json.load(f)["rows"]
    except (OSError, ValueError, KeyError):
        return None
    found = [next((float(r[1]) for r in rows if r[0].startswith(name)), None) for name in GRAPH_ROWS]
    return None if None in found else (found[0] / 1000.0, found[1])


def cost_rows(out_dir, root=None):
    """[(what, value)] of what the study's batches cost: from timing.csv (every batch this folder's runs
    ran, retries included) and, for the graph, an estimate from the published benchmarks."""
    timing = results.read_timing_csv(os.path.join(out_dir, "timing.csv"))
    if not timing:
        return []
    share = [1.0 / max(1, r.get("trials_in_launch") or 1) for r in timing]  # a row's part of its batch
    worker_s = sum((r.get("launch_wall_s") or 0) * k for r, k in zip(timing, share))
    batches = round(sum(share))
    ticks = sum(r.get("ticks") or 0 for r in timing)
    out = [
        ("batches, trials", "%d, %d" % (batches, len(timing))),
        (
            "in-process: worker-seconds (the batches' wall time summed)",
            "%.0f s (%.2f s a trial)" % (worker_s, worker_s / len(timing)),
        ),
        ("in-process: wall on 2 workers (this 2-core machine), at least", duration(worker_s / 2)),
    ]
    graph = graph_costs(root)
    if graph:
        start, tick_ms = graph
        est = batches * start + ticks * tick_ms / 1000.0
        out.append(
            (
                "graph, estimated: a launch per batch (%.1f s with a short trial) + %.3f ms a tick "
                "(docs/results/benchmarks/bench.json), on 2 workers" % (start, tick_ms),
                duration(est / 2),
            )
        )
    return out


def _safe(name):
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)


def figure_indices(spec, indices, group, path):
    """Morris: mu*-sigma scatter per output of the group; Sobol': S1 and ST bars with their intervals."""
    from hybrid_sa.campaigns import figures

    outputs = sorted({r["output"] for r in indices if r["output"].startswith(group + ":")})
    if not outputs:
        return None
    ncols = min(4, len(outputs))
    nrows = int(math.ceil(len(outputs) / ncols))
    fig, axes = figures.new_figure(nrows, ncols, width=3.4, height=2.8)
    for ax, out in zip(axes.flat, outputs):
        rs = [r for r in indices if r["output"] == out]
        if spec["method"] == "morris":
            ax.errorbar(
                [r["mu_star"] for r in rs],
                [r["sigma"] for r in rs],
                xerr=[r["mu_star_conf"] for r in rs],
                fmt="o",
                ms=3,
                lw=0.6,
            )
            for r in rs:
                ax.annotate(r["factor"], (r["mu_star"], r["sigma"]), fontsize=6)
            ax.set_xlabel("mu*", fontsize=7)
            ax.set_ylabel("sigma", fontsize=7)
        else:
            x = np.arange(len(rs))
            ax.bar(x - 0.2, [r["S1"] for r in rs], 0.4, yerr=[r["S1_conf"] for r in rs], label="S1")
            ax.bar(x + 0.2, [r["ST"] for r in rs], 0.4, yerr=[r["ST_conf"] for r in rs], label="ST")
            ax.set_xticks(x, [r["factor"] for r in rs], rotation=70, fontsize=6)
            ax.legend(fontsize=6)
        ax.set_title(out[:48], fontsize=7)
    for ax in list(axes.flat)[len(outputs) :]:
        ax.set_visible(False)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig.savefig(path, dpi=90)
    return path


def figure_along(spec, table, factors, path, bins=5):
    """Success rate per architecture (over every sim) along each of the given factors."""
    from hybrid_sa.campaigns import figures

    ids = sorted(table)
    if not ids or not factors:
        return None
    archs = sorted(
        {o.split()[1] for t in table.values() for o in t if o.startswith("success:")},
        key=lambda a: suites.ARCH_ORDER.index(a) if a in suites.ARCH_ORDER else 99,
    )
    points = {p.id: p for p in spec["points"]}
    first = dict(zip(spec["problem"].get("groups") or spec["problem"]["names"], spec["problem"]["names"]))
    fig, axes = figures.new_figure(1, len(factors), width=3.8, height=2.8)
    for ax, f in zip(axes.flat, factors):
        try:
            x = np.array(
                [
                    float(
                        np.asarray(factor_values(spec["factor_list"], points[i].values)[first.get(f, f)], float).mean()
                    )
                    for i in ids
                ]
            )
        except (TypeError, ValueError):  # listed values that are no numbers: their order
            continue
        for arch in archs:
            y = np.array(
                [
                    np.mean([v for o, v in table[i].items() if o.startswith("success: %s " % arch)] or [np.nan])
                    for i in ids
                ]
            )
            edges = np.unique(np.quantile(x, np.linspace(0, 1, bins + 1)))
            if len(edges) < 2:
                continue
            idx = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, len(edges) - 2)
            centres = [(edges[k] + edges[k + 1]) / 2 for k in range(len(edges) - 1)]
            means = [np.nanmean(y[idx == k]) if np.any(idx == k) else np.nan for k in range(len(edges) - 1)]
            ax.plot(centres, means, "o-", ms=3, label=thesis_findings.LABELS.get(arch, arch))
        ax.set_xlabel(f, fontsize=8)
        ax.set_ylabel("success rate", fontsize=8)
        ax.set_ylim(-0.05, 1.05)
        ax.legend(fontsize=6)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig.savefig(path, dpi=90)
    return path


def analyse(spec, out_root=results.RESULTS_DIR, data=None):
    """outputs.csv, indices.csv/json, figures/ and report.md of results/<name>/; None without a usable
    trajectory or block."""
    from hybrid_sa.campaigns.report import md_table

    out_dir = os.path.join(out_root, spec["name"])
    table, incomplete = outputs_table(spec, out_dir, data)
    use = usable_rows(spec, table)
    if not use:
        return None
    ids = [spec["points"][i].id for i in use]
    names = sorted({o for i in ids for o in table[i]}, key=lambda o: (OUTPUT_GROUPS.index(o.split(":")[0]), o))
    Y = np.array([[table[i].get(o, np.nan) for o in names] for i in ids], float)
    X = np.asarray(spec["X"])[use]
    indices = analyse_outputs(spec, X, Y, names)
    fnames = spec["problem"]["names"]
    with open(os.path.join(out_dir, "outputs.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["point"] + fnames + names)
        points = {p.id: p for p in spec["points"]}
        for i in sorted(table):
            fv = factor_values(spec["factor_list"], points[i].values)
            w.writerow([i] + [fv[n] for n in fnames] + [table[i].get(o, "") for o in names])
    cols = ["output", "factor", "method"] + (
        ["mu", "mu_star", "mu_star_conf", "sigma"] if spec["method"] == "morris" else ["S1", "S1_conf", "ST", "ST_conf"]
    )
    with open(os.path.join(out_dir, "indices.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, lineterminator="\n")
        w.writeheader()
        w.writerows(indices)
    unmeasured = [o for j, o in enumerate(names) if not np.all(np.isfinite(Y[:, j]))]
    with open(os.path.join(out_dir, "indices.json"), "w") as f:
        json.dump(
            {
                "method": spec["method"],
                "factors": fnames,
                "points_used": ids,
                "indices": indices,
                "not_measured": unmeasured,
            },
            f,
            indent=1,
        )
    drawn = [
        figure_indices(spec, indices, g, os.path.join(out_dir, "figures", "%s_%s.png" % (spec["method"], g)))
        for g in OUTPUT_GROUPS
    ]
    top = [f for f, _ in influence(spec, indices, "success")[:2]]
    drawn.append(figure_along(spec, table, top, os.path.join(out_dir, "figures", "success_along.png")))
    key, conf = ("mu_star", "mu_star_conf") if spec["method"] == "morris" else ("ST", "ST_conf")
    costs = cost_rows(out_dir)
    body = []
    for o in names:
        rs = sorted([r for r in indices if r["output"] == o], key=lambda r: -r[key])
        if rs:
            body.append((o, "; ".join("%s %.3g ± %.2g" % (r["factor"], r[key], r[conf]) for r in rs[:TOP])))
    method = (
        "Morris elementary effects (r = %d, %d levels)" % (spec["trajectories"], spec.get("levels", 4))
        if spec["method"] == "morris"
        else "Sobol' indices (N = %d%s)" % (spec["base_samples"], ", second order" if spec.get("second_order") else "")
    )
    parts = [
        "# Sensitivity `%s`: %s\n" % (spec["name"], method),
        "%d of %d points complete, %d used (%s)%s; suite %s%s. Generated from `sweep.csv` by "
        "hybrid_sa.campaigns.sensitivity (SALib).\n"
        % (
            len(table),
            len(spec["points"]),
            len(ids),
            "whole trajectories" if spec["method"] == "morris" else "leading whole blocks",
            ", incomplete: %s" % ", ".join(incomplete[:10]) if incomplete else "",
            spec["suite"],
            ", only %s" % spec["only"] if spec.get("only") else "",
        ),
        "## Factors\n",
        md_table(
            ("factor", "sets", "range", "why"),
            [(n, ", ".join(k), "%s %s" % (kind, args), why) for n, k, kind, args, why in spec["factor_list"]],
        ),
        "",
        "## Most influential factors\n",
        "Overall (%s, each output scaled to its largest, averaged): %s\n"
        % (
            "mu*" if spec["method"] == "morris" else "ST",
            ", ".join("%s %.2f" % fs for fs in influence(spec, indices)[:5]),
        ),
        "## Chapter 3's findings over the box\n",
        "Each finding of config/experiments/thesis_findings.yaml: the share of the points at which it holds "
        "(reproduced, or by construction of the protocol; %s), and the factors that change it most (%s, with "
        "the 95 %% interval). %s\n"
        % (
            "robust: >= %.0f %%, rarely: <= %.0f %%, hinges: between" % (100 * ROBUST, 100 * (1 - ROBUST)),
            "mu*" if key == "mu_star" else "ST",
            "The points are Morris trajectories on a %d-level grid, not a uniform sample of the box; for a 0/1 "
            "output mu* x %.3g is the share of a factor's steps that flip it."
            % (spec.get("levels", 4), spec.get("levels", 4) / (2.0 * (spec.get("levels", 4) - 1)))
            if spec["method"] == "morris"
            else "The points are Sobol' / Saltelli samples of the box.",
        ),
        md_table(
            ("finding", "holds at", "points", "over the box", "changed most by"),
            [
                (f, "%.0f %%" % (100 * share), n, word, tops)
                for f, share, n, word, tops in finding_rows(spec, table, indices)
            ],
        ),
        "",
        "Points at which every finding they judge holds at once: %s.\n" % all_hold_line(table),
        "Findings these trials cannot judge (no whole number of their trials matches the thesis's count "
        "scaled to them): %s.\n" % ("; ".join(unjudgeable(spec)) or "none"),
        "## Per output (top %d by %s, with the 95 %% interval)\n" % (TOP, "mu*" if key == "mu_star" else "ST"),
        "Findings: 1 where the finding holds (reproduced, or by construction of the protocol), 0 where not; "
        "success: rate; time: mean [s].\n",
        md_table(("output", "factors"), body),
        "",
        "Not measured at every point used (the study's trials do not judge them): %s.\n"
        % ("; ".join(unmeasured) or "none"),
        "Full indices: `indices.csv`, `indices.json`; every point's outputs: `outputs.csv`.\n",
        "## Cost\n",
        md_table(("", ""), costs) if costs else "No timing.csv.",
        "",
        "## Figures\n",
    ]
    parts += ["![%s](%s)\n" % (os.path.basename(f), os.path.relpath(f, out_dir)) for f in drawn if f]
    path = os.path.join(out_dir, "report.md")
    with open(path, "w") as f:
        f.write("\n".join(parts))
    return path


# --- command line -----------------------------------------------------------------------------------
def add_cost_argument(ap):
    ap.add_argument(
        "--per-trial",
        type=positive(float),
        default=None,
        metavar="S",
        help="seconds a trial per job for the cost estimate (default: measured here, %s)"
        % ", ".join("%s %.1f" % kv for kv in PER_TRIAL_S.items()),
    )


def done_trials(spec, out_root):
    rows = results.read_trials_csv(os.path.join(out_root, spec["name"], "sweep.csv"))
    ids = {(p.id, t.trial_id) for p in spec["points"] for t in p.trials}
    return sum(1 for r in rows if r.get("status") == "ok" and (r["point"], r["trial_id"]) in ids)


def main(argv=None):
    ap = Parser(
        prog="run_experiments sensitivity",
        description="Global sensitivity (SALib: Morris or Sobol') of "
        "chapter 3's findings and metrics over the factors of a spec; every point a sweep point "
        "(resumable, Ray); writes results/<name>/: sweep.csv, outputs.csv, indices.csv, figures/, report.md.",
    )
    ap.add_argument("spec", help="name under config/experiments/ or a YAML path")
    sweep.add_run_arguments(ap)
    add_cost_argument(ap)
    args = ap.parse_args(argv)
    prog = "sensitivity"
    spec, status = sweep.start(args, prog, load_study)
    if status:
        return status
    points = spec["points"][: args.limit] if args.limit else spec["points"]
    status = sweep.check_engine(spec, args, prog, points)
    if status:
        return status
    print(cost_line(prog, points, args, done_trials(spec, args.out)))
    if args.list:
        for name, keys, kind, a, _ in spec["factor_list"]:
            print("factor %s: %s %s -> %s" % (name, kind, a, ", ".join(keys)))
        for p in points:
            print(
                "%s  %d trials  %s"
                % (p.id, len(p.trials), results.point_label(factor_values(spec["factor_list"], p.values)))
            )
        return 0
    sweep.runner.interruptible()
    failed = []
    if not args.analyse_only:
        engine, status = sweep.open_engine(args, prog)
        if status:
            return status
        print(
            "%s: %s (%s): %d points, %s engine, pool: %s"
            % (prog, spec["name"], spec["method"], len(points), args.engine, engine.describe())
        )
        try:
            _, _, failed, status = sweep.run_points(spec, args, prog, engine, args.limit)
        finally:
            engine.close()
        if status:
            return status
    report = analyse(spec, args.out)
    print("%s: %s" % (prog, report or "no whole %s yet" % ("trajectory" if spec["method"] == "morris" else "block")))
    return TRIALS_FAILED if failed else OK

"""Calibration (ROS-free): `run_experiments calibrate <spec>` (issue 31, item 3). Is there a region of
the plausible box where every chapter-3 finding holds at once?

Labelled "calibration" everywhere (its results folder, report, point ids c..., v...): the values it
finds are searched towards the thesis's outcomes; the shipped defaults stay chosen by text and physics.

Optuna (TPE, seeded) searches the factors of a sensitivity spec (`factors_from`, the same box and its
justifications). Each Optuna trial is a sweep point (hybrid_sa.campaigns.sweep: schema checks, Ray or a local pool,
resume, provenance) running the `search` trials; `parallel` points are asked at once and their batches
run together on the pool (ask/tell around the sweep's runner: the Ray tasks are its batches). The
study lives in results/<name>/optuna.db (SQLite, Optuna's RDB storage), so a rerun resumes: finished
trials stay, a trial asked but not told (interrupted) is evaluated again (its finished rows resume
from sweep.csv), and the sampler is re-seeded each round with seed + the trials so far, so the
proposals depend on the history, not on where a run was interrupted.

Objective (maximised): the number of the objective's findings that hold at the point (reproduced, or
by construction of the protocol; hybrid_sa.campaigns.sensitivity.point_outputs, counts scaled to the search
subset), ties broken by the distance to the thesis's counts: minus the mean over the failures /
timeouts findings of |measured - thesis| / trials (scaled to the subset), weighted below one finding.
The `top` best points are then validated on held-out trial sets (`validate`: other errors, the
mirrored worlds) that the search never ran; their verdicts are reported beside the search's.

A spec:

    name: calibration
    suite: thesis
    factors_from: morris              # the box: that sensitivity spec's factors (or `factors:` here)
    search: {error_index: [-2, 0, 2]} # `only` of the search points
    validate:                         # held-out sets: name -> {only, worlds: {world: world}}
      errors_pm1: {only: {error_index: [-1, 1]}}
      mirrored: {only: {sim: [sim3, sim4]}, worlds: {sim3: sim3_mirror, sim4: sim4_mirror}}
    trials: 60                        # Optuna trials in all (--limit N: at most N more this run)
    parallel: 2                       # points asked and run at once
    top: 3                            # points validated
    seed: 31
    objective: {findings: all}        # or a list of finding names of thesis_findings.yaml
"""

import csv
import os

import numpy as np

from hybrid_sa.campaigns import derived_worlds, results, sweep
from hybrid_sa.campaigns import findings as thesis_findings
from hybrid_sa.campaigns import sensitivity as gsa
from hybrid_sa.campaigns import suite as suites
from hybrid_sa.campaigns.campaign import ResultsFolder
from hybrid_sa.protocol.arguments import Parser, nearest
from hybrid_sa.protocol.params import load_defaults, load_yaml
from hybrid_sa.protocol.world import world_path

COUNT_MEASURES = ("failures", "timeouts")


class CalibrationError(sweep.SweepError):
    """A calibration spec that must not start; the message names every problem."""


# --- the spec -------------------------------------------------------------------------------------
def objective_findings(spec, data):
    """The finding names of the objective; CalibrationError naming an unknown one."""
    names = [f["finding"] for f in data["findings"]]
    wanted = (spec.get("objective") or {}).get("findings", "all")
    if wanted == "all":
        return names
    if not isinstance(wanted, list) or not wanted:
        raise CalibrationError("calibration %s: objective.findings: `all` or a list of finding names" % spec["name"])
    unknown = [w for w in wanted if w not in names]
    if unknown:
        raise CalibrationError(
            "calibration %s: objective names an unknown finding: %s (%s; the findings of "
            "thesis_findings.yaml: %s)"
            % (spec["name"], "; ".join(map(repr, unknown)), nearest(str(unknown[0]), names), "; ".join(names))
        )
    return wanted


def load_calibration(name, launch=None, check_launch=True, out_root=None, data=None):
    """The spec with its factors, objective, search and validation selections checked; CalibrationError
    naming every problem before anything runs."""
    path = sweep.spec_path(name)
    if not os.path.exists(path):
        raise CalibrationError(sweep.no_spec("calibration", name, "search"))
    spec = load_yaml(path)
    if not isinstance(spec, dict) or "search" not in spec:
        raise CalibrationError("%s is not a calibration spec (a YAML mapping with `search`)" % path)
    sweep.prepare_spec(spec, path, launch, out_root)
    data = data or thesis_findings.load_findings()
    spec["objective_findings"] = objective_findings(spec, data)
    factors, problems = gsa.load_box(spec, "calibration")
    for key, least in (("trials", 1), ("parallel", 1), ("top", 1)):
        v = spec.setdefault(key, {"trials": 40, "parallel": 2, "top": 3}[key])
        if not (gsa.is_integer(v) and v >= least):
            problems.append("%s: %r; expected an integer >= %d" % (key, v, least))
    validate = spec.setdefault("validate", {})
    if not isinstance(validate, dict):
        problems.append("validate: a mapping {name: {only, worlds}}")
        validate = spec["validate"] = {}
    for vname, v in validate.items():
        if not isinstance(v, dict) or set(v) - {"only", "worlds"}:
            problems.append("validate.%s: {only: {...}, worlds: {world: world}}" % vname)
            continue
        for w in (v.get("worlds") or {}).values():
            if not os.path.exists(world_path(str(w))):
                problems.append("validate.%s: worlds: no config/worlds/%s.yaml" % (vname, w))
    if problems:
        raise CalibrationError("calibration %s: %s" % (spec["name"], "; ".join(problems)))
    spec["factor_list"] = factors
    spec["problem"] = gsa.problem_of(factors)
    spec["parameters"] = {
        k: [v[k] if isinstance(v, dict) else v for v in gsa.ends(kind, args)]
        for _, keys, kind, args, _ in factors
        for k in keys
    }
    suite = suites.load_suite(spec["suite"])
    mapped = {w for v in validate.values() for w in (v.get("worlds") or {}).values()}
    spec["provenance_worlds"] = sorted({t.world for t in suite["trials"]} | mapped)
    spec["only"] = spec["search"]
    try:
        info = sweep.spec_info(spec, spec["parameters"])
        sweep.check_ends(spec, spec["parameters"], info)
        # every selection makes trials (an --only that selects nothing, a world that does not exist)
        mid = {k: v[0] for k, v in spec["parameters"].items()}
        spec["_search_probe"] = sweep.build_points(spec, [mid], info, False, ["probe"])
        for vname in validate:
            sweep.build_points(validation_spec(spec, vname), [mid], None, False, ["probe"])
    except sweep.SweepError as e:
        raise CalibrationError(
            str(e).replace("sweep %s:" % spec["name"], "calibration %s:" % spec["name"], 1)
        ) from None
    spec["info"] = info
    # what the search trials can judge: a finding no whole number of them can match is not searched for
    unjudged = gsa.subset_findings(data, spec["_search_probe"][0])["unjudgeable"]
    spec["unjudged"] = [f for f in spec["objective_findings"] if f in unjudged]
    spec["search_findings"] = [f for f in spec["objective_findings"] if f not in unjudged]
    if check_launch:
        try:
            gsa.check_launch_ends(dict(spec, points=spec["_search_probe"]), factors)
        except gsa.StudyError as e:
            raise CalibrationError(str(e).replace("sensitivity", "calibration", 1)) from None
    spec["points"] = []
    return spec


def validation_spec(spec, vname):
    v = spec["validate"][vname]
    out = dict(spec, only=v.get("only") or {}, world_map=v.get("worlds") or {})
    return out


# --- the search space ---------------------------------------------------------------------------------
def distributions(factors):
    """{factor: optuna distribution}: uniform / log_uniform floats, integers, listed values by index."""
    from optuna.distributions import CategoricalDistribution, FloatDistribution, IntDistribution

    out = {}
    for name, _, kind, args, _ in factors:
        if kind == "uniform":
            out[name] = FloatDistribution(float(args[0]), float(args[1]))
        elif kind == "log_uniform":
            out[name] = FloatDistribution(float(args[0]), float(args[1]), log=True)
        elif kind == "integers":
            out[name] = IntDistribution(int(args[0]), int(args[1]))
        else:
            out[name] = CategoricalDistribution(list(range(len(args))))
    return out


def values_of(factors, params):
    """{sweep key: value} of an Optuna trial's params."""
    out = {}
    for name, keys, kind, args, _ in factors:
        p = params[name]
        v = args[int(p)] if kind == "values" else (int(p) if kind == "integers" else sweep.round_value(float(p)))
        for k in keys:
            out[k] = v[k] if isinstance(v, dict) else v
    return out


def search_id(number):
    return "c%04d" % number


def validation_id(number, vname):
    return "v%04d_%s" % (number, vname)


# --- the objective ------------------------------------------------------------------------------------
def count_distance(data, point, rows):
    """(sum, n) of |measured - thesis| / trials over the failures / timeouts findings the point's trials judge."""
    scaled = gsa.subset_findings(data, point)
    ok = results.ok_rows(rows)
    total, n = 0.0, 0
    for f in scaled["findings"]:
        if f["measure"] not in COUNT_MEASURES:
            continue
        g = thesis_findings.select_rows(ok, sim=f.get("sim"), arch=f.get("arch"), world=f.get("world"))
        if not g:
            continue
        if f["measure"] == "failures":
            gap = abs(sum(not r["success"] for r in g) - f["count"])
        else:
            gap = max(0.0, f["at_least"] - sum(r["reason"] == "timeout" for r in g))
        total += gap / len(g)
        n += 1
    return total, n


def objective(spec, point, rows, point_dir, data):
    """(value, reproduced, distance, {finding: 1/0/nan}) of one complete point."""
    outputs = gsa.point_outputs(point, rows, point_dir, data)
    verdicts = {f: outputs.get("finding: " + f, float("nan")) for f in spec["objective_findings"]}
    reproduced = int(sum(verdicts[f] == 1.0 for f in spec.get("search_findings", spec["objective_findings"])))
    total, n = count_distance(data, point, rows)
    distance = total / n if n else 0.0
    return reproduced - distance / (1.0 + 1e-9), reproduced, distance, verdicts


def point_rows(out_dir, point):
    rows = [r for r in results.read_trials_csv(os.path.join(out_dir, "sweep.csv")) if r["point"] == point.id]
    got = {r["trial_id"]: r for r in rows if r.get("status") == "ok"}
    return [got[t.trial_id] for t in point.trials] if all(t.trial_id in got for t in point.trials) else None


# --- running ---------------------------------------------------------------------------------------
def open_study(spec, out_dir):
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    os.makedirs(out_dir, exist_ok=True)
    return optuna.create_study(
        study_name=spec["name"],
        storage="sqlite:///" + os.path.join(out_dir, "optuna.db"),
        direction="maximize",
        load_if_exists=True,
    )


def reseed(study, spec):
    import optuna

    study.sampler = optuna.samplers.TPESampler(
        seed=int(spec.get("seed", 0)) + len(study.trials), n_startup_trials=max(4, 2 * spec["parallel"])
    )


def search(spec, args, engine, prog="calibrate"):
    """The Optuna loop; returns (study, status): status 2 / 130 / None, failed rows named on the way."""
    from optuna.trial import TrialState

    out_dir = os.path.join(args.out, spec["name"])
    if args.fresh and os.path.exists(out_dir):  # before the study opens its database in there
        derived = derived_worlds.files([t for p in spec["_search_probe"] for t in p.trials])
        ResultsFolder(out_dir, "sweep.csv", prog, options=("fresh",)).move_aside()
        derived_worlds.ensure(derived)
    study = open_study(spec, out_dir)
    data = thesis_findings.load_findings()
    dists = distributions(spec["factor_list"])
    asked_here, fresh, failed_any = 0, False, False
    while True:
        running = [t for t in study.get_trials(deepcopy=False) if t.state == TrialState.RUNNING]
        done = [t for t in study.get_trials(deepcopy=False) if t.state in (TrialState.COMPLETE, TrialState.FAIL)]
        room = spec["trials"] - len(done) - len(running)
        if args.limit is not None:
            room = min(room, args.limit - asked_here)
        batch = [(t.number, t.params) for t in running[: spec["parallel"]]]
        while len(batch) < spec["parallel"] and room > 0:
            reseed(study, spec)
            t = study.ask(dists)
            batch.append((t.number, t.params))
            asked_here += 1
            room -= 1
        if not batch:
            return study, (1 if failed_any else None)
        values = [values_of(spec["factor_list"], p) for _, p in batch]
        spec["points"] = sweep.build_points(spec, values, spec["info"], False, [search_id(n) for n, _ in batch])
        print("%s: Optuna trials %s (%d finished before)" % (prog, ", ".join(str(n) for n, _ in batch), len(done)))
        _, _, failed, status = sweep.run_points(spec, args, prog, engine, None, fresh)
        fresh = False
        if status:
            return study, status
        failed_any = failed_any or bool(failed)
        for (number, _), point in zip(batch, spec["points"]):
            rows = point_rows(out_dir, point)
            if rows is None:
                study.tell(number, state=TrialState.FAIL)
                continue
            value, reproduced, distance, _ = objective(
                spec, point, rows, os.path.join(out_dir, "points", point.id), data
            )
            study.tell(number, value)
            print(
                "%s: %s: %d of the %d findings searched for hold, count distance %.3f"
                % (prog, point.id, reproduced, len(spec.get("search_findings", spec["objective_findings"])), distance)
            )


def best_trials(study, top):
    from optuna.trial import TrialState

    done = [t for t in study.get_trials(deepcopy=False) if t.state == TrialState.COMPLETE]
    return sorted(done, key=lambda t: (-t.value, t.number))[:top]


def search_points(spec, study):
    from optuna.trial import TrialState

    done = [t for t in study.get_trials(deepcopy=False) if t.state == TrialState.COMPLETE]
    if not done:
        return []
    return sweep.build_points(
        spec,
        [values_of(spec["factor_list"], t.params) for t in done],
        spec["info"],
        False,
        [search_id(t.number) for t in done],
    )


def validation_points(spec, trials):
    out = []
    for vname in spec["validate"]:
        vspec = validation_spec(spec, vname)
        if trials:
            out += sweep.build_points(
                vspec,
                [values_of(spec["factor_list"], t.params) for t in trials],
                None,
                False,
                [validation_id(t.number, vname) for t in trials],
            )
    return out


# --- report --------------------------------------------------------------------------------------------
def ours(spec, key):
    """The shipped value of a sweep key (the suite's launch argument, the node's config, sim3's passages)."""
    if key == "geometry/passage_width":
        return 0.20
    if key.startswith(sweep.LAUNCH_PREFIX):
        return (
            suites.load_suite(spec["suite"])
            .get("launch_args", {})
            .get(key[len(sweep.LAUNCH_PREFIX) :], "launch default")
        )
    config, _, path = key.partition("/")
    value = load_defaults(config)
    for part in path.split("/"):
        value = value.get(part) if isinstance(value, dict) else None
    return value


def report(spec, study, out_root, data=None):
    """results/<name>/report.md and calibration.csv; None before the first finished trial."""
    from hybrid_sa.campaigns.report import md_table

    out_dir = os.path.join(out_root, spec["name"])
    data = data or thesis_findings.load_findings()
    points = search_points(spec, study)
    if not points:
        return None
    evaluated = []
    for p in points:
        rows = point_rows(out_dir, p)
        if rows is not None:
            evaluated.append((p,) + objective(spec, p, rows, os.path.join(out_dir, "points", p.id), data))
    evaluated.sort(key=lambda e: (-e[1], e[0].id))
    names = [f[0] for f in spec["factor_list"]]
    with open(os.path.join(out_dir, "calibration.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(
            ["point", "objective", "findings_holding", "count_distance"]
            + names
            + ["finding: %s" % n for n in spec["objective_findings"]]
        )
        for p, value, rep, dist, verdicts in evaluated:
            fv = gsa.factor_values(spec["factor_list"], p.values)
            w.writerow(
                [p.id, "%.4f" % value, rep, "%.4f" % dist]
                + [fv[n] for n in names]
                + [verdicts[n] for n in spec["objective_findings"]]
            )
    want = len(spec.get("search_findings", spec["objective_findings"]))
    region = [e for e in evaluated if e[2] == want]
    top = evaluated[: spec["top"]]
    parts = [
        "# Calibration `%s`\n" % spec["name"],
        "**Calibration**: values searched (Optuna TPE, seed %s) so that chapter 3's findings hold; the shipped "
        "defaults stay chosen by the thesis's text and physics. %d Optuna trials evaluated on the search trials "
        "(suite %s, only %s); objective: the %d findings %s, ties broken by the distance to the thesis's counts%s. "
        "Generated by hybrid_sa.campaigns.calibration from `sweep.csv` and `optuna.db`.\n"
        % (
            spec.get("seed", 0),
            len(evaluated),
            spec["suite"],
            spec["search"],
            want,
            "of thesis_findings.yaml"
            if (spec.get("objective") or {}).get("findings", "all") == "all"
            else "named in the spec",
            "; not searched for, as the search trials cannot judge them (no whole number of them matches the "
            "thesis's count scaled to them): %s" % "; ".join(spec["unjudged"])
            if spec.get("unjudged")
            else "",
        ),
    ]
    parts.append("## Region\n")
    if region:
        parts.append(
            "**A region where every objective finding holds at once (on the search trials)**: %d of %d "
            "points; factor ranges over them:\n" % (len(region), len(evaluated))
        )
        parts.append(
            md_table(
                ("factor", "min", "max", "ours"),
                [
                    (
                        n,
                        "%.4g" % min(_num(gsa.factor_values(spec["factor_list"], e[0].values)[n]) for e in region),
                        "%.4g" % max(_num(gsa.factor_values(spec["factor_list"], e[0].values)[n]) for e in region),
                        ours(spec, k[0]),
                    )
                    for n, k, *_ in spec["factor_list"]
                ],
            )
            + "\n"
        )
    else:
        blocking = {}
        searched = set(spec.get("search_findings", spec["objective_findings"]))
        for e in top:
            for n, v in e[4].items():
                if n in searched and v != 1.0:
                    blocking[n] = blocking.get(n, 0) + 1
        parts.append(
            "**No point of the search reproduces every objective finding.** The closest: %s (%d of %d); "
            "the findings that block the best %d: %s.\n"
            % (
                evaluated[0][0].id,
                evaluated[0][2],
                want,
                len(top),
                "; ".join("%s (%d)" % kv for kv in sorted(blocking.items(), key=lambda kv: -kv[1])) or "—",
            )
        )
    parts.append("## Best points beside ours\n")
    parts.append(
        md_table(
            ("factor", "sets", "ours") + tuple(e[0].id for e in top) + ("why (the range)",),
            [
                (n, ", ".join(k), ours(spec, k[0]))
                + tuple(gsa.factor_values(spec["factor_list"], e[0].values)[n] for e in top)
                + ("%s %s: %s" % (kind, a, why),)
                for n, k, kind, a, why in spec["factor_list"]
            ],
        )
        + "\n"
    )
    vpoints = {p.id: p for p in validation_points(spec, [t for t in best_trials(study, spec["top"])])}
    header = ["finding"]
    columns = []
    for e in top:
        number = int(e[0].id[1:])
        header.append("%s search" % e[0].id)
        columns.append(e[4])
        for vname in spec["validate"]:
            vp = vpoints.get(validation_id(number, vname))
            rows = point_rows(out_dir, vp) if vp else None
            header.append("%s %s" % (e[0].id, vname))
            if rows is None:
                columns.append({})
            else:
                outs = gsa.point_outputs(vp, rows, os.path.join(out_dir, "points", vp.id), data)
                columns.append({n: outs.get("finding: " + n, float("nan")) for n in spec["objective_findings"]})
    mark = {1.0: "holds", 0.0: "**no**"}
    parts.append("## Findings at the best points: search and held-out validation\n")
    parts.append(
        "Held-out sets: %s. A blank: not run yet; 'not judged': the set's trials do not judge the finding "
        "(the mirrored set runs sim3 and sim4 only).\n"
        % "; ".join("%s = %s" % (k, v) for k, v in spec["validate"].items())
    )
    parts.append(
        md_table(
            header,
            [
                (n,) + tuple("" if not c else mark.get(c.get(n), "not judged") for c in columns)
                for n in spec["objective_findings"]
            ],
        )
        + "\n"
    )
    parts.append("Every evaluated point: `calibration.csv`.\n")
    costs = gsa.cost_rows(out_dir)
    if costs:
        parts += ["## Cost\n", md_table(("", ""), costs) + "\n"]
    path = os.path.join(out_dir, "report.md")
    with open(path, "w") as f:
        f.write("\n".join(parts))
    return path


def _num(v):
    try:
        return float(np.asarray(v, float).mean())
    except (TypeError, ValueError):
        return float("nan")


# --- command line -----------------------------------------------------------------------------------
def main(argv=None):
    ap = Parser(
        prog="run_experiments calibrate",
        description="Calibration (Optuna TPE on Ray): searches the box "
        "of a sensitivity spec for values where chapter 3's findings hold, then validates the best on "
        "held-out trials; resumable (results/<name>/optuna.db); writes results/<name>/report.md.",
    )
    ap.add_argument("spec", help="name under config/experiments/ or a YAML path")
    sweep.add_run_arguments(ap, what="Optuna trial")
    gsa.add_cost_argument(ap)
    args = ap.parse_args(argv)
    prog = "calibrate"
    spec, status = sweep.start(args, prog, load_calibration)
    if status:
        return status
    probe = spec["_search_probe"][0]
    n_val = sum(len(p.trials) for p in validation_points_probe(spec))
    status = sweep.check_engine(spec, args, prog, spec["_search_probe"] + validation_points_probe(spec))
    if status:
        return status
    per = args.per_trial or gsa.PER_TRIAL_S[args.engine]
    n = min(spec["trials"], args.limit or spec["trials"])
    seconds = (n * len(probe.trials) + spec["top"] * n_val) * per / max(1, args.jobs)
    print(
        "%s: %d Optuna trials x %d search trials + %d best x %d validation trials; estimated %s at %.2f s a "
        "trial per job (%s engine), %d job(s)"
        % (prog, n, len(probe.trials), spec["top"], n_val, gsa.duration(seconds), per, args.engine, args.jobs)
    )
    if args.list:
        for name, keys, kind, a, _ in spec["factor_list"]:
            print("factor %s: %s %s -> %s" % (name, kind, a, ", ".join(keys)))
        print(
            "search: only %s (%d trials a point); objective: %d findings"
            % (spec["search"], len(probe.trials), len(spec["objective_findings"]))
        )
        for vname, v in spec["validate"].items():
            print("validate %s: %s" % (vname, v))
        return 0
    sweep.runner.interruptible()
    engine, status = (None, None) if args.analyse_only else sweep.open_engine(args, prog)
    if status:
        return status
    out_dir = os.path.join(args.out, spec["name"])
    try:
        if args.analyse_only:
            study = open_study(spec, out_dir)
        else:
            study, status = search(spec, args, engine, prog)
            if status and status != 1:
                return status
            best = best_trials(study, spec["top"])
            spec["points"] = validation_points(spec, best)
            if spec["points"]:
                print(
                    "%s: validating %s on %s"
                    % (prog, ", ".join(search_id(t.number) for t in best), ", ".join(spec["validate"]))
                )
                _, _, failed, vstatus = sweep.run_points(spec, args, prog, engine, None, False)
                if vstatus:
                    return vstatus
                status = status or (1 if failed else None)
    finally:
        if engine is not None:
            engine.close()
    path = report(spec, study, args.out)
    print("%s: %s" % (prog, path or "no finished Optuna trial"))
    return status or 0


def validation_points_probe(spec):
    """The validation sets' trials at the box's first ends (for the engine check and the cost estimate)."""
    mid = {k: v[0] for k, v in spec["parameters"].items()}
    return [
        p
        for vname in spec["validate"]
        for p in sweep.build_points(validation_spec(spec, vname), [mid], None, False, ["probe_%s" % vname])
    ]

"""run_experiments: the command line (scripts/run_experiments, make experiments)."""

import os
import shutil
import sys
import time

from hybrid_sa.campaigns.campaign import OK, TRIALS_FAILED, CampaignError, interrupted, refused
from hybrid_sa.campaigns.report import analyse, timing_summary
from hybrid_sa.campaigns.results import RESULTS_DIR, read_trials_csv
from hybrid_sa.campaigns.runner import DEFAULT_LAUNCH, ENGINES, declared_args, engine_problem, interruptible, run_suite
from hybrid_sa.campaigns.suite import SuiteError, launch_problem, load_suite, only_problems, parse_only, select
from hybrid_sa.protocol.arguments import Parser, launch_arguments, launch_file, nearest, one_of, positive

PROG = "run_experiments"


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["study"]:  # the human study of 3.6 (hybrid_sa.campaigns.study)
        from hybrid_sa.campaigns import study

        return study.main(argv[1:])
    if argv[:1] == ["sweep"]:  # run_experiments sweep <spec>: hybrid_sa.campaigns.sweep
        from hybrid_sa.campaigns import sweep

        return sweep.main(argv[1:])
    if argv[:1] == ["sensitivity"]:  # run_experiments sensitivity <spec>: SALib, hybrid_sa.campaigns.sensitivity
        from hybrid_sa.campaigns import sensitivity

        return sensitivity.main(argv[1:])
    if argv[:1] == ["calibrate"]:  # run_experiments calibrate <spec>: Optuna, hybrid_sa.campaigns.calibration
        from hybrid_sa.campaigns import calibration

        return calibration.main(argv[1:])
    ap = Parser(
        prog="run_experiments",
        description="Runs an experiment suite through "
        "sim.launch (resumable) and writes results/<suite>/: trials.csv, series/, "
        "figures/, report.md.",
    )
    ap.add_argument("suite", nargs="?", default="thesis", help="name under config/experiments/ or a YAML path")
    ap.add_argument("--jobs", "-j", type=positive(int), default=1, help="parallel trials, each with its own ROS master")
    ap.add_argument(
        "--only",
        action="append",
        default=[],
        metavar="KEY=V1,V2",
        help="run only matching trials (sim, world, arch, input, goal, error_index, trial_id)",
    )
    ap.add_argument("--out", default=RESULTS_DIR, help="results root (default: the package's results/)")
    ap.add_argument(
        "--launch",
        nargs="+",
        default=None,
        metavar="ARG",
        help="what roslaunch runs per trial: 'PKG FILE' or a path (default hybrid_sa sim.launch)",
    )
    ap.add_argument(
        "--batch",
        type=positive(int),
        default=10,
        metavar="N",
        help="up to N trials of the same sim/world/arch per launch, the world reset between them "
        "(default 10; 1, or a launch without a `trials` argument: a fresh launch per trial)",
    )
    ap.add_argument(
        "--bags", action="store_true", help="record a bag per trial (record:=true): <out>/bags/<trial_id>.bag"
    )
    ap.add_argument("--timeout", type=positive(float), default=120.0, help="wall seconds before a trial is killed")
    ap.add_argument(
        "--engine",
        default="graph",
        type=one_of(ENGINES),
        metavar="graph|inproc",
        help="graph: a roslaunch of the node graph per batch (default); inproc: the same stages in one "
        'process per job, the same rows (docs/experiments.md "Two engines")',
    )
    ap.add_argument("--analyse-only", action="store_true", help="only figures and report from trials.csv")
    ap.add_argument("--list", action="store_true", help="print the selected trials and exit")
    ap.add_argument("--no-progress", action="store_true")
    mixing = ap.add_mutually_exclusive_group()
    mixing.add_argument(
        "--fresh",
        action="store_true",
        help="start over: the old results/<suite>/ moves to results/<suite>.<its date>/ first",
    )
    mixing.add_argument(
        "--allow-mixed",
        action="store_true",
        help="resume although the results on disk have another provenance (code, config, "
        "versions); recorded, and the report says so",
    )
    args = ap.parse_args(argv)
    try:
        suite, only, selected = checked_selection(args)
    except SuiteError as e:
        return refused(PROG, e)
    if args.list:
        for t in selected:
            print(t.trial_id)
        return 0
    if not selected:
        return refused(
            PROG,
            "%s selects no trial of suite %s (each value matches some trial, none all of them; "
            "--list shows a selection)" % (" ".join("--only " + o for o in args.only), suite["name"]),
        )
    timings = None
    if not args.analyse_only:
        problem = engine_problem(args.engine, selected, args.launch or suite.get("launch") or DEFAULT_LAUNCH, args.bags)
        if problem:
            return refused(PROG, "--engine %s: %s" % (args.engine, problem))
        if shutil.which("roslaunch") is None:
            return refused(PROG, "roslaunch not on PATH (source the workspace: make experiments)")
        from hybrid_sa.sim.world_check import WorldUnfit  # PyBullet only once the command line is known good

        start = time.monotonic()
        interruptible()
        try:
            rows, timings = run_suite(
                suite,
                args.out,
                args.jobs,
                only,
                args.launch,
                args.timeout,
                args.bags,
                progress=not args.no_progress,
                batch=args.batch,
                fresh=args.fresh,
                allow_mixed=args.allow_mixed,
                engine=args.engine,
            )
        except (CampaignError, WorldUnfit) as e:
            return refused(PROG, e)
        except KeyboardInterrupt:
            return interrupted(PROG, "trials.csv")
        wall = time.monotonic() - start
        ran = len(timings)
        errors = [r for r in rows if r.get("status") != "ok"]
        sim_s = sum(
            float(r["time_s"])
            for r in rows
            if r.get("status") == "ok" and r["trial_id"] in {t["trial_id"] for t in timings}
        )
        print(
            "run_experiments: %d trials run in %.1f s wall (%.1f s per trial, %d jobs, engine %s; %.1fx real "
            "time), %d failed to run"
            % (
                ran,
                wall,
                wall / ran if ran else 0.0,
                args.jobs,
                args.engine,
                sim_s / wall if wall else 0.0,
                len(errors),
            )
        )
        for r in errors:  # twice without an outcome (runner.run_trials_retried): in no table
            print("run_experiments: did not run: %s: %s" % (r["trial_id"], r["reason"]), file=sys.stderr)
        if ran:
            print("run_experiments: " + timing_summary(timings))
    try:
        report = analyse(suite["name"], args.out, timings, suite)
    except CampaignError as e:
        return refused(PROG, e)
    out_dir = os.path.join(args.out, suite["name"])
    print("run_experiments: %s" % (report or "no finished trials in %s" % os.path.join(out_dir, "trials.csv")))
    all_rows = read_trials_csv(os.path.join(out_dir, "trials.csv"))
    return TRIALS_FAILED if any(r.get("status") != "ok" for r in all_rows) else OK


def checked_selection(args):
    """(suite, --only, the selected trials) once the suite, every --only key and value, and the launch's
    arguments check; SuiteError naming the first problem otherwise."""
    suite = load_suite(args.suite)
    only = parse_only(args.only)
    problems = only_problems(suite["trials"], only)
    if problems:
        raise SuiteError("--only " + "; ".join(problems))
    selected = select(suite["trials"], only)
    if args.launch and not args.analyse_only:
        launch = tuple(args.launch)
        problem = launch_problem(selected, launch_declared(launch), " ".join(launch))
        if problem:
            raise SuiteError("--launch: " + problem)
    return suite, only, selected


def launch_declared(launch):
    """The arguments the launch declares: its XML when it is ours or a path, else roslaunch's listing."""
    path = launch_file(launch)
    if path is None:
        declared = declared_args(launch)
        if not declared:
            raise SuiteError(
                "--launch %s: roslaunch lists no arguments of it (no such package or file?)" % " ".join(launch)
            )
        return declared
    if not os.path.isfile(path):
        here = os.path.dirname(path) or "."
        files = [f for f in os.listdir(here) if f.endswith(".launch")] if os.path.isdir(here) else []
        raise SuiteError(
            "--launch %s: no such file%s"
            % (" ".join(launch), " (%s)" % nearest(os.path.basename(path), files) if files else "")
        )
    return launch_arguments(path)

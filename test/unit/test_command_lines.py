"""Every script that takes arguments refuses a wrong one before anything runs (issue 34): one line on
stderr naming it and what is valid, a non-zero exit, no traceback. The table CASES is also the
"Bad command lines" section of docs/reliability.md (tools/reliability.py runs it). The nodes take
only ROS's name:=value arguments: their stray words and bad parameters are bad_config.test's.
Needs the ROS environment (make unit sets it), no master: each case ends before roslaunch starts one."""

import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPTS = os.path.join(ROOT, "scripts")

# Files some cases read ({tmp}/NAME): suites with a misspelled launch argument or key, a sweep whose
# `only` matches nothing, a recording that is already there.
FIXTURES = {
    "typo_suite.yaml": "experiments:\n  - {sim: s, input: sim_periodic, launch_args: {obstacle: ghost}, "
    "worlds: {sim1_central: [hybrid]}}\n",
    "misshapen_suite.yaml": "experiments:\n  - {sim: s, input: sim_once, wolds: {sim3: [sc]}}\n",
    "typo_sweep.yaml": "suite: smoke\nonly: {arch: [hybrd]}\nparameters:\n  sim_input/speed: [0.1]\n",
    "taken.csv": "t,qx,qy,qz,qw,gesture\n",
}

# (script, arguments, exit status, what its one line says)
CASES = [
    ("run_experiments", ["thesis", "--engine", "inprc"], 2, "argument --engine: 'inprc': nearest: inproc"),
    (
        "run_experiments",
        ["thesis", "--engine", "inproc", "--bags"],
        2,
        "--engine inproc: bags record the graph's topics: use --engine graph with --bags",
    ),
    ("run_experiments", ["sweep", "sweep_smoke", "--engine", "grpah"], 2, "argument --engine: 'grpah': nearest: graph"),
    (
        "run_experiments",
        ["sweep", "sweep_smoke", "--pool", "threads"],
        2,
        "argument --pool: 'threads': valid: local, ray",
    ),
    ("check_world", [], 2, "the following arguments are required: world"),
    ("check_world", ["nowhere"], 2, "world nowhere: no file"),
    ("check_world", ["sim3", "--start-z", "-1"], 2, "argument --start-z: '-1': valid a non-negative number"),
    ("check_world", ["sim3", "--png", "{tmp}/view.jpg"], 2, "valid a file name ending in .png"),
    ("run_sim", ["foo:=bar"], 2, "sim.launch has no argument 'foo'; it has: arch, ca_input"),
    ("run_sim", ["eror:=-2"], 2, "sim.launch has no argument 'eror' (nearest: error"),
    ("run_sim", ["wrld:=sim3"], 2, "sim.launch has no argument 'wrld' (nearest: world)"),
    ("run_sim", ["worlds:=sim3"], 2, "sim.launch has no argument 'worlds' (nearest: world)"),
    ("run_sim", ["arch:=hybrd"], 1, "arch:=hybrd: valid none, sc, direct, hybrid, hybrid_goal"),  # sim.launch's own
    (
        "run_experiments",
        ["thesiss"],
        2,
        "no suite 'thesiss' (nearest: thesis); suites: dynamic, engine_sample, held_out, passages, physical",
    ),
    ("run_experiments", ["sweep_smoke"], 2, "is not a suite (no `experiments`); it is a sweep spec"),
    ("run_experiments", ["sensitivity"], 2, "run_experiments sensitivity: the following arguments are required: spec"),
    (
        "run_experiments",
        ["sensitivity", "morriss"],
        2,
        "no sensitivity spec 'morriss' (nearest: morris); specs: morris,",
    ),
    (
        "run_experiments",
        ["calibrate", "calibratoin"],
        2,
        "no calibration spec 'calibratoin' (nearest: calibration, calibration_smoke)",
    ),
    (
        "run_experiments",
        ["{tmp}/typo_suite.yaml"],
        2,
        "suite typo_suite: hybrid_sa sim.launch has no argument 'obstacle' (nearest: obstacles)",
    ),
    (
        "run_experiments",
        ["{tmp}/misshapen_suite.yaml"],
        2,
        "suite misshapen_suite: an experiment lacks or misshapes 'worlds'",
    ),
    ("run_experiments", ["thesis", "--only", "arch=hybrd"], 2, "--only arch=hybrd matches no trial (nearest: hybrid)"),
    (
        "run_experiments",
        ["thesis", "--only", "archh=hybrid"],
        2,
        "--only 'archh=hybrid': no key 'archh' (nearest: arch)",
    ),
    ("run_experiments", ["thesis", "--only", "arch"], 2, "--only 'arch': expected key=value[,value]"),
    ("run_experiments", ["thesis", "--only", "trial_id=sim9"], 2, "no trial id contains 'sim9'"),
    (
        "run_experiments",
        ["thesis", "--only", "arch=sc", "--only", "world=sim1_side"],
        2,
        "--only arch=sc --only world=sim1_side selects no trial of suite thesis",
    ),
    ("run_experiments", ["thesis", "--jobs", "0"], 2, "argument --jobs/-j: '0': valid a positive integer"),
    ("run_experiments", ["thesis", "--batch", "-1"], 2, "argument --batch: '-1': valid a positive integer"),
    ("run_experiments", ["thesis", "--timeout", "0"], 2, "argument --timeout: '0': valid a positive number"),
    ("run_experiments", ["thesis", "--jbos", "2"], 2, "unrecognized arguments: --jbos 2 (--jbos: nearest: --jobs"),
    (
        "run_experiments",
        ["thesis", "--launch", "hybrid_sa", "sim.lunch"],
        2,
        "--launch hybrid_sa sim.lunch: no such file (nearest: sim.launch",
    ),
    (
        "run_experiments",
        ["thesis", "--launch", "test/rostest/trial/fake_trial.launch"],
        2,
        "--launch: test/rostest/trial/fake_trial.launch has no argument 'ca_input' (nearest: input), 'ca_planar'",
    ),
    ("run_experiments", ["sweep", "sensitivty"], 2, "no sweep spec 'sensitivty' (nearest: sensitivity)"),
    (
        "run_experiments",
        ["sweep", "thesis"],
        2,
        "is not a sweep spec (a YAML mapping with `parameters`); it is a suite",
    ),
    ("run_experiments", ["sweep", "{tmp}/typo_sweep.yaml", "--list"], 2, "only: arch=hybrd matches no trial"),
    ("run_experiments", ["sweep", "sweep_smoke", "--jobs", "0"], 2, "argument --jobs/-j: '0': valid a positive"),
    ("run_experiments", ["sweep", "sweep_smoke", "--pool", "rey"], 2, "argument --pool: 'rey': nearest: ray"),
    ("run_experiments", ["study", "p1"], 2, "participant id 'p1' does not match"),
    ("run_experiments", ["study", "P01", "--part", "4"], 2, "part 4 does not exist; the study has parts 1, 2, 3"),
    (
        "run_experiments",
        ["study", "P01", "--prat", "1"],
        2,
        "unrecognized arguments: --prat 1 (--prat: nearest: --part)",
    ),
    ("run_experiments", ["study", "P01", "--arch", "hybrid"], 2, "--arch and --goal choose the trial of a --replay"),
    ("make_passage_worlds", ["--count", "0", "--out", "{tmp}"], 2, "argument --count: '0': valid a positive integer"),
    ("make_passage_worlds", ["--seed", "-1", "--out", "{tmp}"], 2, "argument --seed: '-1': valid a non-negative"),
    ("make_passage_worlds", ["--out", "{tmp}/nowhere"], 2, "argument --out: '{tmp}/nowhere': no such directory"),
    (
        "make_passage_worlds",
        ["--cuont", "3", "--out", "{tmp}"],
        2,
        "unrecognized arguments: --cuont 3 (--cuont: nearest: --count",
    ),
    ("make_passage_worlds", ["--prefix", "../gen"], 2, "argument --prefix: '../gen': valid lower-case letters"),
    ("imu_record", [], 2, "the following arguments are required: out"),
    ("imu_record", ["session.txt"], 2, "argument out: 'session.txt': valid a file name ending in .csv"),
    ("imu_record", ["{tmp}/nowhere/s.csv"], 2, "no such directory {tmp}/nowhere"),
    ("imu_record", ["{tmp}/taken.csv"], 2, "'{tmp}/taken.csv' exists: give a new name"),
    ("screenshot_rviz", ["{tmp}/shot.jpg"], 2, "argument out: '{tmp}/shot.jpg': valid a file name ending in .png"),
    ("screenshot_rviz", ["{tmp}/shot.png", "{tmp}/none.bag"], 2, "argument bag: '{tmp}/none.bag': valid an existing"),
    ("robot_description", ["--meshes"], 2, "unrecognized arguments: --meshes"),
]


def run(script, args, tmp):
    """The script on args ({tmp}: a directory with FIXTURES); (exit status, stdout, stderr)."""
    for name, text in FIXTURES.items():
        with open(os.path.join(tmp, name), "w") as f:
            f.write(text)
    done = subprocess.run(
        [sys.executable, os.path.join(SCRIPTS, script)] + [a.format(tmp=tmp) for a in args],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=ROOT,
    )
    return done.returncode, done.stdout, done.stderr


@pytest.mark.parametrize("script, args, status, message", CASES, ids=["%s %s" % (c[0], " ".join(c[1])) for c in CASES])
def test_a_bad_command_line_ends_with_one_line_before_anything_runs(script, args, status, message, tmp_path):
    code, out, err = run(script, args, str(tmp_path))
    assert code == status, out + err
    assert message.format(tmp=tmp_path) in err and "Traceback" not in out + err
    assert sorted(os.listdir(tmp_path)) == sorted(FIXTURES)  # nothing written (make_passage_worlds --out)
    if status == 2:  # ours; roslaunch's own refusal (exit 1) prints its lines around the message
        assert len(err.splitlines()) == 1 and not out, out + err


def test_every_script_that_takes_arguments_has_cases():
    """A script is in the table, or a node: rospy.init_node, and node_params refuses a stray word."""
    scripts = set(os.listdir(SCRIPTS))
    nodes = {"trial_supervisor"}  # its init_node is in hybrid_sa.ros.trial_supervisor.main
    for name in scripts:
        with open(os.path.join(SCRIPTS, name)) as f:
            if "rospy.init_node(" in f.read():
                nodes.add(name)
    tabled = {c[0] for c in CASES}
    assert tabled <= scripts
    assert scripts - nodes - tabled == set(), "scripts without cases"


def test_the_published_fault_matrix_has_every_case_of_today():
    """docs/reliability.md renders docs/results/reliability/cases.json: a case added or changed here without
    `make reliability` leaves the published matrix stale."""
    from test_launch_args import BAD

    with open(os.path.join(ROOT, "docs", "results", "reliability", "cases.json")) as f:
        cases = json.load(f)
    assert [c["case"] for c in cases["command_lines"]] == [" ".join([s] + a) for s, a, _, _ in CASES]
    assert [c["expected_exit"] for c in cases["command_lines"]] == [status for _, _, status, _ in CASES]
    assert {c["case"] for c in cases["launch_arguments"]} >= set(BAD)

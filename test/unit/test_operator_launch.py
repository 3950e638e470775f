"""sim.launch's operator arguments (a simulated person at the MYO): checked before anything starts,
like the others (test_launch_args). Needs the ROS environment (make unit sets it), no master."""

import glob
import os
import xml.etree.ElementTree as ET

from test_launch_args import LAUNCH, parse

from hybrid_sa.protocol.params import CONFIG_DIR


def test_the_launchs_operator_list_is_config_operators():
    listed = next(a.get("value") for a in ET.parse(LAUNCH).getroot().iter("arg") if a.get("name") == "operators")
    shipped = {
        os.path.splitext(os.path.basename(p))[0] for p in glob.glob(os.path.join(CONFIG_DIR, "operators", "*.yaml"))
    }
    assert set(listed.split()) == shipped


def test_an_operator_replaces_the_driver_and_runs_in_lockstep():
    run = parse("input:=myo", "operator:=erratic", "operator_seed:=4", "world:=myo2", "end_at_radius:=false")
    assert run.returncode == 0, run.stdout + run.stderr
    assert "/sim_operator" in run.stdout and "/myo_control" in run.stdout and "/imu_replay" not in run.stdout
    assert "/sim_operator" not in parse("input:=myo").stdout


def test_bad_operator_arguments_are_named():
    cases = {
        ("input:=myo", "operator:=calm"): "operator:=calm: valid erratic, slow, steady",
        ("input:=sim_tick", "operator:=steady"): "operator:=steady: valid",
        ("input:=myo", "operator:=steady", "myo_replay:=myo_demo"): "only with input:=myo and no myo_replay",
        ("input:=myo", "operator:=steady", "operator_seed:=-3"): "operator_seed:=-3: valid a non-negative integer",
        ("input:=myo", "end_at_radius:=yes"): "end_at_radius:=yes: valid true, false",
    }
    for args, message in cases.items():
        run = parse(*args)
        assert run.returncode != 0, args
        assert message in run.stdout + run.stderr, (args, run.stdout + run.stderr)

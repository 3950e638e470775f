"""sim.launch checks its arguments before anything starts (roslaunch --nodes parses the launch, as
roslaunch does before it starts any node): a bad one exits non-zero naming the argument and its
valid values. Needs the ROS environment (make unit sets it), no master."""

import glob
import os
import subprocess
import xml.etree.ElementTree as ET

import pytest

from hybrid_sa.protocol.params import CONFIG_DIR

LAUNCH = os.path.join(os.path.dirname(CONFIG_DIR), "launch", "sim.launch")


def parse(*args, launch=LAUNCH, **env):
    """roslaunch --nodes; env: variables to set, None to remove."""
    environ = {k: v for k, v in dict(os.environ, **env).items() if v is not None}
    return subprocess.run(
        ["roslaunch", "--nodes", launch, *args], capture_output=True, text=True, timeout=60, env=environ
    )


def test_the_launchs_world_list_is_config_worlds():
    worlds = next(a.get("value") for a in ET.parse(LAUNCH).getroot().iter("arg") if a.get("name") == "worlds")
    shipped = {
        os.path.splitext(os.path.basename(p))[0] for p in glob.glob(os.path.join(CONFIG_DIR, "worlds", "*.yaml"))
    }
    assert set(worlds.split()) == shipped


@pytest.mark.parametrize(
    "args",
    [
        [],
        ["arch:=none", "input:=keyboard", "world:=myo1", "planar:=true"],
        ["trials:=box0:-2 box1:2", "error:=-1"],
        ["world:=/tmp/a_world.yaml"],
        ["arch:=hybrid_goal", "world:=gen07", "switch_to:=box1"],
        ["start_z:=0.04"],
        ["arch:=hybrid_goal", "ca_mode:=volumetric", "user_z:=true"],
        ["map:=live"],
    ],
)
def test_valid_arguments_parse(args):
    run = parse(*args)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "/ur_control" in run.stdout


def test_a_live_map_sets_every_nodes_live_values():
    run = subprocess.run(
        ["roslaunch", "--dump-params", LAUNCH, "map:=live"], capture_output=True, text=True, timeout=60
    )
    out = run.stdout + run.stderr
    for line in (
        "/ur_control/camera/rate: 10.0",
        "/octomap/first_map_only: false",
        "/octomap/self_filter/enabled: true",
        "/octomap/downsample: true",
        "/ca/first_map_only: false",
    ):
        assert line in out, out
    static = subprocess.run(["roslaunch", "--dump-params", LAUNCH], capture_output=True, text=True, timeout=60).stdout
    assert "/octomap/first_map_only: true" in static and "/ur_control/camera/rate: 0.0" in static


def test_a_world_path_names_the_trial_by_its_stem():
    run = subprocess.run(
        ["roslaunch", "--dump-params", LAUNCH, "world:=/tmp/my worlds/x.yaml", "error:=-1"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert "/trial_supervisor/trial_name: hybrid_x_sim_tick_box0_-1" in run.stdout, run.stdout + run.stderr


BAD = {  # argument -> what the message says about it
    "arch:=foo": "arch:=foo: valid none, sc, direct, hybrid, hybrid_goal",
    "switch_to:=box7": "switch_to:=box7: valid empty, box0, box1",
    "world:=nowhere": "world:=nowhere: valid sim1_central, sim1_side",
    "input:=foo": "input:=foo: valid sim_once, sim_tick, sim_periodic, myo, keyboard",
    "goal:=box9": "goal:=box9: valid box0, box1",
    "error:=0.5": "error:=0.5: valid -2, -1, 0, 1, 2",
    "sc_profile:=always": "sc_profile:=always: valid always_attracted, not_attracted",
    "trials:=box0:1 box1:9": "trials:=box0:1 box1:9: valid entries goal:error",
    "gui:=maybe": "gui:=maybe: valid true, false",
    "start_z:=-0.1": "start_z:=-0.1: valid 0, or a height in [0.04, 0.8] m",
    "params:=point.txt": "params:=point.txt: valid a path to a .yaml file, or empty",
    "map:=lve": "map:=lve: valid static, live",
}


def test_every_bad_argument_is_named_with_its_valid_values_in_one_message():
    run = parse(*BAD)
    assert run.returncode != 0
    for message in BAD.values():
        assert message in run.stdout + run.stderr


def test_one_bad_argument_stops_the_launch():
    run = parse("error:=7")
    assert run.returncode != 0
    assert "sim.launch: error:=7: valid -2, -1, 0, 1, 2" in run.stdout + run.stderr


NO_ADDRESS = "neither ROS_HOSTNAME nor ROS_IP is set: the master and rosout would listen on every interface"


@pytest.mark.parametrize("name, args", [("sim.launch", []), ("inspect.launch", ["bag:=x.bag"])])
def test_a_launch_without_an_address_stops(name, args):
    run = parse(*args, launch=os.path.join(os.path.dirname(LAUNCH), name), ROS_HOSTNAME=None, ROS_IP=None)
    assert run.returncode != 0
    assert "%s: %s" % (name, NO_ADDRESS) in run.stdout + run.stderr


def test_ros_ip_alone_is_an_address():
    run = parse(ROS_HOSTNAME=None, ROS_IP="127.0.0.1")
    assert run.returncode == 0, run.stdout + run.stderr

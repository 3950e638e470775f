"""The launcher of `make sim`: `roslaunch hybrid_sa sim.launch <args>`, with an exit status that says
whether the trial ran (roslaunch exits 0 whatever its nodes do, a required one dying included).

The trial supervisor writes its status to a file named by the launch argument status_file (a fresh
temporary file here). Exit status: 2 when the world cannot give a valid trial (hybrid_sa.sim.world_check,
checked before roslaunch starts); 0 when every trial of the launch ran to an outcome (success,
time-out or the user's pick: a failed trial is still a trial that ran); 1 when one could not run (a
bad goal or results folder, no bag, perception that never came: hybrid_sa.protocol.readiness, a stalled
graph) or the launch ended without a status, with the reason printed; 2, before roslaunch starts, for
an argument name sim.launch does not declare (roslaunch would ignore it and run the default:
`wrld:=sim3` is not a sim3 trial); 130 after a Ctrl-C; roslaunch's own status when that is not 0
(e.g. a bad argument value, or an unknown option). ROS_HOSTNAME defaults to localhost when neither it
nor ROS_IP is set (docs/security.md: the master roslaunch starts and rosout then listen on loopback;
sim.launch refuses to run without an address).
"""

import json
import os
import subprocess
import sys
import tempfile

from hybrid_sa.protocol.arguments import (
    BAD_COMMAND_LINE,
    DEFAULT_LAUNCH,
    launch_arguments,
    launch_file,
    unknown_launch_arguments,
)

LAUNCH = list(DEFAULT_LAUNCH)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    names = [a.split(":=")[0] for a in argv if ":=" in a and not a.startswith("-")]
    problem = unknown_launch_arguments(names, launch_arguments(launch_file(LAUNCH)), "sim.launch")
    if problem:
        print("run_sim: %s" % problem, file=sys.stderr)
        return BAD_COMMAND_LINE
    from hybrid_sa.sim.world_check import unfit_launch  # PyBullet only once the arguments are known good

    unfit = unfit_launch(argv)  # before roslaunch: nothing starts for a world that cannot give a trial
    if unfit:
        print("run_sim: %s" % unfit, file=sys.stderr)
        return BAD_COMMAND_LINE
    interrupted, status = False, None
    with tempfile.TemporaryDirectory(prefix="hybrid_sa_run_sim_") as tmp:
        status_path = os.path.join(tmp, "status.json")  # written by the supervisor at its end
        env = dict(os.environ)
        if not (env.get("ROS_HOSTNAME") or env.get("ROS_IP")):
            env["ROS_HOSTNAME"] = "localhost"
        proc = subprocess.Popen(["roslaunch"] + LAUNCH + list(argv) + ["status_file:=" + status_path], env=env)
        while True:
            try:
                code = proc.wait()
                break
            except KeyboardInterrupt:
                interrupted = True  # the terminal's Ctrl-C reached roslaunch too: wait for its shut-down
        if os.path.exists(status_path):
            with open(status_path) as f:
                status = json.load(f)
    if interrupted:
        print("run_sim: interrupted", file=sys.stderr)
        return 130
    if code != 0:
        print("run_sim: roslaunch exited with %d" % code, file=sys.stderr)
        return code
    if status is None:
        print(
            "run_sim: the trial could not run: the launch ended without a trial outcome (see the errors above)",
            file=sys.stderr,
        )
        return 1
    if not status["ran"]:
        print("run_sim: %s" % status["problem"], file=sys.stderr)
        return 1
    return 0

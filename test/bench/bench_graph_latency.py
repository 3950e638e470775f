"""End-to-end latency of the real graph (issue 6): pose tick -> final command through SC + CA + blend.

launch/sim.launch (arch hybrid, sim1_central, a sim_tick user towards box0) runs unchanged under its
own roslaunch and master on a free port, with a trial that never ends (no time limit, no end at the
goal), so the trial supervisor records throughout, as in every real trial. The simulator itself measures each tick (ur/tick_timing):
perf_counter just before it publishes ur/gripper_pose t -> its receipt of ur/cmd_vel (here
blend/cmd_vel) stamped t. That spans the simulated user, SC and CA in parallel, the blend and every
ROS hop between them, from the simulator's own sending of the pose to every subscriber to its own
receipt of the command; the physics step is not in it (bench_sim times that). This process only
subscribes to ur/tick_timing, so it adds no subscriber to the chain's topics. Two regimes:
- lockstep (the default of experiments and tests): each tick's chain runs to its end before the
  simulator steps, back to back, as fast as the graph goes (the rate is printed); every stage sees
  every input of tick t;
- free-run at 60 Hz wall (a human at the MYO or keyboard): the simulator steps every 1/60 s with the
  latest command; SC and CA answer each pose with the user's latest command, the blend each v_sc with
  the latest v_ca.
rospy joins one master per process and bench_sim joins another, so each measurement runs in a child
process (`python3 bench_graph_latency.py lockstep|freerun [ticks]`, printing its samples as JSON) and
reports its samples (repeats 0, test/bench/run.py).
"""

import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

from hybrid_sa.protocol.ports import free_port

TICKS = 1200  # measured ticks (20 s of sim time at 60 Hz), after WARMUP
WARMUP = 60  # first ticks left out (start-up: caches, the CA's first map)
START_TIMEOUT = 90.0  # wall s for the graph's first tick
LAUNCH = """<launch>
  <include file="$(find hybrid_sa)/launch/sim.launch">
    <arg name="arch" value="hybrid"/>
    <arg name="world" value="sim1_central"/>
    <arg name="input" value="sim_tick"/>
    <arg name="goal" value="box0"/>
    <arg name="lockstep" value="%s"/>
    <arg name="results" value=""/>
    <arg name="supervisor_required" value="false"/>
  </include>
  <!-- The supervisor records the whole time (its CPU counts): the trial never ends. -->
  <param name="trial_supervisor/time_limit" value="0.0"/>
  <param name="trial_supervisor/end_at_radius" value="false"/>
</launch>
"""


class Latency:
    """ur/tick_timing samples of `ticks` consecutive ticks after WARMUP, and their receipt times here."""

    def __init__(self, ticks):
        import rospy

        from hybrid_sa.msg import TickTiming

        self.ticks = ticks
        self.cond = threading.Condition()
        self.latencies, self.seen = [], 0
        self.first = self.last = None
        rospy.Subscriber("/ur/tick_timing", TickTiming, self.on_timing, queue_size=200)

    def on_timing(self, msg):
        now = time.perf_counter()
        with self.cond:
            self.seen += 1
            if self.seen > WARMUP and len(self.latencies) < self.ticks:
                self.latencies.append(msg.command_latency)
                self.first = self.first or now
                self.last = now
            self.cond.notify_all()

    def wait(self):
        with self.cond:
            if not self.cond.wait_for(lambda: self.seen > 0, START_TIMEOUT):
                raise RuntimeError("no tick within %.0f s" % START_TIMEOUT)
            limit = (self.ticks + WARMUP) / 60.0 * 2 + 30
            if not self.cond.wait_for(lambda: len(self.latencies) >= self.ticks, limit):
                raise RuntimeError("only %d of %d ticks in %.0f s" % (len(self.latencies), self.ticks, limit))
            rate = (self.ticks - 1) / (self.last - self.first)
            return self.latencies, rate


def measure(mode, ticks=TICKS):
    """(latencies [s] of `ticks` consecutive ticks, ticks/s) of the real graph; this process joins its master."""
    port = free_port()
    uri = "http://localhost:%d" % port
    os.environ.update(ROS_MASTER_URI=uri, ROS_HOSTNAME="localhost")
    with tempfile.NamedTemporaryFile("w", suffix=".launch", delete=False) as f:
        f.write(LAUNCH % ("true" if mode == "lockstep" else "false"))
    launch = subprocess.Popen(
        ["roslaunch", "-p", str(port), f.name],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        import rosgraph
        import rospy

        deadline = time.time() + START_TIMEOUT
        while not rosgraph.is_master_online(uri):
            if time.time() > deadline or launch.poll() is not None:
                raise RuntimeError("roslaunch on port %d did not start" % port)
            time.sleep(0.2)
        rospy.init_node("bench_graph_latency", disable_signals=True)
        return Latency(ticks).wait()
    finally:
        os.killpg(launch.pid, signal.SIGINT)
        try:
            launch.wait(20)
        except subprocess.TimeoutExpired:
            os.killpg(launch.pid, signal.SIGKILL)
        os.unlink(f.name)


def in_child(mode, ticks=TICKS):
    """fn of a benchmark: the measurement in a child process; returns its samples [s], prints the rate."""

    def fn():
        out = subprocess.run(
            [sys.executable, os.path.abspath(__file__), mode, str(ticks)],
            capture_output=True,
            text=True,
            timeout=START_TIMEOUT + ticks / 60.0 * 2 + 60,
        )
        if out.returncode != 0:
            raise RuntimeError("bench_graph_latency %s failed:\n%s" % (mode, out.stderr[-3000:]))
        samples, rate = json.loads(out.stdout.strip().splitlines()[-1])
        print("  (%s: %d ticks at %.0f ticks/s, load average %.1f)" % (mode, len(samples), rate, os.getloadavg()[0]))
        return samples

    return fn


def benchmarks():
    name = "graph: pose tick -> final command, hybrid SC+CA+blend, %s (%d ticks)"
    yield name % ("lockstep", TICKS), "p99 <= 5 ms", in_child("lockstep"), 0
    yield name % ("free-run 60 Hz", TICKS), "p99 <= 5 ms", in_child("freerun"), 0


if __name__ == "__main__":
    print(json.dumps(measure(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else TICKS)))

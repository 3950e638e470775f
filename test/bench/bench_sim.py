"""Simulation speed: one control tick of the PyBullet core, one camera frame + cloud, and lockstep
ticks through ROS (ur_control answered by a trivial command source in this process).

The ROS benchmark starts its own master on a free port and the node, and stops both at exit.
"""

import atexit
import os
import subprocess
import threading
import time

import numpy as np

from hybrid_sa.protocol.params import node_defaults
from hybrid_sa.protocol.ports import free_port
from hybrid_sa.sim.simulation import Simulation

ROS_TICKS = 600


def core_benchmarks():
    sim = Simulation("sim1_central", node_defaults("ur_control"))
    state = {"k": 0}

    def tick():
        state["k"] += 1  # back and forth along y, so the gripper stays in the workspace
        sim.tick((0.0, 0.1 if (state["k"] // 60) % 2 == 0 else -0.1, 0.0))

    def frame():
        sim.render()

    return [
        ("sim: control tick (4 x 240 Hz physics, DLS tracking)", "< 1.67 ms (600 ticks/s)", tick, 600),
        ("sim: camera frame + organized cloud 640x480", "< 250 ms", frame, 5),
    ]


class RosTicks:
    """roscore + ur_control on a free port; fn() = ROS_TICKS lockstep ticks answered with zero."""

    def __init__(self):
        port = free_port()
        env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port, ROS_HOSTNAME="localhost")
        os.environ.update(ROS_MASTER_URI=env["ROS_MASTER_URI"], ROS_HOSTNAME="localhost")
        self.procs = [
            subprocess.Popen(
                ["roscore", "-p", str(port)],
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                start_new_session=True,
            )
        ]
        atexit.register(self.stop)
        import rosgraph

        deadline = time.time() + 30
        while not rosgraph.is_master_online():
            if time.time() > deadline:
                raise RuntimeError("roscore did not start")
            time.sleep(0.2)
        import rospy

        rospy.set_param("/use_sim_time", True)
        rospy.set_param("/lockstep", True)
        self.procs.append(
            subprocess.Popen(
                ["rosrun", "hybrid_sa", "ur_control"],
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                start_new_session=True,
            )
        )
        from geometry_msgs.msg import PoseStamped, TwistStamped

        from hybrid_sa.ros.conversions import array_to_twist

        rospy.init_node("bench_sim", disable_signals=True)
        self.count, self.cond = 0, threading.Condition()
        pub = rospy.Publisher("/ur/cmd_vel", TwistStamped, queue_size=10, tcp_nodelay=True)
        zero = np.zeros(3)

        from hybrid_sa.ros.tick import quiet_at_shutdown

        def on_pose(msg):
            with quiet_at_shutdown():
                pub.publish(array_to_twist(zero, msg.header.stamp))
            with self.cond:
                self.count += 1
                self.cond.notify_all()

        rospy.Subscriber("/ur/gripper_pose", PoseStamped, on_pose, queue_size=10, tcp_nodelay=True)
        self.wait(10, timeout=60.0)

    def wait(self, ticks, timeout=60.0):
        with self.cond:
            target = self.count + ticks
            if not self.cond.wait_for(lambda: self.count >= target, timeout):
                raise RuntimeError("only %d of %d ticks" % (ticks - target + self.count, ticks))

    def run(self):
        self.wait(ROS_TICKS)

    def stop(self):
        for proc in reversed(self.procs):
            if proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(10)
                except subprocess.TimeoutExpired:
                    proc.kill()


def benchmarks():
    yield from core_benchmarks()
    ros = RosTicks()
    yield (
        "ros: %d lockstep ticks, ur_control <-> command source" % ROS_TICKS,
        "< 1000 ms (>= 600 ticks/s)",
        ros.run,
        3,
    )

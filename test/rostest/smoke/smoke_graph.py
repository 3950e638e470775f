#!/usr/bin/env python3
"""The smoke graph of smoke.test and the tick source of myo_ticks.test (test fixtures, not package
nodes): `smoke_graph.py tick_source` owns sim time, publishing /clock and a stamped tick on
ur/gripper_pose at ~tick_rate; `smoke_graph.py relay` republishes user/cmd_vel on ur/cmd_vel once per
tick, stamped with the tick, and bad input as zero. Parameters: smoke.yaml next to this file, loaded
by the launch into each node's ~."""

import sys
import time

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, TwistStamped
from rosgraph_msgs.msg import Clock

from hybrid_sa.protocol.validation import frame_problem, velocity_problem
from hybrid_sa.ros.conversions import array_to_twist, make_pose_stamped, twist_to_array
from hybrid_sa.ros.log import warn_throttled
from hybrid_sa.ros.tick import TickInputs


def tick_source():
    params = rospy.get_param("~")
    clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
    tick_pub = rospy.Publisher("ur/gripper_pose", PoseStamped, queue_size=10)
    dt = 1.0 / params["tick_rate"]
    now = rospy.Time(0)
    while not rospy.is_shutdown():
        now += rospy.Duration.from_sec(dt)
        clock_pub.publish(Clock(clock=now))
        tick_pub.publish(make_pose_stamped(np.zeros(3), (0, 0, 0, 1), now, "base_link"))
        time.sleep(dt / params["real_time_factor"])


def relay():
    params = rospy.get_param("~")
    pub = rospy.Publisher("ur/cmd_vel", TwistStamped, queue_size=10)

    def on_tick(stamp, _pose, cmd):
        v = twist_to_array(cmd) if cmd is not None else np.zeros(3)
        problem = (cmd is not None and frame_problem(cmd.header.frame_id, params["input_frames"])) or velocity_problem(
            v, params["max_speed"]
        )
        if problem:
            warn_throttled("relay_bad_velocity", "smoke relay: rejected user/cmd_vel (%s); commanding zero", problem)
            v = np.zeros(3)
        pub.publish(array_to_twist(v, stamp))

    TickInputs([("ur/gripper_pose", PoseStamped), ("user/cmd_vel", TwistStamped)], on_tick, params["input_timeout"])
    rospy.spin()


if __name__ == "__main__":
    role = rospy.myargv(sys.argv)[1]
    rospy.init_node("smoke_" + role)
    {"tick_source": tick_source, "relay": relay}[role]()

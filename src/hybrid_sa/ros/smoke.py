"""Smoke graph nodes: a /clock + tick source and a validating velocity relay (plumbing check)."""
import time

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, TwistStamped
from rosgraph_msgs.msg import Clock

from hybrid_sa.ros.conversions import array_to_twist, make_pose_stamped, twist_to_array
from hybrid_sa.ros.log import warn_throttled
from hybrid_sa.ros.params import node_params
from hybrid_sa.ros.tick import TickInputs
from hybrid_sa.validation import frame_problem, velocity_problem


class SmokeTickSource:
    """Owns sim time: publishes /clock and a stamped tick on ur/gripper_pose at tick_rate."""

    def __init__(self):
        self.params = node_params("smoke")
        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        self.tick_pub = rospy.Publisher("ur/gripper_pose", PoseStamped, queue_size=10)

    def spin(self):
        dt = 1.0 / self.params["tick_rate"]
        now = rospy.Time(0)
        while not rospy.is_shutdown():
            now += rospy.Duration.from_sec(dt)
            self.clock_pub.publish(Clock(clock=now))
            self.tick_pub.publish(make_pose_stamped(np.zeros(3), (0, 0, 0, 1), now, "base_link"))
            time.sleep(dt / self.params["real_time_factor"])


class SmokeRelay:
    """Republishes user/cmd_vel on ur/cmd_vel once per tick, stamped with the tick; bad input -> zero."""

    def __init__(self):
        self.params = node_params("smoke")
        self.pub = rospy.Publisher("ur/cmd_vel", TwistStamped, queue_size=10)
        self.inputs = TickInputs([("ur/gripper_pose", PoseStamped), ("user/cmd_vel", TwistStamped)],
                                 self.on_tick, self.params["input_timeout"])

    def on_tick(self, stamp, _pose, cmd):
        v = twist_to_array(cmd) if cmd is not None else np.zeros(3)
        problem = (cmd is not None and frame_problem(cmd.header.frame_id, self.params["input_frames"])) \
            or velocity_problem(v, self.params["max_speed"])
        if problem:
            warn_throttled("relay_bad_velocity", "smoke relay: rejected user/cmd_vel (%s); commanding zero", problem)
            v = np.zeros(3)
        self.pub.publish(array_to_twist(v, stamp))

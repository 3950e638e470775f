"""MYO control node (thesis 3.3): sensor_msgs/Imu + gesture names -> user/cmd_vel and user/pick.

Subscribes myo/imu (sensor_msgs/Imu: orientation only; orientation_covariance[0] == -1, the
message's "no orientation" mark, and a frame_id outside imu_frames, another IMU, are rejected) and myo/gesture (std_msgs/String: the pose name as
ros_myo's myo_gest_str, see config/myo_control.yaml). Publishes user/cmd_vel (TwistStamped, base_link) once
per tick (hybrid_sa.ros.input_tick) and user/pick (std_msgs/Empty) on a fist. Staleness is judged in
ROS time: an IMU message counts from when it is received, so the driver's clock does not matter.
"""

import math
import threading

import numpy as np
import rospy
from geometry_msgs.msg import TwistStamped
from sensor_msgs.msg import Imu
from std_msgs.msg import Empty, String

from hybrid_sa.inputs.myo_control import MyoController
from hybrid_sa.protocol.status import MyoStatus as MY
from hybrid_sa.protocol.status import Status
from hybrid_sa.protocol.validation import frame_problem, velocity_problem
from hybrid_sa.ros.conversions import array_to_twist, quaternion_to_array
from hybrid_sa.ros.input_tick import InputTicker
from hybrid_sa.ros.log import warn_status
from hybrid_sa.ros.params import node_params
from hybrid_sa.ros.status import StatusPublisher
from hybrid_sa.ros.tick import tick_publisher


class MyoControlNode:
    """Owns a MyoController; converts messages in, publishes v_in per tick."""

    def __init__(self):
        self.params = p = node_params("myo_control")
        self.controller = MyoController(
            math.radians(p.threshold_deg), p.speed, p.axis_map, p.planar, p.stale_timeout, p.start_active
        )
        self._lock = threading.Lock()
        self.status = Status(MY)  # settled per tick, set by an IMU message ignored
        self.status_pub = StatusPublisher("myo_control", self.status)
        self.cmd_pub = tick_publisher("user/cmd_vel", TwistStamped)
        self.pick_pub = rospy.Publisher("user/pick", Empty, queue_size=10)
        rospy.Subscriber("myo/imu", Imu, self.on_imu, queue_size=50)
        rospy.Subscriber("myo/gesture", String, self.on_gesture, queue_size=50)
        self.ticker = InputTicker(self.on_tick, p.tick_rate)
        rospy.loginfo(
            "myo control: %s, axis map %s, threshold %.1f deg, v_o %.3f m/s%s",
            "active" if p.start_active else "waiting for a double tap",
            p.axis_map,
            p.threshold_deg,
            p.speed,
            ", planar" if p.planar else "",
        )

    def on_imu(self, msg):
        problem = frame_problem(msg.header.frame_id, self.params.imu_frames)
        if problem:
            warn_status(
                self.status,
                MY.IMU_FRAME_REJECTED,
                "myo_imu_frame",
                "myo control: myo/imu ignored (%s): not the armband's orientation",
                problem,
            )
            return
        if msg.orientation_covariance[0] == -1.0:
            warn_status(
                self.status,
                MY.NO_ORIENTATION,
                "myo_no_orientation",
                "myo control: myo/imu carries no orientation (orientation_covariance[0] == -1); ignored",
            )
            return
        q = quaternion_to_array(msg.orientation)
        with self._lock:
            usable = self.controller.on_orientation(q, rospy.Time.now().to_sec())
        if not usable:
            warn_status(
                self.status,
                MY.BAD_QUATERNION,
                "myo_bad_quaternion",
                "myo control: unusable orientation %s on myo/imu; ignored",
                np.array2string(q, precision=3),
            )

    def on_gesture(self, msg):
        with self._lock:
            event = self.controller.on_gesture(msg.data, rospy.Time.now().to_sec())
        if event == "pick":
            self.pick_pub.publish(Empty())
        if event:
            rospy.loginfo("myo control: %s (gesture %s)", event, msg.data)

    def on_tick(self, stamp):
        t = stamp.to_sec()
        with self._lock:
            v = self.controller.command(t)
            stale = self.controller.stale(t)
        if stale:
            warn_status(
                self.status,
                MY.STALE_IMU,
                "myo_stale",
                "myo control: no myo/imu in the last %.2f s; commanding zero",
                self.params.stale_timeout,
                how="outcome",
            )
        problem = velocity_problem(v, self.params.max_speed)
        if problem:
            warn_status(
                self.status,
                MY.BAD_VELOCITY,
                "myo_bad_velocity",
                "myo control: %s (check speed); commanding zero",
                problem,
                how="outcome",
            )
            v = np.zeros(3)
        self.cmd_pub.publish(array_to_twist(v, stamp))
        self.status.settle(stamp)

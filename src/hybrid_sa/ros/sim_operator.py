"""Simulated operator node (hybrid_sa.inputs.sim_operator): a person at the MYO, for unattended studies.

Watches ur/gripper_pose (the scene as the person sees it; the goal and obstacles come from the world
YAML) and publishes myo/imu (sensor_msgs/Imu, orientation only, as imu_replay) at ~imu_rate in ROS
time and myo/gesture (std_msgs/String) when its pose changes, for myo_control to turn into v_in.
Sim time: it advances at each gripper pose, so in lockstep it follows the simulator tick by tick.
"""

import threading

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import Imu
from std_msgs.msg import String

from hybrid_sa.inputs.sim_operator import SimulatedOperator, load_profile
from hybrid_sa.protocol.param_schema import ParameterError
from hybrid_sa.protocol.params import node_defaults
from hybrid_sa.protocol.world import load_world
from hybrid_sa.ros.conversions import pose_to_position
from hybrid_sa.ros.imu_replay import imu_message
from hybrid_sa.ros.log import warn_throttled
from hybrid_sa.ros.params import exit_on_bad_configuration, node_params


class SimOperatorNode:
    def __init__(self):
        self.params = p = node_params("sim_operator")
        myo = node_defaults("myo_control")  # what the MYO control it drives reads
        try:
            profile = load_profile(p.profile)
            self.operator = SimulatedOperator.from_world(
                profile,
                load_world(p.world),
                p.goal,
                node_defaults("trial_supervisor").pick_offset,
                axis_map=myo.axis_map,
                planar=p.planar,
                seed=p.seed,
                start_double_tap=p.start_double_tap,
                neutral_rpy_deg=p.neutral_rpy_deg,
                myo_speed=myo.speed,
                myo_threshold_deg=myo.threshold_deg,
            )
        except (ParameterError, ValueError, KeyError, OSError) as e:
            exit_on_bad_configuration("%s" % e)
        self.period = 1.0 / p.imu_rate
        self.next_sample = None
        self.lock = threading.Lock()
        self.imu_pub = rospy.Publisher("myo/imu", Imu, queue_size=50)
        self.gesture_pub = rospy.Publisher("myo/gesture", String, queue_size=10)
        rospy.Subscriber("ur/gripper_pose", PoseStamped, self.on_pose, queue_size=10)
        rospy.loginfo(
            "sim_operator: profile %s (%s), seed %d, towards %s in %s%s",
            p.profile,
            profile["description"],
            p.seed,
            p.goal,
            p.world,
            ", planar" if p.planar else "",
        )

    def on_pose(self, msg):
        t = msg.header.stamp.to_sec()
        position = pose_to_position(msg)
        if not np.all(np.isfinite(position)):
            warn_throttled("sim_operator_pose", "sim_operator: non-finite gripper pose; not looked at")
            return
        with self.lock:
            self.operator.observe(t, position)
            if self.next_sample is None:
                self.next_sample = t
            while self.next_sample <= t + 1e-9:
                q, gesture = self.operator.step(self.next_sample)
                self.imu_pub.publish(imu_message(q, rospy.Time.from_sec(self.next_sample), self.params.frame_id))
                if gesture:
                    self.gesture_pub.publish(String(data=gesture))
                    rospy.loginfo("sim_operator: %s at t=%.2f", gesture, self.next_sample)
                self.next_sample += self.period

"""Replay of a recorded MYO session (format: hybrid_sa.inputs.imu_recording; recorded by hybrid_sa.ros.imu_record).

ImuReplay publishes myo/imu (sensor_msgs/Imu, orientation only: the other covariances are marked
-1, "not provided") and myo/gesture (std_msgs/String) at the recording's times in ROS time, so under
use_sim_time it follows the simulator's clock (and lockstep). ImuRecorder writes what arrives on the
same topics, timed on receipt in ROS time (an IMU outside myo_control.yaml's imu_frames is not recorded).
"""

import rospy
from sensor_msgs.msg import Imu
from std_msgs.msg import String

from hybrid_sa.inputs.imu_recording import read_recording, recording_path
from hybrid_sa.ros.params import node_params


class ImuReplay:
    """Plays one recording (loop: again and again), starting start_delay s of ROS time after the clock runs."""

    def __init__(self):
        self.params = node_params("imu_replay")
        self.path = recording_path(self.params.file)
        self.samples = read_recording(self.path)
        self.imu_pub = rospy.Publisher("myo/imu", Imu, queue_size=50)
        self.gesture_pub = rospy.Publisher("myo/gesture", String, queue_size=10)

    def spin(self):
        rate = float(self.params.rate)
        while not rospy.is_shutdown() and rospy.Time.now().is_zero():
            rospy.sleep(0.01)  # sim time: wait for the first /clock
        try:
            start = rospy.Time.now() + rospy.Duration(self.params.start_delay)
            while True:
                rospy.loginfo(
                    "imu replay: %s (%d samples, %.1f s)",
                    self.path,
                    len(self.samples),
                    self.samples[-1].t / rate if self.samples else 0.0,
                )
                for s in self.samples:
                    rospy.sleep(start + rospy.Duration(s.t / rate) - rospy.Time.now())
                    self.publish(s)
                if not self.params.loop:
                    break
                start = rospy.Time.now() + rospy.Duration(self.params.loop_pause)
            rospy.loginfo("imu replay: finished")
        except (rospy.ROSInterruptException, rospy.ROSTimeMovedBackwardsException):
            pass

    def publish(self, sample):
        if sample.q is not None:
            self.imu_pub.publish(imu_message(sample.q, rospy.Time.now(), self.params.frame_id))
        if sample.gesture:
            self.gesture_pub.publish(String(data=sample.gesture))


def imu_message(q, stamp, frame_id):
    """sensor_msgs/Imu with orientation q (x, y, z, w) only: the other two marked -1, "not provided"."""
    msg = Imu()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = (float(c) for c in q)
    msg.angular_velocity_covariance[0] = -1.0
    msg.linear_acceleration_covariance[0] = -1.0
    return msg

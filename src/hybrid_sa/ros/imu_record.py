"""The imu_record node: what arrives on myo/imu and myo/gesture, written as a recording for imu_replay
(hybrid_sa.inputs.imu_recording), timed on receipt in ROS time (an IMU outside myo_control.yaml's imu_frames
is not recorded)."""

import threading

import rospy
from sensor_msgs.msg import Imu
from std_msgs.msg import String

from hybrid_sa.inputs.imu_recording import Sample, write_recording
from hybrid_sa.protocol.params import node_defaults
from hybrid_sa.protocol.validation import frame_problem
from hybrid_sa.ros.conversions import quaternion_to_array
from hybrid_sa.ros.log import warn_throttled


class ImuRecorder:
    """Collects myo/imu and myo/gesture; save() writes them (times from the first message)."""

    def __init__(self, path):
        self.path = path
        self.samples = []
        self._lock = threading.Lock()
        self.imu_frames = node_defaults("myo_control").imu_frames  # what the MYO control would accept
        rospy.Subscriber("myo/imu", Imu, self.on_imu)
        rospy.Subscriber("myo/gesture", String, lambda m: self._add(None, m.data.strip().upper()))

    def on_imu(self, msg):
        problem = frame_problem(msg.header.frame_id, self.imu_frames)
        if problem:
            warn_throttled("imu_record_frame", "imu record: myo/imu not recorded (%s): not the armband's", problem)
            return
        self._add(quaternion_to_array(msg.orientation), None)

    def _add(self, q, gesture):
        with self._lock:
            now = rospy.Time.now().to_sec()
            if self.samples and now < self.samples[-1].t:
                return  # time jumped back (sim reset): keep the file monotonic
            self.samples.append(Sample(now, q, gesture))

    def save(self):
        with self._lock:
            t0 = self.samples[0].t if self.samples else 0.0
            rows = [Sample(s.t - t0, s.q, s.gesture) for s in self.samples]
        write_recording(self.path, rows, comment="Recorded by hybrid_sa imu_record")
        rospy.loginfo("imu record: %d samples to %s", len(rows), self.path)

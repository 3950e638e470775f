"""geometry_msgs <-> numpy (SI units, (x, y, z) and quaternions (x, y, z, w))."""

import numpy as np
from geometry_msgs.msg import Pose, PoseStamped, TwistStamped


def vector_to_array(v):
    """geometry_msgs Vector3 or Point -> np.ndarray(3)."""
    return np.array([v.x, v.y, v.z], dtype=float)


def quaternion_to_array(q):
    """geometry_msgs Quaternion -> np.ndarray(4) (x, y, z, w)."""
    return np.array([q.x, q.y, q.z, q.w], dtype=float)


def twist_to_array(msg):
    """TwistStamped (or Twist) -> its linear velocity as np.ndarray(3)."""
    twist = getattr(msg, "twist", msg)
    return vector_to_array(twist.linear)


def array_to_twist(v, stamp, frame_id="base_link"):
    """Linear velocity (3,) -> TwistStamped with zero angular velocity."""
    msg = TwistStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    linear = msg.twist.linear  # set in place: a new Vector3 costs more than the rest of the message
    linear.x, linear.y, linear.z = np.asarray(v, dtype=float).tolist()
    return msg


def pose_to_position(msg):
    """Pose or PoseStamped -> position np.ndarray(3)."""
    pose = getattr(msg, "pose", msg)
    return vector_to_array(pose.position)


def make_pose(position, orientation=(0.0, 0.0, 0.0, 1.0)):
    """Position (3,) and quaternion (x, y, z, w) -> geometry_msgs Pose."""
    pose = Pose()
    _set_pose(pose, position, orientation)
    return pose


def make_pose_stamped(position, orientation, stamp, frame_id):
    """Position, quaternion, stamp and frame -> PoseStamped."""
    msg = PoseStamped()
    _set_pose(msg.pose, position, orientation)
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    return msg


def _set_pose(pose, position, orientation):
    """Fields set in place (a message per field costs more than the rest of a tick's conversions)."""
    p, q = pose.position, pose.orientation
    p.x, p.y, p.z = np.asarray(position, dtype=float).tolist()
    q.x, q.y, q.z, q.w = np.asarray(orientation, dtype=float).tolist()

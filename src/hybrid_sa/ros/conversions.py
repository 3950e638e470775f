"""geometry_msgs <-> numpy (SI units, (x, y, z) and quaternions (x, y, z, w))."""
import numpy as np
from geometry_msgs.msg import Point, Pose, PoseStamped, Quaternion, TwistStamped, Vector3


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
    msg.twist.linear = Vector3(*(float(c) for c in v))
    return msg


def pose_to_position(msg):
    """Pose or PoseStamped -> position np.ndarray(3)."""
    pose = getattr(msg, "pose", msg)
    return vector_to_array(pose.position)


def make_pose(position, orientation=(0.0, 0.0, 0.0, 1.0)):
    """Position (3,) and quaternion (x, y, z, w) -> geometry_msgs Pose."""
    return Pose(position=Point(*(float(c) for c in position)),
                orientation=Quaternion(*(float(c) for c in orientation)))


def make_pose_stamped(position, orientation, stamp, frame_id):
    """Position, quaternion, stamp and frame -> PoseStamped."""
    msg = PoseStamped(pose=make_pose(position, orientation))
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    return msg

"""MYO control (thesis 3.3): arm orientation -> thresholded velocity, and the gesture state machine.

Quaternions are (x, y, z, w), ROS order. Euler angles are roll, pitch, yaw about the fixed x, y, z
axes (tf's euler_from_quaternion, axes 'sxyz'). Gestures are named as the common ROS MYO drivers
name them on their string topic (ros_myo's myo_gest_str: REST, FIST, WAVE_IN, WAVE_OUT,
FINGERS_SPREAD, THUMB_TO_PINKY). The MYO firmware's pose 5 is the SDK's "double tap"; myo-raw based
drivers call it THUMB_TO_PINKY, so both names mean double tap here.
"""

import numpy as np

ANGLES = ("roll", "pitch", "yaw")
DOUBLE_TAP_NAMES = ("DOUBLE_TAP", "THUMB_TO_PINKY")
FIST_NAMES = ("FIST",)


def quaternion_multiply(q1, q2):
    """Hamilton product q1·q2 of (x, y, z, w) quaternions (broadcasts over leading axes)."""
    x1, y1, z1, w1 = np.moveaxis(np.asarray(q1, dtype=float), -1, 0)
    x2, y2, z2, w2 = np.moveaxis(np.asarray(q2, dtype=float), -1, 0)
    return np.stack(
        [
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        ],
        axis=-1,
    )


def quaternion_inverse(q):
    """Inverse of a (x, y, z, w) quaternion: its conjugate over its squared norm."""
    q = np.asarray(q, dtype=float)
    return q * np.array([-1.0, -1.0, -1.0, 1.0]) / np.sum(q * q, axis=-1, keepdims=True)


def quaternion_from_euler(roll, pitch, yaw):
    """(x, y, z, w) of the rotation roll about x, then pitch about y, then yaw about z (fixed axes)."""
    cr, sr = np.cos(roll / 2.0), np.sin(roll / 2.0)
    cp, sp = np.cos(pitch / 2.0), np.sin(pitch / 2.0)
    cy, sy = np.cos(yaw / 2.0), np.sin(yaw / 2.0)
    return np.stack(
        [
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ],
        axis=-1,
    )


def euler_from_quaternion(q):
    """(roll, pitch, yaw) of a unit (x, y, z, w) quaternion, fixed axes x-y-z (tf's 'sxyz')."""
    x, y, z, w = np.moveaxis(np.asarray(q, dtype=float), -1, 0)
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=-1)


def normalized_quaternion(q):
    """q scaled to unit norm, or None when it is not 4 finite numbers of usable norm."""
    q = np.asarray(q, dtype=float)
    if q.shape != (4,) or not np.all(np.isfinite(q)):
        return None
    norm = float(np.linalg.norm(q))
    return q / norm if norm > 1e-6 else None


def arm_orientation(q_in, q_start):
    """Eq. 3.7: q_arm = q_in · q_start⁻¹, the orientation relative to the neutral pose."""
    return quaternion_multiply(q_in, quaternion_inverse(q_start))


def parse_axis_map(axis_map):
    """("roll", "-pitch", "none", ...) -> (angle index or -1, sign) per axis x, y, z (eq. 3.8-3.9)."""
    if len(axis_map) != 3:
        raise ValueError("axis_map needs one entry per axis x, y, z, got %r" % (axis_map,))
    parsed = []
    for entry in axis_map:
        name = str(entry).strip().lower()
        sign = -1.0 if name.startswith("-") else 1.0
        name = name.lstrip("+-")
        if name == "none":
            parsed.append((-1, 0.0))
        elif name in ANGLES:
            parsed.append((ANGLES.index(name), sign))
        else:
            raise ValueError("axis_map entry %r: expected [-]roll, [-]pitch, [-]yaw or none" % entry)
    return parsed


def velocity_from_orientation(q_arm, threshold, speed, axis_map=("roll", "pitch", "yaw")):
    """Eq. 3.8-3.11: v_a = ±speed where the angle mapped to axis a is beyond ±threshold, else 0.

    axis_map[i] names the angle (roll, pitch, yaw; a leading "-" flips it; "none" disables the
    axis) that drives axis i of (x, y, z); threshold in radians, speed (v_o) in m/s.
    """
    angles = euler_from_quaternion(q_arm)
    v = np.zeros(3)
    for axis, (index, sign) in enumerate(parse_axis_map(axis_map)):
        if index >= 0:
            gamma = sign * angles[index]
            v[axis] = speed * (float(gamma >= threshold) - float(gamma <= -threshold))
    return v


class MyoController:
    """Gestures and orientations in, v_in out (thesis 3.3): the ROS-free state of the MYO control.

    The first orientation, and the first after each restart by double tap, is q_start. A double
    tap toggles control (stopping gives zero; starting re-zeroes). A fist asks for a pick while
    control is on. Gestures are edge-triggered, as drivers report the current pose and may repeat
    it: a gesture acts when the pose changes to it. With no orientation for stale_timeout seconds
    the command is zero. planar zeroes z (the first MYO experiment, 3.6.1).
    """

    def __init__(
        self, threshold, speed, axis_map=("roll", "pitch", "yaw"), planar=False, stale_timeout=0.5, start_active=True
    ):
        parse_axis_map(axis_map)  # fail at construction, not at the first message
        self.threshold = threshold
        self.speed = speed
        self.axis_map = tuple(axis_map)
        self.planar = planar
        self.stale_timeout = stale_timeout
        self.active = start_active
        self.q_start = None
        self.q_in = None
        self.t_in = None
        self._pose = "REST"

    def on_orientation(self, q, t):
        """A new orientation q_in at time t (s); False (and ignored) when q is not a usable quaternion."""
        q = normalized_quaternion(q)
        if q is None:
            return False
        self.q_in, self.t_in = q, t
        if self.active and self.q_start is None:
            self.q_start = q
        return True

    def on_gesture(self, name, t):
        """The driver's current pose name at time t; returns "start", "stop", "pick" or None."""
        pose = str(name).strip().upper()
        if pose == self._pose:
            return None
        self._pose = pose
        if pose in DOUBLE_TAP_NAMES:
            self.active = not self.active
            # Re-zero at the orientation the arm has now; at the next one if none is fresh.
            self.q_start = self.q_in if self.active and not self.stale(t) else None
            return "start" if self.active else "stop"
        if pose in FIST_NAMES and self.active:
            return "pick"
        return None

    def stale(self, t):
        """True when no orientation arrived in the last stale_timeout seconds before t."""
        return self.t_in is None or t - self.t_in > self.stale_timeout

    def command(self, t):
        """v_in at time t (eq. 3.7-3.11): zero while stopped, before the first or with a stale orientation."""
        if not self.active or self.q_start is None or self.stale(t):
            return np.zeros(3)
        v = velocity_from_orientation(
            arm_orientation(self.q_in, self.q_start), self.threshold, self.speed, self.axis_map
        )
        if self.planar:
            v[2] = 0.0
        return v

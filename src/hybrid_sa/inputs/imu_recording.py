"""IMU + gesture recordings as CSV, so a MYO session is recorded once and replayed (scripts/imu_replay).

Format (one header line, then one row per sample; lines starting with "#" are comments):

    t,qx,qy,qz,qw,gesture
    0.00,0.0,0.0,0.3420,0.9397,
    1.02,0.0,0.0,0.3420,0.9397,FIST

- t: seconds since the start of the recording, non-decreasing.
- qx, qy, qz, qw: the armband's orientation (sensor_msgs/Imu.orientation, ROS order). All four
  empty: the row carries only a gesture (no IMU message, e.g. during a dropout).
- gesture: the pose the classifier reports from then on, named as ros_myo's myo_gest_str (REST,
  FIST, DOUBLE_TAP or THUMB_TO_PINKY, ...); empty when unchanged (nothing is published).
"""

import csv
import math
import os

import numpy as np

from hybrid_sa.inputs.myo_control import quaternion_from_euler, quaternion_multiply
from hybrid_sa.protocol.params import config_path

HEADER = ("t", "qx", "qy", "qz", "qw", "gesture")


def recording_path(name):
    """A path as given, or a name under config/recordings/ (".csv" optional)."""
    if os.path.exists(name):
        return name
    return config_path("recordings", name if name.endswith(".csv") else name + ".csv")


class Sample:
    """One row: time t (s), orientation q (np.ndarray(4), x y z w) or None, gesture name or None."""

    __slots__ = ("t", "q", "gesture")

    def __init__(self, t, q=None, gesture=None):
        self.t = float(t)
        self.q = None if q is None else np.asarray(q, dtype=float)
        self.gesture = gesture or None

    def __repr__(self):
        return "Sample(%.3f, %s, %s)" % (self.t, None if self.q is None else self.q.tolist(), self.gesture)


def read_recording(path):
    """The samples of a recording CSV, checked; ValueError naming the line on any problem."""
    samples = []
    with open(path, newline="") as f:
        lines = [(n, line) for n, line in enumerate(f, 1) if line.strip() and not line.lstrip().startswith("#")]
    rows = csv.reader([line for _, line in lines])
    header = next(rows, None)
    if header is None or tuple(h.strip() for h in header) != HEADER:
        raise ValueError("%s: the first row must be the header %s, got %r" % (path, ",".join(HEADER), header))
    for (lineno, _), row in zip(lines[1:], rows):
        where = "%s line %d" % (path, lineno)
        if len(row) != len(HEADER):
            raise ValueError("%s: expected %d fields, got %d" % (where, len(HEADER), len(row)))
        fields = [c.strip() for c in row]
        try:
            t = float(fields[0])
            q = None if all(c == "" for c in fields[1:5]) else [float(c) for c in fields[1:5]]
        except ValueError as e:
            raise ValueError("%s: %s" % (where, e)) from None
        if not math.isfinite(t) or (samples and t < samples[-1].t):
            raise ValueError("%s: time %r is not finite or goes backwards" % (where, fields[0]))
        if q is not None and (not all(map(math.isfinite, q)) or np.linalg.norm(q) < 1e-6):
            raise ValueError("%s: quaternion %r is not finite or has zero norm" % (where, q))
        if q is None and not fields[5]:
            raise ValueError("%s: a row needs a quaternion, a gesture or both" % where)
        samples.append(Sample(t, q, fields[5].upper() or None))
    return samples


def write_recording(path, samples, comment=None):
    """Writes samples (Sample or (t, q or None, gesture or None)) as a recording CSV."""
    with open(path, "w", newline="") as f:
        for line in (comment or "").splitlines():
            f.write("# %s\n" % line)
        out = csv.writer(f, lineterminator="\n")
        out.writerow(HEADER)
        for s in samples:
            s = s if isinstance(s, Sample) else Sample(*s)
            q = ["", "", "", ""] if s.q is None else ["%.6f" % c for c in s.q]
            out.writerow(["%.4f" % s.t] + q + [s.gesture or ""])


def synthetic_recording(segments, rate=50.0, neutral_rpy_deg=(0.0, 0.0, 0.0)):
    """Samples of a scripted session: segments of (duration s, (roll, pitch, yaw) deg or None, gesture).

    Each segment holds the arm at that rotation from the neutral pose, q_in = q_delta · q_neutral
    (so eq. 3.7 recovers q_delta), sampled at rate Hz (the MYO's IMU runs at 50 Hz); None is a
    dropout (gesture-only rows at most); a gesture, if any, is reported at the segment's start.
    """
    q_neutral = quaternion_from_euler(*np.radians(neutral_rpy_deg))
    samples, start = [], 0.0
    for duration, rpy_deg, gesture in segments:
        n = max(1, int(round(duration * rate)))
        q = None if rpy_deg is None else quaternion_multiply(quaternion_from_euler(*np.radians(rpy_deg)), q_neutral)
        if q is None and gesture:
            samples.append(Sample(start, None, gesture))
        elif q is not None:
            samples.extend(Sample(start + i / rate, q, gesture if i == 0 else None) for i in range(n))
        start += n / rate
    return samples

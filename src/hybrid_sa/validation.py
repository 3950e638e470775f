"""Input checks shared by every node: a command is finite and within its speed limit."""
import numpy as np


def velocity_problem(v, max_speed):
    """Why velocity v cannot be used (a short reason), or None when it is finite and |v| <= max_speed."""
    v = np.asarray(v, dtype=float)
    if not np.all(np.isfinite(v)):
        return "non-finite component %s" % np.array2string(v, precision=3)
    speed = float(np.linalg.norm(v))
    if speed > max_speed:
        return "speed %.3f m/s above the limit %.3f m/s" % (speed, max_speed)
    return None

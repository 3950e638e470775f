"""Input checks shared by every node: a stamped input is in an accepted frame; a command is finite
and within its speed limit (and a clamp stays below that limit); a message comes from a node allowed
to send it."""

import math

import numpy as np

# A clamp stays this fraction below the limit it serves, so float rounding (or a node's slightly
# different check) never rejects a clamped command downstream, and the arm has room for its dynamics.
CLAMP_MARGIN = 0.01


def clamp_speed(v, max_speed):
    """v scaled down to norm max_speed * (1 - CLAMP_MARGIN) when faster than that (direction kept)."""
    v = np.asarray(v, dtype=float)
    limit = max_speed * (1.0 - CLAMP_MARGIN)
    speed = float(np.linalg.norm(v))
    return v * (limit / speed) if speed > limit else v


def frame_problem(frame_id, accepted):
    """Why a stamped input in frame_id cannot be used (not one of the accepted frames), or None.

    A leading '/' is ignored (tf2 drops it too); "" (no frame) is accepted only when listed.
    """
    return None if frame_id.lstrip("/") in accepted else "frame %r not in %s" % (frame_id, sorted(accepted))


def velocity_problem(v, max_speed):
    """Why velocity v cannot be used (a short reason), or None when it is finite and |v| <= max_speed."""
    components = np.asarray(v, dtype=float).ravel().tolist()  # plain floats: ~20x faster than numpy for 3
    if not all(map(math.isfinite, components)):
        return "non-finite component %s" % np.array2string(np.asarray(components), precision=3)
    speed = math.hypot(*components)
    if speed > max_speed:
        return "speed %.3f m/s above the limit %.3f m/s" % (speed, max_speed)
    return None


def sender_problem(callerid, allowed):
    """Why a message published by node `callerid` (its connection header's caller id) is refused (not one
    of the allowed node names), or None. In ROS 1 any process can publish on any topic; this binds a
    topic to the node that has business sending it (a process may still take that node's name: the
    master then shuts the real one down, which its own launch reports)."""
    return None if callerid in allowed else "sent by %s, not by %s" % (callerid, " or ".join(sorted(allowed)))

"""Rate-limited logging keyed by an explicit key, so one helper can log many distinct problems.

rospy's *_throttle functions key on the calling line, so a shared helper would silence all but one
problem; these key on what the caller names. The period is wall time: in lockstep, sim time may run
many times faster (or stand still).
"""
import time

import rospy

_last_logged = {}


def _throttled(log, key, period, msg, *args):
    now = time.monotonic()
    last = _last_logged.get(key)
    if last is not None and now - last < period:
        return False
    _last_logged[key] = now
    log(msg, *args)
    return True


def warn_throttled(key, msg, *args, period=2.0):
    """rospy.logwarn at most once per period (wall seconds) for this key; True when logged."""
    return _throttled(rospy.logwarn, key, period, msg, *args)


def err_throttled(key, msg, *args, period=2.0):
    """rospy.logerr at most once per period (wall seconds) for this key; True when logged."""
    return _throttled(rospy.logerr, key, period, msg, *args)

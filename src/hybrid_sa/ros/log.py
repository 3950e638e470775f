"""Rate-limited logging keyed by an explicit key, so one helper can log many distinct problems.

rospy's *_throttle functions key on the calling line, so a shared helper would silence all but one
problem; these key on what the caller names. The period is wall time: in lockstep, sim time may run
many times faster (or stand still).
"""
import collections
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


class ZeroedCommands:
    """Zero commands counted by cause, each cause logged under its own throttle key: one problem
    (a dead node) cannot hide another (a bad frame) in the log (docs/architecture.md "Rules every node keeps")."""

    def __init__(self, node):
        self.node = node
        self.counts = collections.Counter()

    def zero(self, cause, detail, *args, error=False):
        """Count one zero command of this cause and log it (at most every 2 s per cause)."""
        self.counts[cause] += 1
        log = err_throttled if error else warn_throttled
        log("%s zero %s" % (self.node, cause), "%s: %s (" + detail + "); commanding zero (%d so far)",
            self.node, cause, *args, self.counts[cause])

    def summary(self):
        """'cause n, cause n' (or 'none')."""
        return ", ".join("%s %d" % kv for kv in sorted(self.counts.items())) or "none"

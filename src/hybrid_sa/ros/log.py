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


def warn_status(status, code, key, msg, *args, period=2.0, error=False, how="set"):
    """A rate-limited warning (error: an error) of `code`, its name last in the line, and the code in
    `status`: how "set" (an event: a refused message), "note" (a warning of the decision under way) or
    "outcome" (that decision's outcome: a drop). The status detail is the line (formatted on a change only), its
    subject the throttle key (a cause: a new key of the same code is a change)."""
    getattr(status, how)(code, msg, *args, subject=key)
    return _throttled(rospy.logerr if error else rospy.logwarn, key, period, msg + " [%s]", *args, code.name)


class ZeroedCommands:
    """Zero commands counted by cause, each cause logged under its own throttle key: one problem
    (a dead node) cannot hide another (a bad frame) in the log (docs/architecture.md "Rules every node keeps").
    Each zero is the outcome of the decision under way in `status` (hybrid_sa.protocol.status.Status), its
    code given by the caller; the cause is its subject (a new cause of the same code is a change)."""

    def __init__(self, node, status):
        self.node, self.status = node, status
        self.counts = collections.Counter()

    def zero(self, code, cause, detail, *args, error=False, subject=None):
        """Count one zero command of this cause, make `code` the outcome of the decision under way and log it
        (at most every 2 s per cause), the code's name last. `subject`: what makes a new status of the same
        cause (default: the cause alone)."""
        self.counts[cause] += 1
        self.status.outcome(code, "%s (" + detail + ")", cause, *args, subject=cause if subject is None else subject)
        log = err_throttled if error else warn_throttled
        log(
            "%s zero %s" % (self.node, cause),
            "%s: %s (" + detail + "); commanding zero (%d so far) [%s]",
            self.node,
            cause,
            *args,
            self.counts[cause],
            code.name,
        )

    def summary(self):
        """'cause n, cause n' (or 'none')."""
        return ", ".join("%s %d" % kv for kv in sorted(self.counts.items())) or "none"

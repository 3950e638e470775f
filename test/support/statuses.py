"""The nodes' status codes as the rostests read them (hybrid_sa/NodeStatus on each node's ~status, latched, one
message per change; docs/architecture.md "Status codes"): a test asserts the code a node published for a
tick or a message, not the wording of its log line. Waits are harness waits: generous failure bounds."""

import threading

import harness
import rospy

from hybrid_sa.msg import NodeStatus


class StatusRecorder:
    """Every NodeStatus on `topics` since the last clear(), and the latest of each topic (kept by clear())."""

    def __init__(self, topics):
        self.cond = threading.Condition()
        self.seen = []  # (topic, NodeStatus), since clear()
        self.latest = {}  # topic -> the latest NodeStatus
        self.subs = [rospy.Subscriber(t, NodeStatus, self.on_status, callback_args=t, queue_size=200) for t in topics]

    def on_status(self, msg, topic):
        with self.cond:
            self.seen.append((topic, msg))
            self.latest[topic] = msg
            self.cond.notify_all()

    def wait_connected(self, timeout=60.0):
        harness.wait_connected(self.subs, timeout, "the status topics connected")

    def clear(self):
        with self.cond:
            del self.seen[:]

    def matching(self, topic, code, stamp=None, detail=None, current=False, after=None):
        """The first status of topic since clear() (current: or the latest, older) with this code, stamp
        (None: any; after: any later than it) and detail containing `detail` (None: any), or None."""
        candidates = [m for t, m in self.seen if t == topic]
        if current and topic in self.latest:
            candidates.append(self.latest[topic])
        for m in candidates:
            if (
                m.code == int(code)
                and (stamp is None or m.header.stamp == stamp)
                and (after is None or m.header.stamp > after)
                and (detail is None or detail in m.detail)
            ):
                return m
        return None

    def wait_for(self, topic, code, timeout=harness.TIMEOUT, stamp=None, detail=None, current=False, after=None):
        """The status of matching(), waited for up to timeout; AssertionError naming what came instead."""
        with self.cond:
            self.cond.wait_for(
                lambda: self.matching(topic, code, stamp, detail, current, after) is not None, timeout=timeout
            )
            found = self.matching(topic, code, stamp, detail, current, after)
            if found is None:
                got = [(m.name, m.header.stamp.to_sec(), m.detail[:70]) for t, m in self.seen if t == topic]
                raise AssertionError(
                    "no %s %s%s%s within %.0f s; got %s (latest %s)"
                    % (
                        topic,
                        code.name,
                        ("" if stamp is None else " stamped %.4f" % stamp.to_sec())
                        + ("" if after is None else " stamped after %.4f" % after.to_sec()),
                        "" if detail is None else " naming %r" % detail,
                        timeout,
                        got,
                        self.latest[topic].name if topic in self.latest else "none",
                    )
                )
            return found

    def names(self, topic):
        """The codes' names published on topic since clear(), in order."""
        with self.cond:
            return [m.name for t, m in self.seen if t == topic]

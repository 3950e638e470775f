"""Binds a topic to the nodes that have business sending it (issue 13): the publisher's caller id,
from rospy's connection header, against configured node names; others are refused with a warning
per sender and topic, at most every 2 s (hybrid_sa.protocol.validation.sender_problem says what remains open)."""

import rosgraph.names
import rospy

from hybrid_sa.protocol.validation import sender_problem
from hybrid_sa.ros.log import warn_status, warn_throttled


def caller_id(msg):
    """The node that published msg (rospy sets the connection header on every message it delivers), or '?'."""
    return getattr(msg, "_connection_header", {}).get("callerid", "?")


class AllowedSenders:
    """`refused(topic, msg)` is True (and warns) unless msg comes from one of the node names (relative
    names resolve in this node's namespace, as the launch that names the publisher sees them). status:
    (hybrid_sa.protocol.status.Status, its REFUSED_SENDER code) set by a refusal, or None."""

    def __init__(self, node, names, key="goal_publishers", status=None):
        self.node, self.key, self.status = node, key, status
        self.allowed = {rosgraph.names.resolve_name(n, rospy.get_namespace()) for n in names}

    def refused(self, topic, msg):
        sender = caller_id(msg)
        problem = sender_problem(sender, self.allowed)
        if problem and self.status is not None:
            status, code = self.status
            warn_status(
                status,
                code,
                "%s refused %s %s" % (self.node, topic, sender),
                "%s: refusing %s %s (parameter %s)",
                self.node,
                topic,
                problem,
                self.key,
            )
        elif problem:
            warn_throttled(
                "%s refused %s %s" % (self.node, topic, sender),
                "%s: refusing %s %s (parameter %s)",
                self.node,
                topic,
                problem,
                self.key,
            )
        return problem is not None

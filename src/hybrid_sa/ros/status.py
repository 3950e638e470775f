"""A node's status codes on `~status` (hybrid_sa/NodeStatus; the codes: hybrid_sa.protocol.status): the
node's private topic, `/ca/status`, `/blend/status`, ... under sim.launch's names.

Published latched, one message per change of the stage's Status (a new code, or a new subject of it), so
a cause that holds costs nothing per tick and a late subscriber (rviz, a test) still reads the current
one. The stage only records its changes; a thread of this publisher sends them, woken by the change, so
a tick is not slowed by a status message (nor reordered: its command goes out as before).
"""

import threading

import rospy

from hybrid_sa.msg import NodeStatus


def status_message(node, change):
    """NodeStatus of one hybrid_sa.protocol.status.Change."""
    msg = NodeStatus(node=node, code=int(change.code), name=change.code.name, detail=change.detail)
    if change.stamp is not None:
        msg.header.stamp = change.stamp
    return msg


class StatusPublisher:
    """Publishes `status`'s changes on `~status` (private: `<namespace>/<node name>/status`, so two nodes of
    one kind never share it); the current code first, so the topic has a value from the start. `node`: the
    kind of node (a key of hybrid_sa.protocol.status.STATUS_CODES), the message's `node`."""

    def __init__(self, node, status, topic=None):
        self.node, self.status = node, status
        self.pub = rospy.Publisher(topic or "~status", NodeStatus, queue_size=100, latch=True)
        self.wake = threading.Event()
        status.clock = rospy.Time.now
        with status.lock:
            pending = list(status.changes)
            status.changes.clear()
        if not pending:
            current = NodeStatus(node=node, code=int(status.code), name=status.code.name, detail=status.detail)
            current.header.stamp = status.stamp if status.stamp is not None else rospy.Time.now()
            self.pub.publish(current)
        else:
            for change in pending:
                self.pub.publish(status_message(node, change))
        status.on_change = self.wake.set
        threading.Thread(target=self.run, name=node + "_status", daemon=True).start()

    def run(self):
        while not rospy.is_shutdown():
            self.wake.wait(1.0)
            self.wake.clear()
            self.flush()

    def flush(self):
        """Publishes the changes not published yet."""
        for change in self.status.take():
            try:
                self.pub.publish(status_message(self.node, change))
            except rospy.ROSException:  # shutting down
                return

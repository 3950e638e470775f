"""tf2 lookups for the perception nodes, subscribed to tf only while a node still needs transforms."""

import tf2_ros

from hybrid_sa.ros.log import warn_status, warn_throttled
from hybrid_sa.ros.sensors import transform_to_matrix

LOOKUP_ERRORS = (
    tf2_ros.LookupException,
    tf2_ros.ConnectivityException,
    tf2_ros.ExtrapolationException,
    tf2_ros.InvalidArgumentException,
)


class TransformsWhileNeeded:
    """A tf2 buffer with a listener between listen() and stop().

    With a static map and goals averaged once (thesis 2.3.1) the perception nodes need the camera's
    transform for their first frames only; a listener left subscribed would deserialise every
    control tick's /tf, which on a 2-core machine competes with the control chain. ~reset listens
    again (the static transforms come back latched).
    """

    def __init__(self):
        self.buffer = tf2_ros.Buffer()
        self._listener = None
        self.listen()

    def listen(self):
        if self._listener is None:
            self._listener = tf2_ros.TransformListener(self.buffer)

    def stop(self):
        if self._listener is not None:
            self._listener.unregister()
            self._listener = None

    def lookup(self, target, header, node, status=None):
        """(R, t) target <- header.frame_id at header.stamp, or None (a rate-limited warning by `node`; status:
        (hybrid_sa.protocol.status.Status, its WAITING_FOR_TRANSFORM code) set then, or None)."""
        try:
            tf = self.buffer.lookup_transform(target, header.frame_id, header.stamp)
        except LOOKUP_ERRORS as e:
            if status is not None:
                warn_status(
                    status[0],
                    status[1],
                    node + "_tf",
                    "%s: waiting for the transform %s <- %r at t=%.3f (%s)",
                    node,
                    target,
                    header.frame_id,
                    header.stamp.to_sec(),
                    e,
                )
            else:
                warn_throttled(
                    node + "_tf",
                    "%s: waiting for the transform %s <- %r at t=%.3f (%s)",
                    node,
                    target,
                    header.frame_id,
                    header.stamp.to_sec(),
                    e,
                )
            return None
        return transform_to_matrix(tf)

"""One callback per control tick with every input of that tick, and the publishers and subscribers
of tick topics (docs/architecture.md "One tick").

Lockstep: exact header stamps (message_filters.TimeSynchronizer), so a stage emits exactly one
output per tick once all of its inputs for that tick have arrived. Free-run: each message of the
first topic is a tick and the others contribute their latest message, None when absent or stale.
"""

import contextlib
import ctypes
import warnings

import message_filters
import rospy

from hybrid_sa.protocol.tick_protocol import fresh


def tick_publisher(topic, msg_type, latch=False):
    """A publisher for once-per-tick messages: synchronous (queue_size=None) and tcp_nodelay.

    rospy's queued publishers hand every message to another thread, which on a loaded 2-core
    machine costs more than a whole stage of the chain; a tick message must leave at once.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # rospy warns about queue_size=None, which is meant here
        return rospy.Publisher(topic, msg_type, queue_size=None, tcp_nodelay=True, latch=latch)


M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3  # glibc malloc.h


def keep_freed_heap(trim_threshold=256 << 20, mmap_threshold=16 << 20):
    """glibc malloc: keep freed memory for the next tick instead of handing it back to the OS at once.

    A CA decision allocates ~1 MB of numpy temporaries in a rospy thread, and glibc trimmed that
    thread's arena after every decision: each tick faulted ~250 fresh zeroed pages back in (0.4 ms;
    lockstep ran at 260 instead of 320 ticks/s). False where mallopt is unavailable (not glibc).
    """
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    return bool(mallopt(M_TRIM_THRESHOLD, trim_threshold)) and bool(mallopt(M_MMAP_THRESHOLD, mmap_threshold))


def tick_subscriber(topic, msg_type, callback, **kwargs):
    """A subscriber of a once-per-tick topic: tcp_nodelay, so no tick waits in Nagle's buffer.

    rospy shares one connection per topic and process, and the first subscriber's setting can be
    the one its handshake sends: every subscriber of a tick topic in a node must ask for it.
    """
    return rospy.Subscriber(topic, msg_type, callback, tcp_nodelay=True, **kwargs)


@contextlib.contextmanager
def quiet_at_shutdown():
    """Swallows rospy.ROSException (e.g. "publish() to a closed topic") once rospy is shutting down.

    At shutdown rospy closes the publishers while callbacks and loops still run; their last publish
    is pointless then, not an error. The topics close in a pre-shutdown hook, before is_shutdown()
    turns true, hence is_shutdown_requested(). Before shutdown the exception propagates as usual.
    """
    try:
        yield
    except rospy.ROSException:
        if not rospy.core.is_shutdown_requested():
            raise


def lockstep_enabled():
    """The graph-wide /lockstep parameter (true unless a launch says otherwise)."""
    return bool(rospy.get_param("/lockstep", True))


class TickInputs:
    """callback(stamp, msg_0, msg_1, ...) once per tick; topics[0] defines the tick in free-run.

    max_age [s]: free-run, the latest message of another topic stamped further than this from the
    tick counts as absent (None, hybrid_sa.protocol.tick_protocol.fresh); each node passes its documented
    timeout, so a dead upstream node stops the gripper within it plus one tick. Needed with more
    than one topic.
    """

    def __init__(self, topics, callback, max_age=None, lockstep=None, queue_size=30):
        if len(topics) > 1 and not (max_age is not None and max_age > 0):
            raise ValueError("TickInputs of %d topics needs max_age > 0, got %r" % (len(topics), max_age))
        self._callback = callback
        self._max_age = max_age
        # tcp_nodelay: a tick is one small message that must not wait in Nagle's buffer.
        self._subs = [message_filters.Subscriber(name, msg_type, tcp_nodelay=True) for name, msg_type in topics]
        if lockstep_enabled() if lockstep is None else lockstep:
            self._sync = message_filters.TimeSynchronizer(self._subs, queue_size)
            self._sync.registerCallback(self._on_synced)
        else:
            self._caches = [message_filters.Cache(s, 1) for s in self._subs[1:]]
            self._subs[0].registerCallback(self._on_tick)

    def _on_synced(self, *msgs):
        with quiet_at_shutdown():
            self._callback(msgs[0].header.stamp, *msgs)

    def _on_tick(self, tick_msg):
        stamp = tick_msg.header.stamp
        latest = []
        for cache in self._caches:
            msg = cache.getLast()
            latest.append(msg if msg is not None and fresh(stamp, msg.header.stamp, self._max_age) else None)
        with quiet_at_shutdown():
            self._callback(stamp, tick_msg, *latest)

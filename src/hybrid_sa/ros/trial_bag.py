"""One bag per trial, written by the trial supervisor (rosbag's Python API), so that a bag holds its
trial and nothing after it.

The recorder subscribes to its topics for the whole launch and writes what arrives while a bag is
open, stamped with the receipt time (sim time), as `rosbag record` does, with the publishers'
connection headers (latching included: `rosbag play` re-latches /tf_static, /goals, the maps).
Messages that arrive before the first /clock (sim time 0, "unset") are held and written at the first
valid time, as `rosbag record` waits for a valid time. A bag opens with the last message of every latched topic seen so far, stamped at the opening, as a
fresh `rosbag record` would get them: the start of its trial (static tf, goals, maps, camera frame,
belief). It is written as <name>.bag.active and renamed at close. Messages are written as they
arrive (raw bytes where the subscription is rospy.AnyMsg); an I/O error is kept in `error` and
stops the writing, so that the supervisor can fail the trial instead of ending it without its record.
"""

import os
import threading

import genpy
import rosbag
import rosgraph
import rospy


class TrialBag:
    """Records topics (names resolved in the caller's namespace) into one bag at a time under directory."""

    def __init__(self, topics, directory, events=()):
        self.directory = directory
        self.events = {rospy.resolve_name(t) for t in events}  # zero or more a tick: never "behind"
        self.lock = threading.Lock()
        self.bag = self.path = self.name = None  # the open bag, its file and its trial
        self.error = None
        self.early = []  # (topic, message) received before sim time was valid
        self.latched = {}  # topic -> last message from a latching publisher
        self.last = {}  # topic -> (last message, its stamp once asked for)
        self.subs = [
            rospy.Subscriber(
                t, rospy.AnyMsg, self.on_message, callback_args=rospy.resolve_name(t), queue_size=None, tcp_nodelay=True
            )
            for t in topics
        ]

    def on_message(self, msg, topic):
        with self.lock:
            if msg._connection_header.get("latching") == "1":
                self.latched[topic] = msg
            self.last[topic] = (msg, None)
            self._write(topic, msg)

    def open(self, name):
        """Starts <directory>/<name>.bag (the folder is created); OSError / ROSBagException when it cannot."""
        os.makedirs(self.directory, exist_ok=True)
        with self.lock:
            self.path = os.path.join(self.directory, name + ".bag.active")
            self.bag = rosbag.Bag(self.path, "w")
            self.name = name
            self.error = None
            for topic, msg in sorted(self.latched.items()):
                self._write(topic, msg)

    def write(self, topic, msg):
        """A message of the caller's own (the trial result) into the open bag."""
        with self.lock:
            self._write(rospy.resolve_name(topic), msg)

    def close(self, name):
        """Closes the open bag as <directory>/<name>.bag; returns its path, None if none was open."""
        with self.lock:
            if self.bag is None:
                return None
            for topic, msg in self.early:  # sim time never became valid
                self._write_at(rospy.Time(0, 1), topic, msg)
            self.early = []
            bag, self.bag, self.name = self.bag, None, None
            bag.close()
            path = os.path.join(self.directory, name + ".bag")
            os.replace(self.path, path)
            return path

    def _write(self, topic, msg):
        if self.bag is None or self.error is not None:
            return
        now = rospy.Time.now()
        if now.is_zero():
            self.early.append((topic, msg))
            return
        early, self.early = self.early, []
        for item in early + [(topic, msg)]:
            self._write_at(now, *item)

    def _write_at(self, now, topic, msg):
        header = getattr(msg, "_connection_header", None)
        header = dict(header, topic=topic) if header else None
        try:
            if isinstance(msg, rospy.AnyMsg):
                self.bag.write(
                    topic, (header["type"], msg._buff, header["md5sum"], None), now, raw=True, connection_header=header
                )
            else:
                self.bag.write(topic, msg, now, connection_header=header)
        except (OSError, ValueError, rosbag.ROSBagException) as e:
            self.error = "writing %s to %s: %s" % (topic, self.path, e)

    def behind(self, previous, tick):
        """Topics whose last message is stamped `previous` (a tick before `tick`): per-tick topics whose
        message of `tick` has not arrived yet (event topics aside)."""
        out = []
        with self.lock:
            for topic, (msg, stamp) in self.last.items():
                if topic in self.events:
                    continue
                if stamp is None:
                    stamp = _stamp(msg)
                    self.last[topic] = (msg, stamp)
                if stamp is not None and previous - 1e-6 <= stamp < tick - 1e-6:
                    out.append(topic)
        return out

    def unconnected(self):
        """Recorded topics whose publishers (as the master lists them) are not all connected yet."""
        publishers = dict(rosgraph.Master(rospy.get_name()).getSystemState()[0])
        return [
            s.resolved_name for s in self.subs if s.get_num_connections() < len(publishers.get(s.resolved_name, []))
        ]


def _stamp(msg):
    """Sim time [s] of a message: its header's stamp, a tf message's first transform's; None without."""
    if isinstance(msg, rospy.AnyMsg):
        msg = genpy.message.get_message_class(msg._connection_header["type"])().deserialize(msg._buff)
    if hasattr(msg, "header"):
        return msg.header.stamp.to_sec()
    transforms = getattr(msg, "transforms", None)
    return transforms[0].header.stamp.to_sec() if transforms else None

"""The rostests' shared harness (test-only code; the test nodes of test/rostest/ put test/support/ on sys.path).

What every test node did its own way, once:

- wait_until(predicate, timeout, what): an event wait. It returns as soon as predicate() holds and fails
  (AssertionError) naming what it waited for when the deadline passes first. A deadline is a failure bound,
  not a duration: it is generous (tens of seconds of wall time), so a loaded machine only makes a test slower.
- Events: the threading.Condition of a test's recorded messages; its callbacks store under it and notify,
  its waits wake at once.
- Rosout: every node's log lines, from /rosout itself (rostest starts no rosout node, so /rosout_agg is
  silent unless a test starts one); waits for a line of a node matching a text, a level, a predicate.
- wait_connected: publishers and subscribers connected (to n peers), /rosout to given nodes.
- absence(s), apart(s): the two waits on time left, named so they can be found: a window in which something
  must not happen (nothing to await; under load it can only miss a late wrong message, never fail a right
  run), and a gap between two messages on different topics that the receiver must get in that order (rospy
  keeps one connection's order, not two's) where the receiver says nothing to await.
- node_pid, node_alive (a node's pid over its XML-RPC API), record (a row of make reliability),
  processes (command lines of running processes), nodes_up (roslaunch-started nodes past their start),
  scratch_dir (this run's scratch directory).
"""

import json
import os
import subprocess
import threading
import time
import xmlrpc.client

import rosgraph
import rospy
from rosgraph_msgs.msg import Log

POLL = 0.05  # s wall: a wait re-checks its predicate at least this often (inputs nothing notifies)
TIMEOUT = 30.0  # s wall: the default failure bound of a wait
LEVELS = {Log.DEBUG: "DEBUG", Log.INFO: "INFO", Log.WARN: "WARN", Log.ERROR: "ERROR", Log.FATAL: "FATAL"}


def _text(what):
    return what() if callable(what) else what


def wait_until(
    predicate, timeout=TIMEOUT, what="a condition", cond=None, poll=POLL, repeat=None, every=0.25, quiet=False
):
    """Waits until predicate() is truthy and returns its value; AssertionError "timed out after <timeout> s
    waiting for <what>" when timeout s of wall time pass first (what: a text, or a callable giving one when
    the wait fails, e.g. with what was seen instead).

    cond: the condition the callbacks feeding the predicate notify: the wait wakes at once, and the predicate
    runs holding it. The predicate is re-checked every poll s as well (sim time, processes, files: inputs
    nothing notifies). repeat(): called every `every` s while waiting, outside the lock (to provoke the
    awaited event again, e.g. one more tick). quiet: None instead of the AssertionError (the caller's own
    assertions say what is wrong)."""
    start = time.monotonic()
    deadline = start + timeout
    next_repeat = start + every
    while True:
        if cond is not None:
            with cond:
                value = predicate()
                if not value:
                    cond.wait(max(0.0, min(poll, deadline - time.monotonic())))
                    value = predicate()
        else:
            value = predicate()
        if value:
            return value
        now = time.monotonic()
        if now >= deadline:
            if quiet:
                return None
            raise AssertionError("timed out after %.0f s waiting for %s" % (timeout, _text(what)))
        if rospy.core.is_shutdown():
            raise AssertionError("ROS shut down while waiting for %s" % _text(what))
        if repeat is not None and now >= next_repeat:
            repeat()
            next_repeat = time.monotonic() + every
        elif cond is None:
            time.sleep(max(0.0, min(poll, deadline - now)))


def absence(seconds=0.5):
    """A window in which something must not happen (a second answer, a rebuilt map): nothing to await, so it is
    waited out. Used after the event that would have caused it, where there is one."""
    time.sleep(seconds)


def apart(seconds=0.1):
    """A gap between two messages on different topics that the receiver must get in that order, when it says
    nothing on receiving the first (rospy keeps the order of one connection, not of two)."""
    time.sleep(seconds)


def wait_sim_time(t, timeout=TIMEOUT, what=None):
    """Waits until sim time (rospy.get_time()) reaches t; fails after timeout s of wall time."""
    wait_until(
        lambda: rospy.get_time() >= t, timeout, what or (lambda: "sim time %.3f (it is %.3f)" % (t, rospy.get_time()))
    )


class Events(threading.Condition):
    """The condition of a test's recorded messages: callbacks store under it and notify_all; wait_until
    waits on it."""

    def wait_until(self, predicate, timeout=TIMEOUT, what="a condition", **kw):
        return wait_until(predicate, timeout, what, cond=self, **kw)

    def notifying(self, callback):
        """callback(*args) run holding the condition, then notify_all: a subscriber callback."""

        def wrapped(*args):
            with self:
                callback(*args)
                self.notify_all()

        return wrapped

    def recorder(self, store, convert=None):
        """A subscriber callback appending convert(msg) (msg itself without convert) to the list store."""
        return self.notifying(lambda msg: store.append(msg if convert is None else convert(msg)))


def connected_peers(endpoint):
    """The caller ids of the nodes a rospy Subscriber receives from (its connections' publishers)."""
    return {c.callerid_pub for c in list(endpoint.impl.connections)}


def wait_connected(endpoints, timeout=60.0, what=None):
    """Waits until each publisher or subscriber has its connections: an endpoint alone needs one, a pair
    (endpoint, n) at least n (e.g. every node of a test's graph subscribed to a topic it publishes)."""
    pairs = [e if isinstance(e, tuple) else (e, 1) for e in endpoints]

    def missing():
        return [
            "%s %d of %d" % (e.resolved_name, e.get_num_connections(), n)
            for e, n in pairs
            if e.get_num_connections() < n
        ]

    wait_until(
        lambda: not missing(),
        timeout,
        lambda: "%sconnections (still missing: %s)" % (what + ": " if what else "", ", ".join(missing())),
    )


class Rosout:
    """The log lines (rosgraph_msgs/Log) of every node, subscribed on /rosout itself.

    lines: the list of lines received (a test may alias it, clear it between cases, slice it from a mark());
    the filters of matching(), find() and wait(): text (a substring of the message), node (the caller id),
    level (exactly), min_level (at least), match (a predicate of the Log), since (an index into lines)."""

    def __init__(self, events=None, queue_size=1000):
        self.events = events if events is not None else Events()
        self.lines = []
        self.sub = rospy.Subscriber("/rosout", Log, self.events.recorder(self.lines), queue_size=queue_size)

    def mark(self):
        """The index of the next line: the `since` of lines logged from now on."""
        with self.events:
            return len(self.lines)

    def clear(self):
        with self.events:
            del self.lines[:]

    def matching(self, text=None, node=None, level=None, min_level=None, match=None, since=0):
        with self.events:
            lines = self.lines[since:]
        return [
            m
            for m in lines
            if (text is None or text in m.msg)
            and (node is None or m.name == node)
            and (level is None or m.level == level)
            and (min_level is None or m.level >= min_level)
            and (match is None or match(m))
        ]

    def find(self, *args, **kw):
        """The first matching line, or None."""
        found = self.matching(*args, **kw)
        return found[0] if found else None

    def wait(
        self,
        text=None,
        node=None,
        level=None,
        min_level=None,
        match=None,
        since=0,
        timeout=TIMEOUT,
        repeat=None,
        every=0.25,
        quiet=False,
    ):
        """The first matching line, once it came; AssertionError naming it (and the last lines seen) if it
        does not within timeout s wall (quiet: None). repeat, every: as wait_until's."""

        def wanted():
            parts = ["a /rosout line"]
            if node is not None:
                parts.append("from %s" % node)
            if level is not None or min_level is not None:
                parts.append(
                    "of level %s%s"
                    % (
                        "" if level is not None else ">= ",
                        LEVELS.get(
                            level if level is not None else min_level, level if level is not None else min_level
                        ),
                    )
                )
            if text is not None:
                parts.append("containing %r" % text)
            if match is not None:
                parts.append("matching %s" % getattr(match, "__name__", "a predicate"))
            with self.events:
                seen = [(m.name, LEVELS.get(m.level, m.level), m.msg[:80]) for m in self.lines[since:]][-12:]
            return "%s; the last lines: %s" % (" ".join(parts), seen)

        return self.events.wait_until(
            lambda: self.find(text, node, level, min_level, match, since),
            timeout,
            wanted,
            repeat=repeat,
            every=every,
            quiet=quiet,
        )

    def wait_connected(self, nodes, timeout=60.0):
        """Waits until /rosout is received from each of nodes (caller ids): their lines from then on are seen."""
        nodes = set(nodes)
        wait_until(
            lambda: nodes <= connected_peers(self.sub),
            timeout,
            lambda: "/rosout from %s" % sorted(nodes - connected_peers(self.sub)),
        )


def node_pid(name):
    """The pid of a running node, from its XML-RPC API (as rosnode info does)."""
    uri = rosgraph.Master(rospy.get_name()).lookupNode(name)
    code, message, pid = xmlrpc.client.ServerProxy(uri).getPid(rospy.get_name())
    if code != 1:
        raise RuntimeError("%s getPid: %s" % (name, message))
    return pid


def node_alive(name):
    """Whether a node of that name is registered and answers (a dead one's URI refuses the connection)."""
    try:
        node_pid(name)
        return True
    except Exception:  # not registered yet, or still the dead one's URI (connection refused)
        return False


def record(row, echo=False):
    """One JSON line into $HYBRID_SA_FAULTS_OUT (make reliability turns them into docs/reliability.md), when
    set; echo: printed as well."""
    if echo:
        print(json.dumps(row), flush=True)
    path = os.environ.get("HYBRID_SA_FAULTS_OUT")
    if path:
        with open(path, "a") as f:
            f.write(json.dumps(row) + "\n")


def processes(word, exclude=()):
    """Command lines of the running processes that contain word (and none of exclude)."""
    lines = subprocess.run(["ps", "-eo", "args"], capture_output=True, text=True).stdout.splitlines()
    return [ln for ln in lines if word in ln and "ps -eo" not in ln and not any(x in ln for x in exclude)]


def launched_nodes(word):
    """(name, log file) of the running nodes roslaunch started (__name:=, __log:= in their command line) whose
    command line contains word."""
    nodes = []
    for line in processes(word):
        args = dict(a.split(":=", 1) for a in line.split() if a.startswith(("__name:=", "__log:=")))
        if "__name" in args and "__log" in args:
            nodes.append((args["__name"], args["__log"]))
    return nodes


def nodes_up(word, at_least=1):
    """Whether at least at_least rospy nodes (launched_nodes(word), rosout left out) run and each has created
    its log file: rospy.init_node does so after installing its signal handlers, so a node is then past the
    start in which it would sit out a SIGINT."""
    nodes = [log for name, log in launched_nodes(word) if name != "rosout"]
    return len(nodes) >= at_least and all(os.path.exists(log) for log in nodes)


def scratch_dir():
    """This run's scratch directory (run_rostests.sh sets a fresh one per run), else /tmp."""
    return os.environ.get("HYBRID_SA_TEST_TMP", "/tmp")

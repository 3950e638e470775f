#!/usr/bin/env python3
"""Keyboard teleop driven through a pseudo-terminal, as a user (or tmux send-keys) would: keys give
the bound user/cmd_vel tick by tick, the pick key a user/pick, the stop key zero, the quit key ends
the node and restores the terminal; with ~simulator the gripper moves the way the keys say.
Without a terminal the teleop commands zero, its status NO_TTY."""

import os
import pty
import subprocess
import sys
import termios
import threading
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped, TwistStamped
from std_msgs.msg import Empty

from hybrid_sa.protocol.params import load_defaults
from hybrid_sa.protocol.status import KeyboardStatus
from hybrid_sa.ros.conversions import pose_to_position, twist_to_array

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)
from statuses import StatusRecorder  # noqa: E402

V = load_defaults("keyboard_teleop")["speed"]


class KeyboardTeleopTest(unittest.TestCase):
    def setUp(self):
        self.lock = harness.Events()  # the recorded messages' lock; waits wake on each of them
        self.cmds, self.poses, self.picks = [], [], []
        rospy.Subscriber("/user/cmd_vel", TwistStamped, self.add, callback_args=self.cmds, queue_size=500)
        rospy.Subscriber("/ur/gripper_pose", PoseStamped, self.add, callback_args=self.poses, queue_size=500)
        rospy.Subscriber("/user/pick", Empty, self.add, callback_args=self.picks)
        self.statuses = StatusRecorder(["/no_tty/status", "/keys/status"])
        self.procs = []

    def tearDown(self):
        for proc in self.procs:
            if proc.poll() is None:
                proc.terminate()
                proc.wait(10)

    def add(self, msg, store):
        with self.lock:
            store.append(msg)
            self.lock.notify_all()

    def start_teleop(self, name, stdin):
        proc = subprocess.Popen(
            ["rosrun", "hybrid_sa", "keyboard_teleop", "__name:=" + name],
            stdin=stdin,
            stdout=stdin if stdin != subprocess.DEVNULL else subprocess.DEVNULL,
            stderr=subprocess.STDOUT if stdin != subprocess.DEVNULL else subprocess.DEVNULL,
        )
        self.procs.append(proc)
        return proc

    def latest_command(self, publisher):
        with self.lock:
            mine = [m for m in self.cmds if m._connection_header["callerid"] == publisher]
        return (mine[-1].header.stamp.to_sec(), twist_to_array(mine[-1])) if mine else (None, None)

    def wait_command(self, publisher, expected, timeout=30.0):
        """Waits for the publisher's latest user/cmd_vel to be expected; the sim time then."""

        def matches():
            _, v = self.latest_command(publisher)
            return v is not None and np.allclose(v, expected, atol=1e-9)

        self.lock.wait_until(
            matches,
            timeout,
            lambda: "%s: user/cmd_vel %s (it is %s)" % (publisher, expected, self.latest_command(publisher)[1]),
        )
        return rospy.get_time()

    def position_at(self, t):
        with self.lock:
            rows = [(m.header.stamp.to_sec(), pose_to_position(m)) for m in self.poses]
        return min(rows, key=lambda r: abs(r[0] - t))[1]

    def test_keys_through_a_pseudo_terminal(self):
        master, slave = pty.openpty()
        before = termios.tcgetattr(slave)
        proc = self.start_teleop("keys", slave)
        screen = []
        threading.Thread(target=_drain, args=(master, screen), daemon=True).start()
        self.wait_command("/keys", (0, 0, 0), timeout=60.0)  # up and publishing zero
        # the help line: cbreak mode is set by now
        harness.wait_until(lambda: b"keyboard teleop" in b"".join(screen), 30.0, "the teleop's help line")
        self.assertIn(b"keyboard teleop", b"".join(screen))

        steps = [
            (b"w", (V, 0, 0)),
            (b"a", (V, V, 0)),
            (b"s", (0, V, 0)),
            (b" ", (0, 0, 0)),
            (b"\x1b[D", (0, V, 0)),
            (b"\x1b[C", (0, 0, 0)),
            (b"\x1b[C", (0, -V, 0)),
            (b"r", (0, -V, V)),
            (b"x", (0, 0, 0)),
            (b"f", (0, 0, -V)),
            (b" ", (0, 0, 0)),
        ]
        for key, expected in steps:
            os.write(master, key)
            self.wait_command("/keys", expected)
        with self.lock:
            stamps = [m.header.stamp for m in self.cmds if m._connection_header["callerid"] == "/keys"]
            ticks = {m.header.stamp for m in self.poses}
        # Only ticks this test saw: the teleop may have answered ticks before our subscription connected.
        seen = [s for s in stamps if s >= min(ticks)]
        unknown = sorted(s.to_sec() for s in set(seen) - ticks)
        self.assertEqual(
            unknown,
            [],
            "commands stamped with no tick the test saw (of %d ticks from %.4f)" % (len(ticks), min(ticks).to_sec()),
        )
        repeated = sorted({s.to_sec() for s in stamps if stamps.count(s) > 1})
        self.assertEqual(repeated, [], "several commands for one tick")

        if rospy.get_param("~simulator", False):
            # Back towards the robot, then to the left: away from the obstacle in front (sim1_central).
            for key, direction in ((b"s", (-1, 0, 0)), (b"a", (0, 1, 0))):
                os.write(master, key)
                start = self.wait_command("/keys", np.multiply(direction, V))
                rospy.sleep(1.0)  # the key held for 1 s of sim time (lockstep: 60 ticks, whatever the load)
                os.write(master, b" ")
                moved = self.position_at(self.wait_command("/keys", (0, 0, 0))) - self.position_at(start)
                self.assertGreater(
                    moved @ direction,
                    0.5 * V,
                    "key %r moved the gripper by %s from %s" % (key, moved, self.position_at(start)),
                )

        os.write(master, b"p")
        self.lock.wait_until(lambda: self.picks, 30.0, "a /user/pick")
        self.assertEqual(len(self.picks), 1)
        self.wait_command("/keys", (0, 0, 0))  # a pick does not move

        os.write(master, b"q")
        self.assertEqual(proc.wait(20), 0)
        self.assertEqual(termios.tcgetattr(slave)[3], before[3], "terminal left in cbreak mode")
        os.close(slave)

    def test_without_a_terminal_it_commands_zero(self):
        self.start_teleop("no_tty", subprocess.DEVNULL)
        self.wait_command("/no_tty", (0, 0, 0), timeout=60.0)
        self.statuses.wait_for("/no_tty/status", KeyboardStatus.NO_TTY, current=True)


def _drain(fd, screen):
    """Keeps reading the teleop's output so its writes never block on a full pseudo-terminal."""
    try:
        while True:
            data = os.read(fd, 1024)
            if not data:
                return
            screen.append(data)
    except OSError:
        return


if __name__ == "__main__":
    rospy.init_node("test_keyboard")
    rostest.rosrun("hybrid_sa", "test_keyboard", KeyboardTeleopTest)

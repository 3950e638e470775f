"""Keyboard teleop node: a terminal (stdin, or any pseudo-terminal) -> user/cmd_vel and user/pick.

Reads stdin in cbreak mode (keys without Enter, no echo, Ctrl-C still interrupts) on its own
thread; publishes user/cmd_vel once per tick (hybrid_sa.ros.input_tick) and user/pick (Empty) on the
pick key. Without a terminal on stdin it logs an error and commands zero.
"""

import os
import select
import sys
import termios
import threading
import time
import tty

import numpy as np
import rospy
from geometry_msgs.msg import TwistStamped
from std_msgs.msg import Empty

from hybrid_sa.inputs.keyboard_teleop import KeyboardCommand, decode_keys
from hybrid_sa.protocol.status import KeyboardStatus as KB
from hybrid_sa.protocol.status import Status
from hybrid_sa.protocol.validation import velocity_problem
from hybrid_sa.ros.conversions import array_to_twist
from hybrid_sa.ros.input_tick import InputTicker
from hybrid_sa.ros.log import warn_status
from hybrid_sa.ros.params import node_params
from hybrid_sa.ros.status import StatusPublisher
from hybrid_sa.ros.tick import tick_publisher

HELP = (
    "keyboard teleop: {+x} / {-x} along x, {+y} / {-y} along y, {+z} / {-z} up / down, "
    "{pick} pick, {stop} stop, {quit} quit"
)


class KeyboardTeleop:
    """Terminal keys -> KeyboardCommand; publishes its velocity per tick."""

    def __init__(self, stream=None):
        self.params = p = node_params("keyboard_teleop")
        self.command = KeyboardCommand(p.keys, p.speed, p.hold_time)
        self._lock = threading.Lock()
        self.status = Status(KB)  # settled per tick
        self.status_pub = StatusPublisher("keyboard_teleop", self.status)
        self.closed = False  # the terminal closed
        self.cmd_pub = tick_publisher("user/cmd_vel", TwistStamped)
        self.pick_pub = rospy.Publisher("user/pick", Empty, queue_size=10)
        self._fd = (stream or sys.stdin).fileno()
        self._tty = os.isatty(self._fd)
        self._shown = None
        if self._tty:
            self._saved = termios.tcgetattr(self._fd)
            tty.setcbreak(self._fd)
            rospy.on_shutdown(self._restore)
            self._print(HELP.format(**{k: "/".join(v) for k, v in p.keys.items()}) + "\n")
            threading.Thread(target=self._read_keys, daemon=True).start()
        self.ticker = InputTicker(self.on_tick, p.tick_rate)

    def _restore(self):
        termios.tcsetattr(self._fd, termios.TCSADRAIN, self._saved)

    def _print(self, text):
        sys.stdout.write(text)
        sys.stdout.flush()

    def _read_keys(self):
        while not rospy.is_shutdown():
            ready, _, _ = select.select([self._fd], [], [], 0.1)
            if not ready:
                continue
            data = os.read(self._fd, 64)
            if not data:  # the terminal closed: nobody can steer any more
                with self._lock:
                    self.command.stop()
                    self.closed = True
                rospy.logwarn("keyboard teleop: the terminal closed; commanding zero [%s]", KB.TERMINAL_CLOSED.name)
                return
            for key in decode_keys(data):
                self.on_key(key)

    def on_key(self, key):
        # Key times in wall seconds: hold_time is about a human's fingers, not sim time.
        with self._lock:
            action = self.command.press(key, time.monotonic())
        if action == "pick":
            self.pick_pub.publish(Empty())
            self._print("\npick\n")
        elif action == "quit":
            self._print("\n")
            rospy.signal_shutdown("quit key")

    def on_tick(self, stamp):
        if not self._tty:
            warn_status(
                self.status,
                KB.NO_TTY,
                "keyboard_no_tty",
                "keyboard teleop: stdin is not a terminal; "
                'commanding zero (run it in a terminal, or from roslaunch with output="screen")',
                period=10.0,
                error=True,
                how="outcome",
            )
            v = np.zeros(3)
        else:
            with self._lock:
                v = self.command.velocity(time.monotonic())
                if self.closed:
                    self.status.outcome(KB.TERMINAL_CLOSED, "keyboard teleop: the terminal closed")
        problem = velocity_problem(v, self.params.max_speed)
        if problem:
            warn_status(
                self.status,
                KB.BAD_VELOCITY,
                "keyboard_bad_velocity",
                "keyboard teleop: %s (check speed); commanding zero",
                problem,
                how="outcome",
            )
            v = np.zeros(3)
        self.cmd_pub.publish(array_to_twist(v, stamp))
        self.status.settle(stamp)
        shown = tuple(np.round(v, 3))
        if self._tty and shown != self._shown:
            self._shown = shown
            self._print("\rv_in = (%+.2f, %+.2f, %+.2f) m/s   " % shown)

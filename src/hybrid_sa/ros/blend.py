"""Hybrid blend node (thesis 2.4, Fig. 2.3): v_out = w_sc·v_sc + w_ca·v_ca per tick (eq. 2.29-2.32).

Mixes sc/cmd_vel and ca/cmd_vel by the CA's intervention angle against user/cmd_vel (v_in) and
publishes blend/cmd_vel, then blend/weights (the SC's w_sc, eq. 2.33), both stamped with the tick.
A dead SC or CA must stop the robot, not hand it to the other one: a watchdog on ur/gripper_pose
(hybrid_sa.protocol.tick_protocol.BlendWatchdog) answers a tick whose inputs are late with zero, as does an
invalid input. Protocol and timeouts: docs/architecture.md.
"""

import functools
import math
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, TwistStamped

from hybrid_sa.control.blend import blend, ca_weight, intervention_angle
from hybrid_sa.msg import BlendWeights
from hybrid_sa.protocol.status import BlendStatus as BS
from hybrid_sa.protocol.status import Status
from hybrid_sa.protocol.tick_protocol import BlendWatchdog
from hybrid_sa.protocol.validation import frame_problem, velocity_problem
from hybrid_sa.ros.conversions import array_to_twist, twist_to_array
from hybrid_sa.ros.log import ZeroedCommands
from hybrid_sa.ros.params import check_timeout_order, node_params
from hybrid_sa.ros.status import StatusPublisher
from hybrid_sa.ros.tick import TickInputs, lockstep_enabled, quiet_at_shutdown, tick_publisher, tick_subscriber

INPUTS = ("sc/cmd_vel", "ca/cmd_vel", "user/cmd_vel")
USER = INPUTS[2]


class BlendStage:
    """The blend's logic without its transport: the watchdog's bookkeeping (inputs, pose ticks, zeros) and
    one tick's output; called by the node and by the in-process engine (hybrid_sa.ros.inproc) alike.
    Each output is (blend/cmd_vel TwistStamped, blend/weights BlendWeights). The caller serialises calls.
    `status` (BlendStatus) settles per output."""

    def __init__(self, params, lockstep):
        self.params = p = params
        self.input_frames = set(p.input_frames)
        self.watchdog = BlendWatchdog(INPUTS, USER, lockstep, p.timeout, p.dead_grace, p.user_timeout)
        self.status = Status(BS)
        self.zeroed = ZeroedCommands("blend", self.status)

    def on_input(self, topic, stamp):
        if self.watchdog.on_input(topic, stamp):
            rospy.loginfo("blend: %s is arriving again", topic)

    def expired(self):
        """The outputs of the ticks the watchdog answers with zero now."""
        out = []
        for zero in self.watchdog.expire():
            out.append(self.zero_output(zero.stamp))
            self.log_zero(zero)
            self.status.settle(zero.stamp)
        return out

    def log_zero(self, zero):
        names = ", ".join(zero.missing) or "synchronised inputs"
        if zero.cause == "paused":  # a paused user, not a dead SC or CA
            self.zeroed.zero(
                BS.USER_PAUSED,
                "no " + names,
                "tick %.3f, none within %.2f s: user paused?",
                zero.stamp.to_sec(),
                self.params.user_timeout,
            )
        elif zero.cause == "dead":  # caused by the inputs, so a second dead node is not silenced by the first
            self.zeroed.zero(BS.INPUT_DEAD, names + " not arriving", "every tick until it is back", error=True)
        else:
            self.zeroed.zero(
                BS.INPUT_LATE,
                "no " + names + " in time",
                "tick %.3f, none within %.2f s: node dead?",
                zero.stamp.to_sec(),
                self.params.timeout,
                error=True,
            )

    def tick(self, stamp, sc, ca, user):
        """The output of tick `stamp`, or None when the watchdog has answered it already."""
        if not self.watchdog.answer(stamp):
            return None
        mixed = self.mix(sc, ca, user)
        self.status.settle(stamp)
        return self.zero_output(stamp) if mixed is None else self.output(stamp, *mixed)

    def mix(self, sc, ca, user):
        """(v_out, w_sc, w_ca, alpha) of eq. 2.29-2.32, or None when an input is missing or invalid."""
        if ca is None:
            self.zeroed.zero(
                BS.NO_CA_COMMAND,
                "no fresh ca/cmd_vel",
                "none within %.2f s of the tick: CA dead?",
                self.params.timeout,
                error=True,
            )
            return None
        v = {}
        for topic, msg in zip(INPUTS, (sc, ca, user)):
            v[topic] = twist_to_array(msg) if msg is not None else np.zeros(3)
            if msg is not None and frame_problem(msg.header.frame_id, self.input_frames):
                self.zeroed.zero(
                    BS.INPUT_FRAME_REJECTED,
                    "rejected the frame of " + topic,
                    "%s",
                    frame_problem(msg.header.frame_id, self.input_frames),
                )
                return None
            problem = velocity_problem(v[topic], self.params.max_speed)
            if problem:
                self.zeroed.zero(BS.INPUT_REJECTED, "rejected " + topic, "%s", problem)
                return None
        p = self.params
        alpha = intervention_angle(v["user/cmd_vel"], v["ca/cmd_vel"], p.stop_angle)
        w_ca = ca_weight(alpha, p.k, p.alpha_thresh, p.h)
        return blend(v["sc/cmd_vel"], v["ca/cmd_vel"], w_ca), 1.0 - w_ca, w_ca, alpha

    def zero_output(self, stamp):
        """Zero, with the CA's full intervention as weights (w_sc = 0 also freezes the SC's belief, eq. 2.33)."""
        return self.output(stamp, np.zeros(3), 0.0, 1.0, math.pi)

    def output(self, stamp, v_out, w_sc, w_ca, alpha):
        weights = BlendWeights(w_sc=w_sc, w_ca=w_ca, alpha=alpha)
        weights.header.stamp = stamp
        weights.header.frame_id = self.params.frame_id
        return array_to_twist(v_out, stamp, self.params.frame_id), weights


class BlendNode:
    """Mixes v_sc and v_ca by the CA's intervention angle; zero when an input is dead or invalid: BlendStage and its topics."""

    def __init__(self):
        p = node_params("blend")
        check_timeout_order("blend", p, ("sc",))
        lockstep = lockstep_enabled()
        self.stage = BlendStage(p, lockstep)
        self.status = StatusPublisher("blend", self.stage.status)
        self.lock = threading.Lock()  # serialises the stage's calls and the publishing of a tick
        self.cmd_pub = tick_publisher("blend/cmd_vel", TwistStamped)
        self.weights_pub = tick_publisher("blend/weights", BlendWeights)
        for topic in INPUTS:
            tick_subscriber(topic, TwistStamped, functools.partial(self.on_input, topic), queue_size=30)
        tick_subscriber("ur/gripper_pose", PoseStamped, self.on_pose_tick, queue_size=30)
        self.inputs = TickInputs(
            [(topic, TwistStamped) for topic in INPUTS], self.on_tick, p.timeout, lockstep=lockstep
        )
        threading.Thread(target=self.watch, name="blend_watchdog", daemon=True).start()

    def on_input(self, topic, msg):
        with self.lock:
            self.stage.on_input(topic, msg.header.stamp)

    def on_pose_tick(self, msg):
        with self.lock:
            self.stage.watchdog.on_pose_tick(msg.header.stamp)

    def watch(self):
        """Publishes the watchdog's zeros; wakes when the next one can fall due, not at a fixed rate."""
        while not rospy.is_shutdown():
            with self.lock:
                wake_in = self.stage.watchdog.wake_in()
            time.sleep(wake_in)
            with self.lock, quiet_at_shutdown():
                for output in self.stage.expired():
                    self.publish(*output)

    def on_tick(self, stamp, sc, ca, user):
        with self.lock:
            output = self.stage.tick(stamp, sc, ca, user)
            if output is not None:
                self.publish(*output)

    def publish(self, cmd, weights):
        """The tick's output, the command first: it ends the tick's latency (called with the lock held)."""
        self.cmd_pub.publish(cmd)
        self.weights_pub.publish(weights)

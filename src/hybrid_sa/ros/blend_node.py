"""Hybrid blend node (thesis 2.4, Fig. 2.3): v_out = w_sc·v_sc + w_ca·v_ca per tick (eq. 2.29-2.32).

Subscribes (relative names) sc/cmd_vel, ca/cmd_vel and user/cmd_vel (v_in, for the angle) through
TickInputs, and ur/gripper_pose as the tick for its watchdog. Publishes blend/cmd_vel and
blend/weights (w_sc, w_ca, alpha), both stamped with the tick; SC reads w_sc (eq. 2.33).

Fail-safe. A dead SC or CA must stop the robot, not hand it to the other one. In lockstep the
synchroniser never fires without all three inputs, so a watchdog keyed on the pose ticks publishes a
zero command for any tick whose inputs have not all come within `timeout` (wall seconds: sim time
stands still while the simulator waits for this very command) of its v_in. An input that missed a
tick counts as dead until its next message: while it is dead, a tick waits only `dead_grace` after
its v_in before its zero, so the simulator keeps stepping (the robot stopped) instead of stalling
`timeout` per tick. In free-run the tick is sc/cmd_vel; a missing or stale ca/cmd_vel gives zero, a
missing user/cmd_vel is a zero v_in. Invalid inputs (NaN/inf, too fast) give zero that tick. Every
zero tick publishes the weights w_sc = 0, w_ca = 1, alpha = π: the CA's full intervention, which also
freezes SC's belief (eq. 2.33). A command that arrives for a tick already answered with zero is
dropped: one output per tick.

Determinism (DESIGN "Time"): a zero by the watchdog depends on wall time, so it must not hit a tick
whose inputs are merely late. Hence, in lockstep: a tick whose v_in has not come (the user paused,
as the trial supervisor's hold between two trials does; SC and CA cannot answer without it) waits
`user_timeout` from the pose tick, marks nothing dead, and once v_in comes SC and CA get the full
`timeout` (or `dead_grace` when dead) from then on; a newer pose tick ends every older pending tick
without an answer (the simulator has moved on: it timed out, or it was reset during the wait). A
tick's command is published before its weights (the command ends the tick's latency); the weights
follow within microseconds, long before the simulator's physics step yields the next tick, for
which SC waits for them.
"""
import collections
import functools
import math
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, TwistStamped

from hybrid_sa.blend import blend, ca_weight, intervention_angle
from hybrid_sa.msg import BlendWeights
from hybrid_sa.ros.conversions import array_to_twist, twist_to_array
from hybrid_sa.ros.log import ZeroedCommands
from hybrid_sa.ros.params import check_timeout_order, node_params
from hybrid_sa.ros.tick import lockstep_enabled, quiet_at_shutdown, tick_publisher, tick_subscriber, TickInputs
from hybrid_sa.validation import frame_problem, velocity_problem

INPUTS = ("sc/cmd_vel", "ca/cmd_vel", "user/cmd_vel")
USER = INPUTS[2]
ANSWERED_KEPT = 600     # ticks remembered as answered (10 s at 60 Hz)


class BlendNode:
    """Mixes v_sc and v_ca by the CA's intervention angle; zero when an input is dead or invalid."""

    def __init__(self):
        self.params = node_params("blend")
        self.input_frames = set(self.params["input_frames"])
        check_timeout_order("blend", self.params, {"sc": rospy.resolve_name("sc")})
        self.lockstep = lockstep = lockstep_enabled()
        self.required = INPUTS if lockstep else INPUTS[:2]
        self.lock = threading.Lock()
        self.pending = collections.OrderedDict()    # tick stamp -> PendingTick
        self.answered = collections.OrderedDict()   # tick stamps already published
        self.newest = {topic: None for topic in INPUTS}   # newest stamp received per input
        self.dead = set()
        self.last_tick = None
        self.cmd_pub = tick_publisher("blend/cmd_vel", TwistStamped)
        self.weights_pub = tick_publisher("blend/weights", BlendWeights)
        for topic in INPUTS:
            tick_subscriber(topic, TwistStamped, functools.partial(self.on_input, topic), queue_size=30)
        tick_subscriber("ur/gripper_pose", PoseStamped, self.on_pose_tick, queue_size=30)
        self.zeroed = ZeroedCommands("blend")
        self.inputs = TickInputs([(topic, TwistStamped) for topic in INPUTS], self.on_tick, self.params["timeout"],
                                 lockstep=lockstep)
        threading.Thread(target=self.watch, name="blend_watchdog", daemon=True).start()

    def on_input(self, topic, msg):
        with self.lock:
            stamp = msg.header.stamp
            if self.newest[topic] is None or stamp > self.newest[topic]:
                self.newest[topic] = stamp
            if topic == USER and stamp in self.pending and self.pending[stamp].user_wall is None:
                self.pending[stamp].user_wall = time.monotonic()
            if topic in self.dead:
                self.dead.discard(topic)
                rospy.loginfo("blend: %s is arriving again", topic)

    def missing(self, stamp, topics):
        return [t for t in topics if self.newest[t] is None or self.newest[t] < stamp]

    def on_pose_tick(self, msg):
        stamp = msg.header.stamp
        with self.lock:
            if self.last_tick is not None and stamp < self.last_tick:   # sim time restarted
                self.pending.clear()
                self.answered.clear()
            elif self.lockstep:   # the simulator has left every older tick: no answer is due any more
                for old in [s for s in self.pending if s < stamp]:
                    del self.pending[old]
                    self.mark_answered(old)
            self.last_tick = stamp
            if stamp not in self.answered:
                grace = bool(self.missing(stamp, sorted(self.dead)))   # v_in is never counted dead
                user_wall = time.monotonic() if USER not in self.required or not self.missing(stamp, [USER]) else None
                self.pending[stamp] = PendingTick(time.monotonic(), user_wall, grace)

    def deadline(self, tick):
        """Wall time at which a pending tick gets its zero (see the module docstring)."""
        if tick.user_wall is None:
            return tick.pose_wall + self.params["user_timeout"]
        return tick.user_wall + self.params["dead_grace" if tick.grace else "timeout"]

    def watch(self):
        """Zeros the pending ticks whose deadline has passed; wakes at the earliest deadline, and at
        least every dead_grace (no tick can fall due sooner after it arrives), not at a fixed rate."""
        shortest = min(self.params[k] for k in ("dead_grace", "timeout", "user_timeout"))
        while not rospy.is_shutdown():
            with self.lock:
                due = min((self.deadline(tick) for tick in self.pending.values()), default=math.inf)
            time.sleep(max(0.0, min(due - time.monotonic(), shortest)))
            with self.lock, quiet_at_shutdown():
                now = time.monotonic()
                for stamp in [s for s, tick in self.pending.items() if self.deadline(tick) <= now]:
                    user_missing = self.pending.pop(stamp).user_wall is None
                    if stamp in self.answered:
                        continue
                    missing = self.missing(stamp, self.required)
                    self.publish_zero(stamp)
                    names = ", ".join(missing) or "synchronised inputs"
                    if user_missing:   # a paused user, not a dead SC or CA
                        self.zeroed.zero("no " + names, "tick %.3f, none within %.2f s: user paused?", stamp.to_sec(),
                                         self.params["user_timeout"])
                        continue
                    known = bool(missing) and self.dead.issuperset(missing)
                    self.dead.update(missing)
                    # caused by the inputs, so a second dead node is not silenced by the first
                    if known:
                        self.zeroed.zero(names + " not arriving", "every tick until it is back", error=True)
                    else:
                        self.zeroed.zero("no " + names + " in time", "tick %.3f, none within %.2f s: node dead?",
                                         stamp.to_sec(), self.params["timeout"], error=True)

    def on_tick(self, stamp, sc, ca, user):
        with self.lock:
            if stamp in self.answered:
                return   # already answered with zero by the watchdog
            self.pending.pop(stamp, None)
            mixed = self.mix(sc, ca, user)
            if mixed is None:
                self.publish_zero(stamp)
            else:
                self.publish(stamp, *mixed)

    def mix(self, sc, ca, user):
        """(v_out, w_sc, w_ca, alpha) of eq. 2.29-2.32, or None when an input is missing or invalid."""
        if ca is None:
            self.zeroed.zero("no fresh ca/cmd_vel", "none within %.2f s of the tick: CA dead?", self.params["timeout"],
                             error=True)
            return None
        v = {}
        for topic, msg in zip(INPUTS, (sc, ca, user)):
            v[topic] = twist_to_array(msg) if msg is not None else np.zeros(3)
            if msg is not None and frame_problem(msg.header.frame_id, self.input_frames):
                self.zeroed.zero("rejected the frame of " + topic, "%s", frame_problem(msg.header.frame_id,
                                                                                       self.input_frames))
                return None
            problem = velocity_problem(v[topic], self.params["max_speed"])
            if problem:
                self.zeroed.zero("rejected " + topic, "%s", problem)
                return None
        p = self.params
        alpha = intervention_angle(v["user/cmd_vel"], v["ca/cmd_vel"], p["stop_angle"])
        w_ca = ca_weight(alpha, p["k"], p["alpha_thresh"], p["h"])
        return blend(v["sc/cmd_vel"], v["ca/cmd_vel"], w_ca), 1.0 - w_ca, w_ca, alpha

    def publish_zero(self, stamp):
        self.publish(stamp, np.zeros(3), 0.0, 1.0, math.pi)

    def mark_answered(self, stamp):
        self.answered[stamp] = True
        while len(self.answered) > ANSWERED_KEPT:
            self.answered.popitem(last=False)

    def publish(self, stamp, v_out, w_sc, w_ca, alpha):
        """One output per tick, the command first (called with the lock held)."""
        self.mark_answered(stamp)
        self.cmd_pub.publish(array_to_twist(v_out, stamp, self.params["frame_id"]))
        weights = BlendWeights(w_sc=w_sc, w_ca=w_ca, alpha=alpha)
        weights.header.stamp = stamp
        weights.header.frame_id = self.params["frame_id"]
        self.weights_pub.publish(weights)


class PendingTick:
    """A pose tick awaiting its inputs: wall times of the tick and of its v_in, whether a dead input is due."""
    __slots__ = ("pose_wall", "user_wall", "grace")

    def __init__(self, pose_wall, user_wall, grace):
        self.pose_wall, self.user_wall, self.grace = pose_wall, user_wall, grace

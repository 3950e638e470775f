"""Shared control node (thesis 2.1-2.2): predicts the user's goal from v_in and assists the motion to it.

Per control tick (ur/gripper_pose with user/cmd_vel) it publishes v_sc on sc/cmd_vel and the belief
on sc/belief, stamped with the tick, and once per trial a pick on sc/pick (eq. 2.24 or user/pick),
before that tick's v_sc. The belief update of tick t uses the w_sc blend published for tick t-1
(eq. 2.33, hybrid_sa.protocol.tick_protocol.PreviousTickWeights); on usable goals the latched uniform belief
tells the simulator this node is ready. A rejected input gives v_sc = 0 that tick, without a belief
update. Goals are taken only from the nodes of goal_publishers (hybrid_sa.ros.senders). Protocol and
timeouts: docs/architecture.md.
"""

import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, TwistStamped
from std_msgs.msg import Empty
from std_srvs.srv import Trigger, TriggerResponse

from hybrid_sa.control.assistance import SharedControl, select_profile
from hybrid_sa.control.prediction import goal_problems
from hybrid_sa.msg import BlendWeights, GoalArray, GoalBelief, PickRequest
from hybrid_sa.protocol.status import SCStatus as SC
from hybrid_sa.protocol.status import Status
from hybrid_sa.protocol.tick_protocol import PreviousTickWeights, feedback_weight
from hybrid_sa.protocol.validation import frame_problem, velocity_problem
from hybrid_sa.ros.conversions import array_to_twist, pose_to_position, quaternion_to_array, twist_to_array
from hybrid_sa.ros.log import ZeroedCommands, warn_status
from hybrid_sa.ros.params import node_params
from hybrid_sa.ros.senders import AllowedSenders
from hybrid_sa.ros.status import StatusPublisher
from hybrid_sa.ros.tick import TickInputs, lockstep_enabled, quiet_at_shutdown, tick_publisher, tick_subscriber

WAIT_MODES = (True, False, "auto")


def pose_values(pose):
    """geometry_msgs Pose -> (7,) position and quaternion (x, y, z, w)."""
    return np.concatenate([pose_to_position(pose), quaternion_to_array(pose.orientation)])


class SharedControlStage:
    """The SC's logic without its transport: goals, resets, picks and one tick (tick()), called by the node
    and by the in-process engine (hybrid_sa.ros.inproc) alike. `stop` ends a wait for the weights. `status`
    (SCStatus) settles per tick, and is set by refused goals and picks."""

    def __init__(self, params, lockstep, stop=lambda: False):
        self.params = p = select_profile(params)
        SharedControl([[np.zeros(3)]], p)  # bad parameters fail here, at start-up, not at the first goals
        if p.wait_for_weights not in WAIT_MODES:
            raise ValueError("sc: wait_for_weights must be true, false or auto, not %r" % p.wait_for_weights)
        self.lockstep = lockstep
        self.frame_id = p.frame_id
        self.input_frames = set(p.input_frames)
        # The node's subscriber callbacks and service run on their own threads; a tick waiting for its
        # weights releases the lock (Condition.wait) so that the weights can be delivered.
        self.lock = threading.Condition()
        self.goals, self.shared = [], None  # shared: the SharedControl of the current goals
        self.weights = PreviousTickWeights(p.weights_wait, self.lock, stop)
        self.status = Status(SC)
        self.zeroed = ZeroedCommands("sc", self.status)
        self.reset_trial()

    def reset_trial(self):
        """Uniform belief, no held command, no pick, no previous tick, no weights (caller holds the lock or is __init__)."""
        if self.shared is not None:
            self.shared.reset()
        self.pick_requested = False
        self.weights.reset()

    def set_goals(self, msg):
        """New goals (sender already checked): the belief restarts; the uniform belief that announces them
        (stamp 0), or None when none is usable."""
        problem = frame_problem(msg.header.frame_id, self.input_frames)
        if problem:
            warn_status(self.status, SC.REFUSED_GOALS, "sc_goals_frame", "sc: rejected goals (%s)", problem, error=True)
            return None
        problems = goal_problems(
            [g.id for g in msg.goals],
            [pose_values(g.pose) for g in msg.goals],
            [np.reshape([pose_values(t) for t in g.targets], (-1, 7)) for g in msg.goals],
        )
        for problem in filter(None, problems):
            warn_status(
                self.status, SC.REFUSED_GOALS, "sc_goal " + problem, "sc: rejected goal: %s", problem, error=True
            )
        goals = [g for g, problem in zip(msg.goals, problems) if problem is None]
        targets = [[pose_to_position(t) for t in g.targets] for g in goals]
        shared = SharedControl(targets, self.params) if goals else None
        with self.lock:
            self.goals, self.shared = goals, shared
            self.reset_trial()
        if not goals:
            self.status.set(SC.REFUSED_GOALS, "sc: new goals message without usable goals")
            rospy.logwarn(
                "sc: new goals message without usable goals: v_sc = v_in until goals arrive [%s]", SC.REFUSED_GOALS.name
            )
            return None
        rospy.loginfo("sc: new goals %s: belief reset to uniform", [g.id for g in goals])
        ready = GoalBelief(ids=[g.id for g in goals], probabilities=[1.0 / len(goals)] * len(goals))
        ready.header.frame_id = self.frame_id  # stamp 0: the belief before any tick
        return ready

    def request_pick(self):
        """user/pick: sent with the next tick's position and stamp, when allowed."""
        with self.lock:
            if not self.params.user_pick_enabled:
                warn_status(
                    self.status,
                    SC.REFUSED_PICK,
                    "sc_pick_disabled",
                    "sc: user/pick ignored (user_pick_enabled is false)",
                )
            elif self.shared is None:
                warn_status(self.status, SC.REFUSED_PICK, "sc_pick_no_goals", "sc: user/pick ignored: no goals")
            elif self.shared.picked:
                warn_status(
                    self.status, SC.REFUSED_PICK, "sc_pick_twice", "sc: user/pick ignored: already picked in this trial"
                )
            else:
                self.pick_requested = True

    def reset(self):
        """A new trial (~reset): the goals' ids."""
        with self.lock:
            self.reset_trial()
            return [g.id for g in self.goals]

    def tick(self, stamp, pose_msg, cmd_msg, weights_expected):
        """(v_sc TwistStamped, belief GoalBelief, PickRequest or None) of tick `stamp`; the belief update
        uses the weights of the previous tick (eq. 2.33), waited for when expected."""
        with self.lock:
            weights, late = self.weights.for_tick(stamp, weights_expected)
            if late is not None:
                warn_status(
                    self.status,
                    SC.WEIGHTS_LATE,
                    "sc_weights_late",
                    "sc: no blend/weights for tick %.4f "
                    "within %.2f s at tick %.4f; using the latest (this trial is no longer reproducible)",
                    late.to_sec(),
                    self.params.weights_wait,
                    stamp.to_sec(),
                    how="note",
                )
            v_sc, pick = self.step(stamp, pose_msg, cmd_msg, weights)
            self.status.settle(stamp)
            self.weights.ticked(stamp)
            belief = GoalBelief(
                ids=[g.id for g in self.goals],
                probabilities=self.shared.predictor.probabilities.tolist() if self.shared else [],
            )
        belief.header.stamp = stamp
        belief.header.frame_id = self.frame_id
        return array_to_twist(v_sc, stamp, self.frame_id), belief, pick

    def step(self, stamp, pose_msg, cmd_msg, weights):
        """(v_sc, PickRequest or None) of one tick; updates the belief (caller holds the lock)."""
        zero = np.zeros(3)
        x = pose_to_position(pose_msg)
        problem = frame_problem(pose_msg.header.frame_id, self.input_frames) or (
            None if np.all(np.isfinite(x)) else "position %s" % x
        )
        if problem:
            self.zeroed.zero(SC.POSE_REJECTED, "rejected ur/gripper_pose", "%s", problem)
            return zero, None
        if cmd_msg is None:
            self.zeroed.zero(
                SC.NO_INPUT, "no fresh user/cmd_vel", "none within %.2f s of the tick", self.params.input_timeout
            )
            return zero, None
        u = twist_to_array(cmd_msg)
        problem = frame_problem(cmd_msg.header.frame_id, self.input_frames)
        if problem:  # a tool0 command relabelled base_link drove 10.6 cm into the prism (issue 13)
            self.zeroed.zero(SC.INPUT_FRAME_REJECTED, "rejected the frame of user/cmd_vel", "%s", problem)
            if self.shared is not None:
                self.shared.drop_command()
            return zero, None
        problem = velocity_problem(u, self.params.max_speed)
        if problem:
            self.zeroed.zero(SC.INPUT_REJECTED, "rejected user/cmd_vel", "%s", problem)
            if self.shared is not None:
                self.shared.drop_command()
            return zero, None
        if self.shared is None:
            warn_status(self.status, SC.NO_GOALS, "sc_no_goals", "sc: no goals; v_sc = v_in", how="note")
            return u, None
        v_sc = self.shared.step(x, u, self.w_sc(stamp, weights))
        return v_sc, self.pick_request(stamp, x)

    def w_sc(self, stamp, msg):
        """Eq. 2.33's weight from the tick's BlendWeights, 1 without a usable one."""
        if msg is None:
            return 1.0
        w_sc, rejected = feedback_weight(stamp, msg.header.stamp, msg.w_sc, self.params.weights_max_age)
        if rejected:
            warn_status(
                self.status,
                SC.REFUSED_WEIGHTS,
                "sc_bad_w_sc",
                "sc: rejected blend/weights w_sc = %r (not in [0, 1]); using 1",
                msg.w_sc,
                how="note",
            )
        return w_sc

    def pick_request(self, stamp, x):
        """PickRequest when SharedControl picks at this tick (eq. 2.24 or a pending user/pick), else None."""
        picked = self.shared.pick(x, requested=self.pick_requested)
        self.pick_requested = False
        if picked is None:
            return None
        g, k, reason = picked
        goal = self.goals[g]
        msg = PickRequest(goal_id=goal.id, target=goal.targets[k])
        msg.header.stamp = stamp
        msg.header.frame_id = self.frame_id
        rospy.loginfo("sc: pick %s (p = %.3f) by %s", goal.id, self.shared.predictor.probabilities[g], reason)
        return msg


class SharedControlNode:
    """The SC of Fig. 2.3 between user/cmd_vel and sc/cmd_vel: SharedControlStage and its topics."""

    def __init__(self):
        self.stage = stage = SharedControlStage(node_params("sc"), lockstep_enabled(), rospy.is_shutdown)
        p = self.params = stage.params
        self.lockstep = stage.lockstep
        self.senders = AllowedSenders("sc", p.goal_publishers, status=(stage.status, SC.REFUSED_SENDER))
        self.status = StatusPublisher("sc", stage.status)
        self.cmd_pub = tick_publisher("sc/cmd_vel", TwistStamped)
        self.belief_pub = tick_publisher("sc/belief", GoalBelief, latch=True)
        self.pick_pub = rospy.Publisher("sc/pick", PickRequest, queue_size=10)
        self.weights_sub = tick_subscriber("blend/weights", BlendWeights, self.on_weights, queue_size=10)
        rospy.Subscriber("goals", GoalArray, self.on_goals, queue_size=10)
        rospy.Subscriber("user/pick", Empty, lambda _msg: stage.request_pick(), queue_size=10)
        rospy.Service("~reset", Trigger, self.on_reset)
        self.inputs = TickInputs(
            [("ur/gripper_pose", PoseStamped), ("user/cmd_vel", TwistStamped)], self.on_tick, p.input_timeout
        )
        rospy.loginfo(
            "sc: profile %s (linear %.3g, delta %.3g, constant %.3g, m_far %.3g, m_close %.3g), "
            "threshold %s (p_thresh %.2f), user pick %s, wait for weights %s",
            p.profile,
            p.linear,
            p.delta,
            p.constant,
            p.m_far,
            p.m_close,
            "on" if p.threshold_enabled else "off",
            p.p_thresh,
            "on" if p.user_pick_enabled else "off",
            p.wait_for_weights if self.lockstep else "off (free-run)",
        )

    def on_goals(self, msg):
        if self.senders.refused("goals", msg):
            return
        ready = self.stage.set_goals(msg)
        if ready is None:
            return
        self.wait_for_blend()
        with quiet_at_shutdown():
            self.belief_pub.publish(ready)

    def wait_for_blend(self):
        """When weights are expected, block (wall clock, weights_connect_timeout) until blend/weights is connected."""
        mode = self.params.wait_for_weights
        if not self.lockstep or mode is False or (mode == "auto" and not self.weights_published()):
            return
        deadline = time.monotonic() + self.params.weights_connect_timeout
        while self.weights_sub.get_num_connections() == 0 and not rospy.is_shutdown() and time.monotonic() < deadline:
            time.sleep(0.02)
        if self.weights_sub.get_num_connections() == 0:
            rospy.logwarn(
                "sc: blend/weights not connected after %.0f s; announcing the goals anyway",
                self.params.weights_connect_timeout,
            )

    def weights_published(self):
        """Whether the master lists a publisher of blend/weights (auto mode, before it is connected)."""
        try:
            return any(topic == self.weights_sub.resolved_name for topic, _ in rospy.get_published_topics())
        except (rospy.ROSException, OSError) as e:
            rospy.logwarn("sc: could not ask the master for blend/weights publishers (%s)", e)
            return False

    def weights_expected(self):
        """Lockstep and wait_for_weights true, or auto with a connected blend/weights publisher."""
        mode = self.params.wait_for_weights
        return self.lockstep and (mode is True or (mode == "auto" and self.weights_sub.get_num_connections() > 0))

    def on_weights(self, msg):
        self.stage.weights.add(msg.header.stamp, msg)

    def on_reset(self, _req):
        ids = self.stage.reset()
        rospy.loginfo("sc: reset: belief uniform over %s", ids)
        return TriggerResponse(success=True, message="belief reset to uniform over %s" % ids)

    def on_tick(self, stamp, pose_msg, cmd_msg):
        v_sc, belief, pick = self.stage.tick(stamp, pose_msg, cmd_msg, self.weights_expected())
        if pick is not None:
            self.pick_pub.publish(pick)
        self.cmd_pub.publish(v_sc)
        self.belief_pub.publish(belief)

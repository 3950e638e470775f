"""Shared control node (thesis 2.1-2.2): predicts the user's goal from v_in and assists the motion to it.

One output per control tick (ur/gripper_pose), stamped with it: sc/cmd_vel (v_sc) and sc/belief;
sc/pick once per trial (eq. 2.24 when enabled, or an explicit user/pick). The belief update of tick
t is weighted by the w_sc that blend published for tick t-1 (eq. 2.33; 1 when there is none).

Bad input never stops the node: a rejected command or gripper pose gives v_sc = 0 for that tick
without a belief update (the robot stops rather than move on data in doubt, and in "always
attracted" the held command is dropped too); bad goals are rejected one by one, naming them.
"""
import threading

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, TwistStamped
from std_msgs.msg import Empty
from std_srvs.srv import Trigger, TriggerResponse

from hybrid_sa.assistance import SharedControl, select_profile
from hybrid_sa.msg import BlendWeights, GoalArray, GoalBelief, PickRequest
from hybrid_sa.prediction import goal_problems
from hybrid_sa.ros.conversions import array_to_twist, pose_to_position, quaternion_to_array, twist_to_array
from hybrid_sa.ros.log import err_throttled, warn_throttled
from hybrid_sa.ros.params import node_params
from hybrid_sa.ros.tick import TickInputs
from hybrid_sa.validation import velocity_problem


def pose_values(pose):
    """geometry_msgs Pose -> (7,) position and quaternion (x, y, z, w)."""
    return np.concatenate([pose_to_position(pose), quaternion_to_array(pose.orientation)])


class SharedControlNode:
    """The SC of Fig. 2.3 (hybrid_sa.assistance.SharedControl) between user/cmd_vel and sc/cmd_vel."""

    def __init__(self):
        self.params = p = select_profile(node_params("sc"))
        SharedControl([[np.zeros(3)]], p)  # bad parameters fail here, at start-up, not at the first goals
        self.frame_id = p["frame_id"]
        self.input_frames = set(p["input_frames"])
        self.lock = threading.Lock()  # subscriber callbacks and the service run on their own threads
        self.goals, self.shared = [], None  # shared: the SharedControl of the current goals
        self.reset_trial()
        self.cmd_pub = rospy.Publisher("sc/cmd_vel", TwistStamped, queue_size=10)
        self.belief_pub = rospy.Publisher("sc/belief", GoalBelief, queue_size=10)
        self.pick_pub = rospy.Publisher("sc/pick", PickRequest, queue_size=10)
        rospy.Subscriber("goals", GoalArray, self.on_goals, queue_size=10)
        rospy.Subscriber("blend/weights", BlendWeights, self.on_weights, queue_size=10)
        rospy.Subscriber("user/pick", Empty, self.on_pick, queue_size=10)
        rospy.Service("~reset", Trigger, self.on_reset)
        self.inputs = TickInputs([("ur/gripper_pose", PoseStamped), ("user/cmd_vel", TwistStamped)],
                                 self.on_tick)
        rospy.loginfo("sc: profile %s (linear %.3g, delta %.3g, constant %.3g, m_far %.3g, m_close %.3g), "
                      "threshold %s (p_thresh %.2f), user pick %s", p["profile"], p["linear"], p["delta"],
                      p["constant"], p["m_far"], p["m_close"], "on" if p["threshold_enabled"] else "off",
                      p["p_thresh"], "on" if p["user_pick_enabled"] else "off")

    def reset_trial(self):
        """Uniform belief, no held command, no pick yet, no blend weights (caller holds the lock or is __init__)."""
        if self.shared is not None:
            self.shared.reset()
        self.pick_requested = False
        self.weights = None

    # --- inputs other than the tick ---------------------------------------------------------------
    def on_goals(self, msg):
        if msg.header.frame_id not in self.input_frames:
            err_throttled("sc_goals_frame", "sc: rejected goals in frame %r (expected one of %s)",
                          msg.header.frame_id, sorted(self.input_frames))
            return
        problems = goal_problems([g.id for g in msg.goals], [pose_values(g.pose) for g in msg.goals],
                                 [np.reshape([pose_values(t) for t in g.targets], (-1, 7)) for g in msg.goals])
        for problem in filter(None, problems):
            err_throttled("sc_goal " + problem, "sc: rejected goal: %s", problem)
        goals = [g for g, problem in zip(msg.goals, problems) if problem is None]
        targets = [[pose_to_position(t) for t in g.targets] for g in goals]
        shared = SharedControl(targets, self.params) if goals else None
        with self.lock:
            self.goals, self.shared = goals, shared
            self.reset_trial()
        if goals:
            rospy.loginfo("sc: new goals %s: belief reset to uniform", [g.id for g in goals])
        else:
            rospy.logwarn("sc: new goals message without usable goals: v_sc = v_in until goals arrive")

    def on_weights(self, msg):
        with self.lock:
            self.weights = msg

    def on_pick(self, _msg):
        with self.lock:
            if not self.params["user_pick_enabled"]:
                warn_throttled("sc_pick_disabled", "sc: user/pick ignored (user_pick_enabled is false)")
            elif self.shared is None:
                warn_throttled("sc_pick_no_goals", "sc: user/pick ignored: no goals")
            elif self.shared.picked:
                warn_throttled("sc_pick_twice", "sc: user/pick ignored: already picked in this trial")
            else:
                self.pick_requested = True  # sent on the next tick, with that tick's position and stamp

    def on_reset(self, _req):
        with self.lock:
            self.reset_trial()
            ids = [g.id for g in self.goals]
        rospy.loginfo("sc: reset: belief uniform over %s", ids)
        return TriggerResponse(success=True, message="belief reset to uniform over %s" % ids)

    # --- the tick ------------------------------------------------------------------------------------
    def on_tick(self, stamp, pose_msg, cmd_msg):
        with self.lock:
            v_sc, pick = self.step(stamp, pose_msg, cmd_msg)
            belief = GoalBelief(ids=[g.id for g in self.goals],
                                probabilities=self.shared.predictor.probabilities.tolist() if self.shared else [])
        belief.header.stamp = stamp
        belief.header.frame_id = self.frame_id
        self.cmd_pub.publish(array_to_twist(v_sc, stamp, self.frame_id))
        self.belief_pub.publish(belief)
        if pick is not None:
            self.pick_pub.publish(pick)

    def step(self, stamp, pose_msg, cmd_msg):
        """(v_sc, PickRequest or None) of one tick; updates the belief (caller holds the lock)."""
        zero = np.zeros(3)
        x = pose_to_position(pose_msg)
        if pose_msg.header.frame_id not in self.input_frames or not np.all(np.isfinite(x)):
            warn_throttled("sc_bad_pose", "sc: rejected ur/gripper_pose (frame %r, position %s); v_sc = 0",
                           pose_msg.header.frame_id, x)
            return zero, None
        if cmd_msg is None:
            warn_throttled("sc_no_cmd", "sc: no recent user/cmd_vel at this tick; v_sc = 0")
            return zero, None
        u = twist_to_array(cmd_msg)
        problem = velocity_problem(u, self.params["max_speed"])
        if problem:
            warn_throttled("sc_bad_cmd", "sc: rejected user/cmd_vel (%s); v_sc = 0", problem)
            if self.shared is not None:
                self.shared.drop_command()
            return zero, None
        if self.shared is None:
            warn_throttled("sc_no_goals", "sc: no goals; v_sc = v_in")
            return u, None
        v_sc = self.shared.step(x, u, self.w_sc(stamp))
        return v_sc, self.pick_request(stamp, x)

    def w_sc(self, stamp):
        """Eq. 2.33's weight: the latest blend weight from before this tick, 1 without a usable one."""
        msg = self.weights
        if msg is None or not msg.header.stamp < stamp:
            return 1.0
        if not 0.0 <= msg.w_sc <= 1.0:  # also false for NaN
            warn_throttled("sc_bad_w_sc", "sc: rejected blend/weights w_sc = %r (not in [0, 1]); using 1", msg.w_sc)
            return 1.0
        if (stamp - msg.header.stamp).to_sec() > self.params["weights_max_age"]:
            return 1.0
        return msg.w_sc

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

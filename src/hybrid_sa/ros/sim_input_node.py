"""Simulated user node (thesis 3.2): one user/cmd_vel per ur/gripper_pose tick, stamped with the tick.

Several trials in one launch (the trial supervisor): ~hold (std_srvs/SetBool) true stops answering
ticks, so the lockstep chain stops, false answers them again; ~start (hybrid_sa/StartTrial) starts a
fresh user with the next trial's goal, error index and first tick, and answers from that tick on
(the one that came while held included). The launch's goal, error_index and start_stamp are the first.
"""
import threading

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, TwistStamped
from std_srvs.srv import SetBool, SetBoolResponse

from hybrid_sa.ros.conversions import array_to_twist, pose_to_position
from hybrid_sa.ros.log import warn_throttled
from hybrid_sa.ros.params import node_params
from hybrid_sa.ros.tick import TickInputs, tick_publisher
from hybrid_sa.sim_input import SimulatedUser
from hybrid_sa.srv import StartTrial, StartTrialResponse
from hybrid_sa.trial import world_goal
from hybrid_sa.validation import frame_problem
from hybrid_sa.world import load_world

POSE_FRAMES = ("base_link", "world")  # base_link == world (hybrid_sa.world)


class SimInputNode:
    """Aims at the ground-truth goal of the world YAML (not the detector's estimate) per its schedule."""

    def __init__(self):
        self.lock = threading.Lock()
        self.held, self.pending = False, None
        self.params = p = node_params("sim_input")
        self.world = load_world(p["world"])
        self.configure(p["goal"], p["error_index"], float(p["start_stamp"]))
        self.pub = tick_publisher("user/cmd_vel", TwistStamped)
        rospy.Service("~hold", SetBool, self.on_hold)
        rospy.Service("~start", StartTrial, self.on_start)
        self.inputs = TickInputs([("ur/gripper_pose", PoseStamped)], self.on_tick)

    def configure(self, goal_id, error_index, start):
        """A fresh user aiming at goal_id with error_index, answering ticks from start [s] on."""
        p = self.params
        goal = world_goal(self.world, goal_id)
        self.user = SimulatedUser(goal["position"], error_index, p["mode"],
                                  epsilon=np.radians(p["epsilon_deg"]), speed=p["speed"], period=p["period"])
        self.start = start
        rospy.loginfo("sim_input: %s towards %s at %s, error %+d x %.1f deg, %.3f m/s, from t=%.3f",
                      p["mode"], goal_id, np.round(goal["position"][:2], 3), error_index,
                      p["epsilon_deg"], p["speed"], self.start)

    def on_hold(self, req):
        with self.lock:
            self.held = req.data
            pending, self.pending = self.pending, None
        self.answer(None if req.data else pending)
        return SetBoolResponse(success=True, message="holding" if req.data else "answering from t=%.3f" % self.start)

    def on_start(self, req):
        with self.lock:
            try:
                self.configure(req.goal, req.error_index, req.start.to_sec())
            except (ValueError, KeyError) as e:
                return StartTrialResponse(success=False, message="still holding: %s" % e)
            self.held = False
            pending, self.pending = self.pending, None
        self.answer(pending)
        return StartTrialResponse(success=True, message="user from t=%.3f" % self.start)

    def answer(self, pending):
        """Answers the tick that came while held (None: none)."""
        if pending is not None:
            self.on_tick(pending.header.stamp, pending)

    def on_tick(self, stamp, pose):
        position = pose_to_position(pose)
        with self.lock:
            if self.held:
                self.pending = pose
                return
            if stamp.to_sec() < self.start - 1e-6:
                return  # a tick of the previous trial, before the reset
            if not np.all(np.isfinite(position)):
                warn_throttled("sim_input_bad_pose", "sim_input: non-finite gripper pose %s; commanding zero", position)
                v = np.zeros(3)
            elif frame_problem(pose.header.frame_id, POSE_FRAMES):
                warn_throttled("sim_input_frame", "sim_input: rejected the gripper pose (%s); commanding zero",
                               frame_problem(pose.header.frame_id, POSE_FRAMES))
                v = np.zeros(3)
            else:
                v = self.user.step(stamp.to_sec(), position)
        self.pub.publish(array_to_twist(v, stamp))

"""Simulated user node (thesis 3.2): one user/cmd_vel per ur/gripper_pose tick, stamped with the tick.

~hold (std_srvs/SetBool) lets the trial supervisor run several trials in one launch: true stops
answering ticks (so the lockstep chain stops); false re-reads goal, error_index and start_stamp,
starts a fresh user and answers ticks from start_stamp on (the one that came while held included).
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
from hybrid_sa.trial import world_goal
from hybrid_sa.validation import frame_problem
from hybrid_sa.world import goal_target, load_world

POSE_FRAMES = ("base_link", "world")  # base_link == world (hybrid_sa.world)


class SimInputNode:
    """Aims at the ground-truth goal of the world YAML (not the detector's estimate) per its schedule."""

    def __init__(self):
        self.lock = threading.Lock()
        self.held, self.pending = False, None
        self.configure()
        self.pub = tick_publisher("user/cmd_vel", TwistStamped)
        rospy.Service("~hold", SetBool, self.on_hold)
        self.inputs = TickInputs([("ur/gripper_pose", PoseStamped)], self.on_tick)

    def configure(self):
        """A fresh user from the parameters (config/sim_input.yaml merged with ~)."""
        p = node_params("sim_input")
        goal = world_goal(load_world(p["world"]), p["goal"])
        aim = goal_target(goal, p["pick_offset"]) if p["z_control"] else goal["position"]
        self.user = SimulatedUser(aim, p["error_index"], p["mode"], epsilon=np.radians(p["epsilon_deg"]),
                                  speed=p["speed"], period=p["period"], z_control=p["z_control"])
        self.start = float(p["start_stamp"])
        rospy.loginfo("sim_input: %s towards %s at %s, error %+d x %.1f deg, %.3f m/s, from t=%.3f",
                      p["mode"], p["goal"], np.round(goal["position"][:2], 3), p["error_index"],
                      p["epsilon_deg"], p["speed"], self.start)

    def on_hold(self, req):
        with self.lock:
            if req.data:
                self.held, self.pending = True, None
                return SetBoolResponse(success=True, message="holding")
            try:
                self.configure()
            except (ValueError, KeyError) as e:
                return SetBoolResponse(success=False, message="still holding: %s" % e)
            self.held = False
            pending, self.pending = self.pending, None
        if pending is not None:
            self.on_tick(pending.header.stamp, pending)
        return SetBoolResponse(success=True, message="user from t=%.3f" % self.start)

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

"""Simulated user node (thesis 3.2): one user/cmd_vel per ur/gripper_pose tick, stamped with the tick."""
import threading

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, TwistStamped
from std_srvs.srv import Empty, EmptyResponse

from hybrid_sa.ros.conversions import array_to_twist, pose_to_position
from hybrid_sa.ros.log import warn_throttled
from hybrid_sa.ros.params import node_params
from hybrid_sa.ros.tick import TickInputs
from hybrid_sa.sim_input import SimulatedUser
from hybrid_sa.trial import world_goal
from hybrid_sa.world import load_world

POSE_FRAMES = ("base_link", "world")  # base_link == world (hybrid_sa.world)


class SimInputNode:
    """Aims at the ground-truth goal of the world YAML (not the detector's estimate) per its schedule."""

    def __init__(self):
        p = node_params("sim_input")
        goal = world_goal(load_world(p["world"]), p["goal"])
        self.user = SimulatedUser(goal["position"], p["error_index"], p["mode"],
                                  epsilon=np.radians(p["epsilon_deg"]), speed=p["speed"], period=p["period"])
        self.lock = threading.Lock()
        self.pub = rospy.Publisher("user/cmd_vel", TwistStamped, queue_size=30)
        rospy.Service("~reset", Empty, self.on_reset)
        self.inputs = TickInputs([("ur/gripper_pose", PoseStamped)], self.on_tick)
        rospy.loginfo("sim_input: %s towards %s at %s, error %+d x %.1f deg, %.3f m/s",
                      p["mode"], p["goal"], np.round(goal["position"][:2], 3), p["error_index"],
                      p["epsilon_deg"], p["speed"])

    def on_reset(self, _req):
        with self.lock:
            self.user.reset()
        return EmptyResponse()

    def on_tick(self, stamp, pose):
        position = pose_to_position(pose)
        frame = pose.header.frame_id.lstrip("/")
        with self.lock:
            if not np.all(np.isfinite(position)):
                warn_throttled("sim_input_bad_pose", "sim_input: non-finite gripper pose %s; commanding zero", position)
                v = np.zeros(3)
            elif frame not in POSE_FRAMES:
                warn_throttled("sim_input_frame", "sim_input: gripper pose in frame %r, expected one of %s; "
                               "commanding zero", frame, POSE_FRAMES)
                v = np.zeros(3)
            else:
                v = self.user.step(stamp.to_sec(), position)
        self.pub.publish(array_to_twist(v, stamp))

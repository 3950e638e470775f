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

from hybrid_sa.inputs.sim_input import SimulatedUser
from hybrid_sa.protocol.status import SimInputStatus as SI
from hybrid_sa.protocol.status import Status
from hybrid_sa.protocol.trial import world_goal
from hybrid_sa.protocol.validation import frame_problem
from hybrid_sa.protocol.world import goal_target, load_world
from hybrid_sa.ros.conversions import array_to_twist, pose_to_position
from hybrid_sa.ros.log import warn_status
from hybrid_sa.ros.params import node_params
from hybrid_sa.ros.status import StatusPublisher
from hybrid_sa.ros.tick import TickInputs, tick_publisher
from hybrid_sa.srv import StartTrial, StartTrialResponse

POSE_FRAMES = ("base_link", "world")  # base_link == world (hybrid_sa.protocol.world)


class SimInputStage:
    """The simulated user without its transport: one command per tick (tick()), held between trials;
    called by the node and by the in-process engine (hybrid_sa.ros.inproc) alike. Aims at the
    ground-truth goal of the world YAML (not the detector's estimate) per its schedule. `status`
    (SimInputStatus) settles per tick answered."""

    def __init__(self, params):
        self.status = Status(SI)
        self.lock = threading.Lock()
        self.held, self.pending = False, None
        self.params = p = params
        self.world = load_world(p.world)
        self.configure(p.goal, p.error_index, float(p.start_stamp))

    def configure(self, goal_id, error_index, start):
        """A fresh user aiming at goal_id with error_index (then halfway at switch_to, if set), from start [s] on."""
        p = self.params
        goal = world_goal(self.world, goal_id)
        self.user = SimulatedUser(
            self.aim(goal_id),
            error_index,
            p.mode,
            epsilon=np.radians(p.epsilon_deg),
            speed=p.speed,
            period=p.period,
            z_control=p.z_control,
            switch_goal=self.aim(p.switch_to) if p.switch_to else None,
        )  # issue 18
        self.start = start
        rospy.loginfo(
            "sim_input: %s towards %s at %s%s, error %+d x %.1f deg, %.3f m/s, from t=%.3f",
            p.mode,
            goal_id,
            np.round(goal["position"][:2], 3),
            ", then halfway to %s" % p.switch_to if p.switch_to else "",
            error_index,
            p.epsilon_deg,
            p.speed,
            self.start,
        )

    def aim(self, goal_id):
        """Where the user aims for goal_id: its position, or its grasp target with z_control (eq. 3.6Z)."""
        goal = world_goal(self.world, goal_id)
        return goal_target(goal, self.params.pick_offset) if self.params.z_control else goal["position"]

    def hold(self, held):
        """~hold: true stops answering ticks; false answers again. The tick that came while held, to be
        answered now (None: none)."""
        with self.lock:
            self.held = held
            pending, self.pending = self.pending, None
        return None if held else pending

    def start_trial(self, goal_id, error_index, start):
        """~start: a fresh user from tick `start` [s] on; (the tick that came while held or None, problem or None)."""
        with self.lock:
            try:
                self.configure(goal_id, error_index, start)
            except (ValueError, KeyError) as e:
                return None, "still holding: %s" % e
            self.held = False
            pending, self.pending = self.pending, None
        return pending, None

    def tick(self, stamp, pose):
        """user/cmd_vel TwistStamped of tick `stamp`, or None (held, or a tick of the previous trial)."""
        position = pose_to_position(pose)
        with self.lock:
            if self.held:
                self.pending = pose
                return None
            if stamp.to_sec() < self.start - 1e-6:
                return None  # a tick of the previous trial, before the reset
            if not np.all(np.isfinite(position)):
                warn_status(
                    self.status,
                    SI.BAD_POSE,
                    "sim_input_bad_pose",
                    "sim_input: non-finite gripper pose %s; commanding zero",
                    position,
                    how="outcome",
                )
                v = np.zeros(3)
            elif frame_problem(pose.header.frame_id, POSE_FRAMES):
                warn_status(
                    self.status,
                    SI.POSE_REJECTED,
                    "sim_input_frame",
                    "sim_input: rejected the gripper pose (%s); commanding zero",
                    frame_problem(pose.header.frame_id, POSE_FRAMES),
                    how="outcome",
                )
                v = np.zeros(3)
            else:
                v = self.user.step(stamp.to_sec(), position)
            self.status.settle(stamp)
        return array_to_twist(v, stamp)


class SimInputNode:
    """SimInputStage between ur/gripper_pose and user/cmd_vel, with its ~hold and ~start services."""

    def __init__(self):
        self.stage = SimInputStage(node_params("sim_input"))
        self.status = StatusPublisher("sim_input", self.stage.status)
        self.pub = tick_publisher("user/cmd_vel", TwistStamped)
        rospy.Service("~hold", SetBool, self.on_hold)
        rospy.Service("~start", StartTrial, self.on_start)
        self.inputs = TickInputs([("ur/gripper_pose", PoseStamped)], self.on_tick)

    def on_hold(self, req):
        self.answer(self.stage.hold(req.data))
        return SetBoolResponse(
            success=True, message="holding" if req.data else "answering from t=%.3f" % self.stage.start
        )

    def on_start(self, req):
        pending, problem = self.stage.start_trial(req.goal, req.error_index, req.start.to_sec())
        if problem:
            return StartTrialResponse(success=False, message=problem)
        self.answer(pending)
        return StartTrialResponse(success=True, message="user from t=%.3f" % self.stage.start)

    def answer(self, pending):
        """Answers the tick that came while held (None: none)."""
        if pending is not None:
            self.on_tick(pending.header.stamp, pending)

    def on_tick(self, stamp, pose):
        cmd = self.stage.tick(stamp, pose)
        if cmd is not None:
            self.pub.publish(cmd)

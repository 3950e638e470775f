#!/usr/bin/env python3
"""Plays ur_control's role in the trial tests: a kinematic gripper at 60 Hz in lockstep.

Per tick k: /clock = k/60 s, ur/contacts for every world cylinder/prism the gripper (a vertical
cylinder of radius GRIPPER_RADIUS) overlaps, ur/gripper_pose stamped with the tick; then it waits
for ur/cmd_vel stamped with that tick (CMD_TIMEOUT wall s, else zero) and integrates x += v/60.
It starts at the world's gripper_start (the height of the cube targets, so a planar user can
succeed without SC). No physics: it passes through obstacles, which is what lets a test predict every tick offline.
As ur_control with wait_for_trial (~wait_for_trial, default true): each tick also waits for the
trial supervisor's trial/tick verdict, and the tick that ends the trial is the last until a ~reset.
~reset (hybrid_sa/ResetWorld) puts the gripper back at the start between two ticks and replies, as
ur_control does, with the first tick after it (resume).
"""

import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import Point, PoseStamped, TwistStamped
from rosgraph_msgs.msg import Clock

from hybrid_sa.msg import Contact, TrialTick
from hybrid_sa.protocol.world import load_world
from hybrid_sa.ros.conversions import make_pose_stamped, twist_to_array
from hybrid_sa.ros.tick import tick_publisher
from hybrid_sa.srv import ResetWorld, ResetWorldResponse

RATE = 60.0
GRIPPER_RADIUS = 0.04
CMD_TIMEOUT = 2.0  # [s wall] generous: a time-out (zero command) would break the determinism checks under load
DOWN = (1.0, 0.0, 0.0, 0.0)  # gripper pointing down


def tick_stamp(k):
    """Stamp of tick k (k >= 1)."""
    return rospy.Time.from_sec(k / RATE)


def touching(world, x):
    """Names of the world's cylinders/prisms the gripper at x overlaps."""
    names = []
    for o in world.get("obstacles", []):
        if o["shape"] in ("cylinder", "hexagonal_prism"):
            top = o["position"][2] + o["height"] / 2.0
            if np.hypot(*(x[:2] - o["position"][:2])) < o["radius"] + GRIPPER_RADIUS and x[2] < top:
                names.append(o["name"])
    return names


def step(x, v):
    """Kinematic integration over one tick."""
    return x + np.asarray(v, dtype=float) / RATE


class FakeUrSim:
    def __init__(self):
        self.world = load_world(rospy.get_param("~world"))
        self.x = self.world["robot"]["gripper_start"].copy()
        self.max_ticks = int(rospy.get_param("~max_ticks", 100000))
        self.subscribers = int(rospy.get_param("~subscribers", 2))  # of ur/gripper_pose before tick 1
        self.cond = threading.Condition()
        self.cmds = {}
        # synchronous, as ur_control's: a queued publisher drops ticks for a subscriber that lags
        self.clock_pub = tick_publisher("/clock", Clock)
        self.pose_pub = tick_publisher("ur/gripper_pose", PoseStamped)
        self.contact_pub = tick_publisher("ur/contacts", Contact)
        self.cmd_sub = rospy.Subscriber("ur/cmd_vel", TwistStamped, self.on_cmd, queue_size=30)
        self.verdicts = {}
        self.trial_sub = (
            rospy.Subscriber("trial/tick", TrialTick, self.on_verdict, queue_size=30)
            if rospy.get_param("~wait_for_trial", True)
            else None
        )
        self.resets = []  # (event, [resume stamp]) of pending ~reset calls, served between ticks
        rospy.Service("~reset", ResetWorld, self.on_reset)

    def on_reset(self, _req):
        done, resume = threading.Event(), []
        with self.cond:
            self.resets.append((done, resume))
            self.cond.notify_all()
        done.wait()
        stamp = resume[0]
        return ResetWorldResponse(success=True, message="reset; ticks resume at %.4f" % stamp.to_sec(), resume=stamp)

    def on_cmd(self, msg):
        with self.cond:
            self.cmds[msg.header.stamp] = twist_to_array(msg)
            self.cond.notify_all()

    def on_verdict(self, msg):
        with self.cond:
            self.verdicts[msg.header.stamp] = msg.ended
            self.cond.notify_all()

    def spin(self):
        # Wall time: every node sees the first tick, and the first command can reach us.
        while (
            self.pose_pub.get_num_connections() < self.subscribers
            or self.cmd_sub.get_num_connections() < 1
            or (self.trial_sub is not None and self.trial_sub.get_num_connections() < 1)
        ) and not rospy.is_shutdown():
            time.sleep(0.05)
        time.sleep(0.2)
        for k in range(1, self.max_ticks + 1):
            if rospy.is_shutdown():
                return
            with self.cond:
                resets, self.resets = self.resets, []
            if resets:
                self.x = self.world["robot"]["gripper_start"].copy()
            for done, resume in resets:
                resume.append(tick_stamp(k))
                done.set()
            stamp = tick_stamp(k)
            self.clock_pub.publish(Clock(clock=stamp))
            for name in touching(self.world, self.x):
                msg = Contact(body_a="gripper_palm", body_b=name, position=Point(*self.x))
                msg.header.stamp = stamp
                msg.header.frame_id = "world"
                self.contact_pub.publish(msg)
            self.pose_pub.publish(make_pose_stamped(self.x, DOWN, stamp, "base_link"))
            with self.cond:
                self.cond.wait_for(lambda stamp=stamp: stamp in self.cmds or rospy.is_shutdown(), timeout=CMD_TIMEOUT)
                v = self.cmds.pop(stamp, np.zeros(3))
                if self.trial_sub is not None:
                    self.cond.wait_for(
                        lambda stamp=stamp: stamp in self.verdicts or rospy.is_shutdown(), timeout=CMD_TIMEOUT
                    )
                    if self.verdicts.pop(stamp, False):  # the trial's last tick: nothing until a reset
                        while not (self.resets or rospy.is_shutdown()):
                            self.cond.wait(0.2)  # a shut-down does not notify
                        continue
            self.x = step(self.x, v)


if __name__ == "__main__":
    rospy.init_node("fake_ur_sim")
    FakeUrSim().spin()

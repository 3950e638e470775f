"""Trial supervisor (thesis 3.4): ends a trial at success or time-out, records it, publishes the outcome.

Records, per ur/gripper_pose tick, the pose and whatever of v_in, v_sc, v_ca, v_blend, v_out,
blend weights and belief the architecture publishes, plus contacts, into
<results_dir>/series/<trial_name>.csv, and the outcome into <trial_name>.json next to it.
The trial ends at the tick that decides it; the supervisor waits for the next tick (so that tick's
contacts and commands are in), publishes a latched trial/result, prints one line and shuts down
(exit code 0 whatever the outcome; the launch marks it required, so the whole launch ends).
"""
import json
import os
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, TwistStamped

from hybrid_sa.msg import BlendWeights, Contact, GoalBelief, TrialResult
from hybrid_sa.ros.conversions import pose_to_position, twist_to_array
from hybrid_sa.ros.log import warn_throttled
from hybrid_sa.ros.params import node_params
from hybrid_sa.trial import (SeriesRecorder, TrialMonitor, collision_bodies, contact_episodes,
                             direction_changes, link_group, world_goal, write_series_csv)
from hybrid_sa.world import goal_target, load_world

VELOCITIES = {"v_in": "user/cmd_vel", "v_sc": "sc/cmd_vel", "v_ca": "ca/cmd_vel",
              "v_blend": "blend/cmd_vel", "v_out": "ur/cmd_vel"}
COLUMN_ORDER = ["t", "x", "y", "z"] + ["%s_%s" % (v, a) for v in VELOCITIES for a in "xyz"] + [
    "w_sc", "w_ca", "alpha", "in_contact", "collision"]
FINISH_WAIT = 1.0  # wall s to wait for the tick after the deciding one before finishing anyway


class TrialSupervisor:
    """One trial: TrialMonitor on the pose ticks, contact episodes, the time series, the result."""

    def __init__(self):
        self.p = p = node_params("trial")
        world = load_world(p["world"])
        self.target = goal_target(world_goal(world, p["goal"]), p["pick_offset"])
        self.monitor = TrialMonitor(self.target, p["success_radius"], p["time_limit"])
        self.bodies = collision_bodies(world)
        self.name = p["trial_name"] or "%s_%s_%s_%s_%s" % (p["world"], p["arch"], p["input"], p["goal"], p["error_index"])
        self.lock = threading.Lock()
        self.recorder = SeriesRecorder()
        self.ticks = []            # stamps (s) of the trial's ticks
        self.contacts = []         # (t, (link group, body))
        self.ignored_bodies = set()
        self.end_stamp = None      # stamp of the deciding tick
        self.decided_wall = None
        self.last_tick_wall = None
        self.first_tick_wall = None
        self.started_wall = time.monotonic()
        self.done = False
        self.result_pub = rospy.Publisher("trial/result", TrialResult, queue_size=1, latch=True)
        rospy.Subscriber("ur/gripper_pose", PoseStamped, self.on_pose, queue_size=100)
        rospy.Subscriber("ur/contacts", Contact, self.on_contact, queue_size=1000)
        for name, topic in VELOCITIES.items():
            rospy.Subscriber(topic, TwistStamped, self.on_velocity, callback_args=name, queue_size=100)
        rospy.Subscriber("blend/weights", BlendWeights, self.on_weights, queue_size=100)
        rospy.Subscriber("sc/belief", GoalBelief, self.on_belief, queue_size=100)
        rospy.loginfo("trial_supervisor: %s, target %s, radius %.3f m, limit %.1f s",
                      self.name, np.round(self.target, 3), p["success_radius"], p["time_limit"])

    # --- inputs --------------------------------------------------------------------------------
    def on_pose(self, msg):
        t = msg.header.stamp.to_sec()
        position = pose_to_position(msg)
        with self.lock:
            self.last_tick_wall = time.monotonic()
            if self.done:
                return
            if self.end_stamp is not None:
                if t > self.end_stamp:
                    self.finish_locked()
                return
            if not np.all(np.isfinite(position)):
                warn_throttled("trial_bad_pose", "trial_supervisor: non-finite gripper pose at t=%.3f ignored", t)
                return
            self.ticks.append(t)
            if self.first_tick_wall is None:
                self.first_tick_wall = self.last_tick_wall
            self.recorder.add("pose", t, position, ("x", "y", "z"))
            if self.monitor.update(t, position) is not None:
                self.end_stamp = t
                self.decided_wall = time.monotonic()

    def on_contact(self, msg):
        a, b = msg.body_a, msg.body_b
        if b in self.bodies:
            pair = (link_group(a, self.p["gripper_links"]), b)
        elif a in self.bodies:
            pair = (link_group(b, self.p["gripper_links"]), a)
        else:
            with self.lock:
                if (a, b) not in self.ignored_bodies:
                    self.ignored_bodies.add((a, b))
                    rospy.loginfo("trial_supervisor: contact %s / %s is not a collision (neither is an "
                                  "obstacle or a goal of the world)", a, b)
            return
        with self.lock:
            self.contacts.append((msg.header.stamp.to_sec(), pair))

    def on_velocity(self, msg, name):
        v = twist_to_array(msg)
        with self.lock:
            self.recorder.add(name, msg.header.stamp.to_sec(), v, ["%s_%s" % (name, a) for a in "xyz"])

    def on_weights(self, msg):
        with self.lock:
            self.recorder.add("weights", msg.header.stamp.to_sec(), [msg.w_sc, msg.w_ca, msg.alpha],
                              ("w_sc", "w_ca", "alpha"))

    def on_belief(self, msg):
        if len(msg.ids) != len(msg.probabilities):
            warn_throttled("trial_bad_belief", "trial_supervisor: belief with %d ids and %d probabilities ignored",
                           len(msg.ids), len(msg.probabilities))
            return
        with self.lock:
            for goal_id, prob in zip(msg.ids, msg.probabilities):
                self.recorder.add("p_" + goal_id, msg.header.stamp.to_sec(), [prob], ["p_" + goal_id])

    # --- the end -------------------------------------------------------------------------------
    def spin(self):
        """Wall-clock watchdog (sim time may stand still): finish late ticks, end stalled trials."""
        while not rospy.is_shutdown():
            time.sleep(0.05)
            with self.lock:
                now = time.monotonic()
                if self.done:
                    continue
                if self.end_stamp is not None and now - self.decided_wall > FINISH_WAIT:
                    self.finish_locked()
                elif self.last_tick_wall is not None and now - self.last_tick_wall > self.p["stall_timeout"]:
                    self.finish_locked(stalled=True)

    def finish_locked(self, stalled=False):
        """Compute the metrics, write the files, publish and print the result, shut down."""
        self.done = True
        outcome = self.monitor.outcome
        ticks = np.asarray(self.ticks)
        t0 = ticks[0] if len(ticks) else 0.0
        t_end = self.end_stamp if self.end_stamp is not None else (ticks[-1] if len(ticks) else t0)
        contacts = [(t, pair) for t, pair in self.contacts if t0 - 1e-6 <= t <= t_end + 1e-6]
        starts = contact_episodes([c[0] for c in contacts], [c[1] for c in contacts], self.p["contact_gap"])
        columns = self.recorder.table(ticks, max_age=0.5) if len(ticks) else {}
        v_in = np.stack([columns.get("v_in_" + a, np.full(len(ticks), np.nan)) for a in "xyz"], axis=1)
        if len(ticks):
            columns["t"] = ticks - t0
            columns["in_contact"] = _per_tick([c[0] for c in contacts], ticks)
            columns["collision"] = _per_tick([contacts[i][0] for i in starts], ticks)
        result = TrialResult(world=self.p["world"], arch=self.p["arch"], input=self.p["input"],
                             goal=self.p["goal"], error_index=int(self.p["error_index"]), sim=self.p["sim"])
        result.header.stamp = rospy.Time.from_sec(t_end)
        result.collisions = len(starts)
        result.direction_changes = direction_changes(v_in, np.radians(self.p["direction_change_deg"]))
        if outcome is not None and not stalled:
            result.success, result.time_s, result.reason = outcome.success, outcome.time_s, outcome.reason
            result.final_distance_m = outcome.final_distance_m
        else:
            result.success, result.time_s = False, self.monitor.elapsed(t_end)
            result.reason = "stalled: no tick for %.0f s" % self.p["stall_timeout"] if len(ticks) else "no ticks"
            result.final_distance_m = (float(np.linalg.norm(np.array([columns["x"][-1], columns["y"][-1],
                                       columns["z"][-1]]) - self.target)) if len(ticks) else float("nan"))
        wall = (self.last_tick_wall - self.first_tick_wall) if len(ticks) > 1 else 0.0
        timing = {"ticks": len(ticks), "ticking_wall_s": round(wall, 3),
                  "startup_wall_s": round(self.first_tick_wall - self.started_wall, 3) if len(ticks) else None}
        self.write(columns, result, timing)
        self.result_pub.publish(result)
        print("trial %s: %s after %.2f s sim time, %d collision(s), %d direction change(s), final distance "
              "%.3f m (%d ticks in %.1f s wall, %.0f ticks/s)"
              % (self.name, result.reason, result.time_s, result.collisions, result.direction_changes,
                 result.final_distance_m, len(ticks), wall, (len(ticks) - 1) / wall if wall > 0 else 0.0), flush=True)
        threading.Thread(target=_shutdown_soon, daemon=True).start()

    def write(self, columns, result, timing):
        if not self.p["results_dir"]:
            return
        out = os.path.join(self.p["results_dir"], "series")
        os.makedirs(out, exist_ok=True)
        if columns:
            write_series_csv(os.path.join(out, self.name + ".csv"), columns, order=COLUMN_ORDER)
        fields = ("sim", "world", "arch", "input", "goal", "error_index", "success", "time_s", "collisions",
                  "direction_changes", "final_distance_m", "reason")
        with open(os.path.join(out, self.name + ".json"), "w") as f:
            json.dump(dict({k: getattr(result, k) for k in fields}, wall=timing), f, indent=1)


def _per_tick(event_times, ticks):
    """Number of events falling in each tick's interval (previous tick, this tick]."""
    idx = np.searchsorted(ticks, np.asarray(event_times, dtype=float) - 1e-9, side="left")
    return np.bincount(np.clip(idx, 0, len(ticks) - 1), minlength=len(ticks)).astype(float)


def _shutdown_soon():
    time.sleep(0.5)  # wall: let the latched result reach connected subscribers
    rospy.signal_shutdown("trial finished")

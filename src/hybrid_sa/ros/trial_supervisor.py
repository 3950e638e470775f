"""Trial supervisor (thesis 3.4, 3.6): ends a trial at success, time-out or the user's decision, records
it, publishes the outcome.

Records, per ur/gripper_pose tick, the pose and whatever of v_in, v_sc, v_ca, v_blend, v_out,
blend weights and belief the architecture publishes, plus contacts, into
<results_dir>/series/<trial name>.csv, and the outcome into <trial name>.json next to it.
The trial ends at the tick that decides it; the supervisor waits for the next tick (so that tick's
contacts and commands are in), publishes trial/result (latched), prints one line.

One trial per launch by default; with `trials` ("box0:-2 box0:-1 ...", goal:error_index pairs) it
runs them in turn in the same graph, named <trial_name>-<goal>-e<+i>. Between two trials it holds
the simulated user (<user_node>/hold: the lockstep chain stops), resets the world (sim_reset,
whose reply names the first tick after it, T), resets the belief (sc_reset, when that service
exists), sets the user's goal, error_index and start_stamp = T, and releases it: the next trial
starts at tick T with every node in the state of a fresh launch. After the last trial (or when the
graph stalls) it shuts down, exit code 0 whatever the outcomes; the launch marks it required.

Human mode (end_on_user_pick, set by sim.launch for input myo / keyboard): user/pick (std_msgs/Empty)
ends the trial at the first tick at or after its arrival (ROS time), a success only within
success_radius (hybrid_sa.trial); one trial per launch, so the simulated user's hold is never used,
and a run never overwrites an earlier one of the same name (<trial name>-2, -3, ...).
"""
import json
import os
import re
import threading
import time

import numpy as np
import rosgraph
import rospy
from geometry_msgs.msg import PoseStamped, TwistStamped
from std_msgs.msg import Empty
from std_srvs.srv import SetBool, Trigger

from hybrid_sa.msg import BlendWeights, Contact, GoalBelief, TrialResult
from hybrid_sa.ros.conversions import pose_to_position, twist_to_array
from hybrid_sa.ros.log import warn_throttled
from hybrid_sa.ros.params import node_params
from hybrid_sa.srv import ResetWorld
from hybrid_sa.trial import (TrialRecord, collision_bodies, trial_specs, unused_stem, world_goal,
                             write_series_csv)
from hybrid_sa.world import goal_target, load_world

VELOCITIES = {"v_in": "user/cmd_vel", "v_sc": "sc/cmd_vel", "v_ca": "ca/cmd_vel",
              "v_blend": "blend/cmd_vel", "v_out": "ur/cmd_vel"}
COLUMN_ORDER = ["t", "x", "y", "z"] + ["%s_%s" % (v, a) for v in VELOCITIES for a in "xyz"] + [
    "w_sc", "w_ca", "alpha", "in_contact", "collision"]
RESULT_FIELDS = ("sim", "world", "arch", "input", "goal", "error_index", "success", "time_s", "collisions",
                 "direction_changes", "final_distance_m", "reason")
FINISH_WAIT = 1.0  # wall s to wait for the tick after the deciding one before finishing anyway
RESUME = re.compile(r"ticks resume at (\d+)\.(\d{9})")


class TrialSupervisor:
    """Runs the launch's trials one after the other, each a TrialRecord fed from the topics."""

    def __init__(self):
        self.p = p = node_params("trial")
        self.world = load_world(p["world"])
        self.bodies = collision_bodies(self.world)
        self.specs = trial_specs(p)
        for _, goal, _ in self.specs:
            world_goal(self.world, goal)  # an unknown goal fails here, before any tick
        self.lock = threading.Lock()
        self.index = 0
        self.record = self.new_record(0.0)
        self.state = "running"    # running -> deciding -> (switching -> running ...) -> done
        self.backlog = None       # inputs that arrive while switching, replayed into the next record
        self.ignored = set()
        self.started_wall = time.monotonic()
        self.first_tick_wall = self.last_tick_wall = self.decided_wall = None
        self.next_tick_seen = False
        self.result_pub = rospy.Publisher("trial/result", TrialResult, queue_size=len(self.specs), latch=True)
        # queue_size None: a recorder that falls behind must catch up, never drop a tick (rospy drops
        # the oldest of a burst beyond queue_size; a missed pose can miss the success radius)
        rospy.Subscriber("ur/gripper_pose", PoseStamped, self.on_pose, queue_size=None)
        rospy.Subscriber("ur/contacts", Contact, self.on_contact, queue_size=None)
        for name, topic in VELOCITIES.items():
            rospy.Subscriber(topic, TwistStamped, self.on_velocity, callback_args=name, queue_size=None)
        rospy.Subscriber("blend/weights", BlendWeights, self.on_weights, queue_size=None)
        rospy.Subscriber("sc/belief", GoalBelief, self.on_belief, queue_size=None)
        if p["end_on_user_pick"]:
            rospy.Subscriber("user/pick", Empty, self.on_pick, queue_size=10)
        rospy.loginfo("trial_supervisor: %d trial(s) from %s, radius %.3f m%s, limit %s%s", len(self.specs),
                      self.specs[0][0], p["success_radius"], "" if p["end_at_radius"] else " (at the user's pick)",
                      "%.1f s" % p["time_limit"] if p["time_limit"] > 0 else "none",
                      ", ends on user/pick" if p["end_on_user_pick"] else "")

    def new_record(self, start):
        _, goal, _ = self.specs[self.index]
        target = goal_target(world_goal(self.world, goal), self.p["pick_offset"])
        return TrialRecord(target, self.bodies, self.p, start)

    # --- inputs --------------------------------------------------------------------------------
    def _feed(self, kind, *args):
        """Route an input to the current record, or to the backlog while switching (lock held)."""
        if self.state == "switching":
            self.backlog.append((kind, args))
        elif kind == "pose":
            self._pose(*args)
        elif kind == "pick":
            if self.record.add_pick(*args):
                rospy.loginfo("trial_supervisor: user/pick at t=%.3f: the trial ends at the next tick", *args)
            else:
                rospy.loginfo("trial_supervisor: user/pick at t=%.3f ignored (before the first tick, or the "
                              "trial is already decided)", *args)
        elif kind == "contact":
            if self.record.add_contact(*args) is None and args[1:] not in self.ignored:
                self.ignored.add(args[1:])
                rospy.loginfo("trial_supervisor: contact %s / %s is not a collision (neither is an "
                              "obstacle or a goal of the world)", *args[1:])
        else:
            self.record.add_sample(*args)

    def _pose(self, t, position):
        self.last_tick_wall = time.monotonic()
        if self.state == "deciding":
            self.next_tick_seen = self.next_tick_seen or t > self.record.end
        elif self.state == "running":
            if self.first_tick_wall is None and t >= self.record.start - 1e-6:
                self.first_tick_wall = self.last_tick_wall
            missed = self.record.missed_ticks
            if self.record.add_pose(t, position):
                self.state, self.decided_wall, self.next_tick_seen = "deciding", time.monotonic(), False
            if self.record.missed_ticks > missed:
                warn_throttled("trial_missed_ticks", "trial_supervisor: %d pose tick(s) missed so far in this trial "
                               "(at t=%.3f): its metrics may be wrong", self.record.missed_ticks, t)

    def on_pose(self, msg):
        position = pose_to_position(msg)
        if not np.all(np.isfinite(position)):
            warn_throttled("trial_bad_pose", "trial_supervisor: non-finite gripper pose at t=%.3f ignored",
                           msg.header.stamp.to_sec())
            return
        with self.lock:
            self._feed("pose", msg.header.stamp.to_sec(), position)

    def on_pick(self, _msg):
        with self.lock:
            self._feed("pick", rospy.Time.now().to_sec())

    def on_contact(self, msg):
        with self.lock:
            self._feed("contact", msg.header.stamp.to_sec(), msg.body_a, msg.body_b)

    def on_velocity(self, msg, name):
        with self.lock:
            self._feed("sample", name, msg.header.stamp.to_sec(), twist_to_array(msg),
                       ["%s_%s" % (name, a) for a in "xyz"])

    def on_weights(self, msg):
        with self.lock:
            self._feed("sample", "weights", msg.header.stamp.to_sec(), [msg.w_sc, msg.w_ca, msg.alpha],
                       ("w_sc", "w_ca", "alpha"))

    def on_belief(self, msg):
        if len(msg.ids) != len(msg.probabilities):
            warn_throttled("trial_bad_belief", "trial_supervisor: belief with %d ids and %d probabilities ignored",
                           len(msg.ids), len(msg.probabilities))
            return
        with self.lock:
            for goal_id, prob in zip(msg.ids, msg.probabilities):
                self._feed("sample", "p_" + goal_id, msg.header.stamp.to_sec(), [prob], ["p_" + goal_id])

    # --- ending and switching trials -----------------------------------------------------------
    def spin(self):
        """Wall-clock loop (sim time may stand still): end decided trials, switch, end stalled graphs."""
        while not rospy.is_shutdown() and self.state != "done":
            time.sleep(0.01)
            with self.lock:
                now = time.monotonic()
                decided = self.state == "deciding" and (self.next_tick_seen or now - self.decided_wall > FINISH_WAIT)
                stalled = (self.state == "running" and self.last_tick_wall is not None
                           and now - self.last_tick_wall > self.p["stall_timeout"])
            if decided or stalled:
                self.end_trial("stalled: no tick for %.0f s" % self.p["stall_timeout"] if stalled else None)
        time.sleep(0.5)  # wall: let the latched result reach connected subscribers
        rospy.signal_shutdown("trials finished")

    def end_trial(self, failure):
        with self.lock:
            result, columns = self.record.finish(failure)
            name, goal, error = self.specs[self.index]
            timing = {"ticks": result["ticks"], "startup_wall_s": None, "ticking_wall_s": 0.0}
            if self.first_tick_wall is not None:
                timing.update(startup_wall_s=round(self.first_tick_wall - self.started_wall, 3),
                              ticking_wall_s=round(self.last_tick_wall - self.first_tick_wall, 3))
            last = failure is not None or self.index + 1 == len(self.specs)
            self.state = "done" if last else "switching"
            self.backlog = []
        msg = TrialResult(sim=self.p["sim"], world=self.p["world"], arch=self.p["arch"], input=self.p["input"],
                          goal=goal, error_index=error, **{k: result[k] for k in RESULT_FIELDS[6:]})
        msg.header.stamp = rospy.Time.from_sec(result["stamp"])
        name = self.write(name, columns, msg, timing, result["collisions_by"])
        self.result_pub.publish(msg)
        ticking = timing["ticking_wall_s"]
        verdict = msg.reason if msg.reason in ("success", "timeout") else "%s (%s)" % (
            msg.reason, "success" if msg.success else "failure")
        print("trial %s: %s after %.2f s sim time, %d collision(s), %d direction change(s), final distance "
              "%.3f m (%d ticks in %.1f s wall, %.0f ticks/s)"
              % (name, verdict, msg.time_s, msg.collisions, msg.direction_changes, msg.final_distance_m,
                 result["ticks"], ticking, (result["ticks"] - 1) / ticking if ticking > 0 else 0.0), flush=True)
        if not last:
            try:
                self.switch()
            except (rospy.ServiceException, rospy.ROSException, ValueError) as e:
                rospy.logerr("trial_supervisor: could not start trial %s: %s; stopping", self.specs[self.index + 1][0], e)
                with self.lock:
                    self.state = "done"

    def switch(self):
        """Hold the user, reset the world and the belief, re-aim the user, start the next record at tick T."""
        user = self.p["user_node"].rstrip("/")
        _, goal, error = self.specs[self.index + 1]
        hold = rospy.ServiceProxy(user + "/hold", SetBool)
        hold(True)  # the chain stops at the next tick
        reply = rospy.ServiceProxy(self.p["sim_reset"], ResetWorld)(world="")
        match = RESUME.search(reply.message)
        if not reply.success or not match:
            raise ValueError("%s: %s" % (self.p["sim_reset"], reply.message))
        start = rospy.Time(int(match.group(1)), int(match.group(2))).to_sec()
        if _service_exists(self.p["sc_reset"]):
            rospy.ServiceProxy(self.p["sc_reset"], Trigger)()
        rospy.set_param(user + "/goal", goal)
        rospy.set_param(user + "/error_index", error)
        rospy.set_param(user + "/start_stamp", start)
        with self.lock:
            self.index += 1
            self.record = self.new_record(start)
            self.state = "running"
            self.started_wall = self.last_tick_wall = time.monotonic()
            self.first_tick_wall = None
            backlog, self.backlog = self.backlog, None
            for kind, args in backlog:
                self._feed(kind, *args)
        hold(False)  # the user re-reads goal, error and start, and answers tick T

    def write(self, name, columns, msg, timing, collisions_by):
        """Series CSV and JSON of a trial (collisions_by: episodes per "link group/body"); returns the file
        stem (human mode: numbered, never overwriting)."""
        if not self.p["results_dir"]:
            return name
        out = os.path.join(self.p["results_dir"], "series")
        os.makedirs(out, exist_ok=True)
        if self.p["end_on_user_pick"]:
            name = unused_stem(out, name)
        if columns:
            write_series_csv(os.path.join(out, name + ".csv"), columns, order=COLUMN_ORDER)
        with open(os.path.join(out, name + ".json"), "w") as f:
            json.dump(dict({k: getattr(msg, k) for k in RESULT_FIELDS}, wall=timing, collisions_by=collisions_by), f,
                      indent=1)
        return name


def _service_exists(name):
    try:
        rosgraph.Master(rospy.get_name()).lookupService(rospy.resolve_name(name))
        return True
    except (rosgraph.MasterError, OSError):
        return False

"""Trial supervisor (thesis 3.4, 3.6): ends a trial at success, time-out or the user's pick, records it
and publishes the outcome.

It answers every ur/gripper_pose with its verdict on trial/tick (the simulator waits for it and stops
at the deciding tick), records every tick's pose, velocities, weights, belief and contacts into
<results_dir>/series/<trial name>.csv and .json (with the run's provenance), optionally one bag per
trial, and publishes trial/result. With `trials` it runs several trials in one graph, resetting the
world, the SC and the simulated user between them. Its status_file tells scripts/run_sim whether
every trial ran. Details: docs/architecture.md "The trial supervisor".
"""

import json
import os
import signal
import sys
import threading
import time

import numpy as np
import rosbag
import rosgraph
import rospy
from geometry_msgs.msg import PoseStamped, TwistStamped
from std_msgs.msg import Empty, String
from std_srvs.srv import SetBool, Trigger

from hybrid_sa.msg import BlendWeights, Contact, GoalBelief, TrialResult, TrialTick
from hybrid_sa.protocol.provenance import trial_provenance, write_bag_sidecar
from hybrid_sa.protocol.trial import (
    FINISHED_REASONS,
    TrialRecord,
    collision_bodies,
    trial_specs,
    unused_stem,
    world_goal,
    write_series_csv,
)
from hybrid_sa.protocol.validation import frame_problem
from hybrid_sa.protocol.world import goal_target, load_world
from hybrid_sa.ros.conversions import pose_to_position, twist_to_array
from hybrid_sa.ros.log import warn_throttled
from hybrid_sa.ros.params import node_params
from hybrid_sa.ros.tick import tick_publisher
from hybrid_sa.ros.trial_bag import TrialBag
from hybrid_sa.srv import ResetWorld, StartTrial

VELOCITIES = {
    "v_in": "user/cmd_vel",
    "v_sc": "sc/cmd_vel",
    "v_ca": "ca/cmd_vel",
    "v_blend": "blend/cmd_vel",
    "v_out": "ur/cmd_vel",
}
COLUMN_ORDER = (
    ["t", "x", "y", "z"]
    + ["%s_%s" % (v, a) for v in VELOCITIES for a in "xyz"]
    + ["w_sc", "w_ca", "alpha", "in_contact", "collision"]
)
RESULT_FIELDS = (
    "sim",
    "world",
    "arch",
    "input",
    "goal",
    "error_index",
    "success",
    "time_s",
    "collisions",
    "direction_changes",
    "final_distance_m",
    "reason",
)
FINISH_WAIT = 1.0  # wall s to wait for the deciding tick's samples before finishing anyway
CONNECT_WAIT = 60.0  # wall s to wait for the simulator's (and the recorded) publishers before going on


class SupervisorStage:
    """The supervisor's logic without its transport: the current TrialRecord fed from messages, its verdict
    per pose tick, and a trial's end (result, series files); called by the node and by the in-process
    engine (hybrid_sa.ros.inproc) alike. The caller serialises calls."""

    def __init__(self, p):
        self.p = p
        self.world = load_world(p.world)
        self.bodies = collision_bodies(self.world)
        self.specs = trial_specs(p)
        for _, goal, _ in self.specs:
            world_goal(self.world, goal)  # an unknown goal fails here, before any tick
        self.provenance = trial_provenance(p.provenance, p.world, p.launch)
        self.index = 0
        self.record = self.new_record(0.0)
        self.state = "running"  # running -> deciding -> (switching -> running ...) -> done
        self.backlog = None  # inputs that arrive while switching, replayed into the next record
        self.ignored = set()
        self.started_wall = time.monotonic()
        self.first_tick_wall = self.last_tick_wall = self.decided_wall = None
        self.outcomes = []  # (trial name, reason, success) of the trials ended so far
        if p.results_dir:
            os.makedirs(os.path.join(p.results_dir, "series"), exist_ok=True)  # a bad folder fails here

    def new_record(self, start):
        _, goal, _ = self.specs[self.index]
        goal = self.p.switch_to or goal  # a simulated user who switches goal halfway (sim_input.yaml)
        target = goal_target(world_goal(self.world, goal), self.p.pick_offset)
        return TrialRecord(target, self.bodies, self.p, start)

    # --- inputs --------------------------------------------------------------------------------
    def _feed(self, kind, *args):
        """Route an input to the current record, or to the backlog while switching; a pose's verdict."""
        if self.state == "switching":
            self.backlog.append((kind, args))
        elif kind == "pose":
            return self._pose(*args)
        elif kind == "pick":
            if self.record.add_pick(*args):
                rospy.loginfo("trial_supervisor: user/pick at t=%.3f: the trial ends at the next tick", *args)
            else:
                rospy.loginfo(
                    "trial_supervisor: user/pick at t=%.3f ignored (before the first tick, or the "
                    "trial is already decided)",
                    *args,
                )
        elif kind == "contact":
            if self.record.add_contact(*args) is None and args[1:] not in self.ignored:
                self.ignored.add(args[1:])
                rospy.loginfo(
                    "trial_supervisor: contact %s / %s is not a collision (neither is an "
                    "obstacle or a goal of the world)",
                    *args[1:],
                )
        else:
            self.record.add_sample(*args)
        return None

    def _pose(self, stamp, position):
        """Whether tick `stamp` ends the trial (a tick after the end: the simulator must not go on either)."""
        t = stamp.to_sec()
        self.last_tick_wall = time.monotonic()
        ended = self.state != "running"
        if self.state == "running":
            if self.first_tick_wall is None and t >= self.record.start - 1e-6:
                self.first_tick_wall = self.last_tick_wall
            missed = self.record.missed_ticks
            ended = self.record.add_pose(t, position)
            if ended:
                self.state, self.decided_wall = "deciding", time.monotonic()
            if self.record.missed_ticks > missed:
                warn_throttled(
                    "trial_missed_ticks",
                    "trial_supervisor: %d pose tick(s) missed so far in this trial "
                    "(at t=%.3f): its metrics may be wrong",
                    self.record.missed_ticks,
                    t,
                )
        return ended

    def pose(self, msg):
        """A gripper pose: the tick's verdict (True: it ends the trial), None when the pose is rejected."""
        position = pose_to_position(msg)
        problem = frame_problem(msg.header.frame_id, self.p.input_frames) or (
            None if np.all(np.isfinite(position)) else "non-finite position"
        )
        if problem:
            warn_throttled(
                "trial_bad_pose",
                "trial_supervisor: gripper pose at t=%.3f ignored (%s)",
                msg.header.stamp.to_sec(),
                problem,
            )
            return None
        return self._feed("pose", msg.header.stamp, position)

    def pick(self, t):
        self._feed("pick", t)

    def contact(self, msg):
        self._feed("contact", msg.header.stamp.to_sec(), msg.body_a, msg.body_b)

    def velocity(self, msg, name):
        problem = frame_problem(msg.header.frame_id, self.p.input_frames)
        if problem:
            warn_throttled("trial_bad_frame " + name, "trial_supervisor: %s not recorded (%s)", name, problem)
            return
        self._feed("sample", name, msg.header.stamp.to_sec(), twist_to_array(msg), ["%s_%s" % (name, a) for a in "xyz"])

    def weights(self, msg):
        self._feed(
            "sample", "weights", msg.header.stamp.to_sec(), [msg.w_sc, msg.w_ca, msg.alpha], ("w_sc", "w_ca", "alpha")
        )

    def belief(self, msg):
        if len(msg.ids) != len(msg.probabilities):
            warn_throttled(
                "trial_bad_belief",
                "trial_supervisor: belief with %d ids and %d probabilities ignored",
                len(msg.ids),
                len(msg.probabilities),
            )
            return
        for goal_id, prob in zip(msg.ids, msg.probabilities):
            self._feed("sample", "p_" + goal_id, msg.header.stamp.to_sec(), [prob], ["p_" + goal_id])

    # --- ending and switching trials -----------------------------------------------------------
    def finish(self, failure):
        """Ends the current trial (failure: why it could not end normally): (TrialResult, file stem, ticks, timing,
        whether it was the launch's last); its series files are written."""
        result, columns = self.record.finish(failure)
        name, goal, error = self.specs[self.index]
        timing = {"ticks": result["ticks"], "startup_wall_s": None, "ticking_wall_s": 0.0}
        if self.first_tick_wall is not None:
            timing.update(
                startup_wall_s=round(self.first_tick_wall - self.started_wall, 3),
                ticking_wall_s=round(self.last_tick_wall - self.first_tick_wall, 3),
            )
        last = failure is not None or self.index + 1 == len(self.specs)
        self.state = "done" if last else "switching"
        self.backlog = []
        msg = TrialResult(
            sim=self.p.sim,
            world=self.p.world,
            arch=self.p.arch,
            input=self.p.input,
            goal=goal,
            error_index=error,
            **{k: result[k] for k in RESULT_FIELDS[6:]},
        )
        msg.header.stamp = rospy.Time.from_sec(result["stamp"])
        name = self.write(name, columns, msg, timing, result["collisions_by"])
        return msg, name, result["ticks"], timing, last

    def ended(self, name, msg):
        """A trial's end is reported: counted for the status file."""
        self.outcomes.append((name, msg.reason, msg.success))

    def next_trial(self, start):
        """The next trial's record from tick `start` [s] on; the inputs that came while switching replayed."""
        self.index += 1
        self.record = self.new_record(start)
        self.state = "running"
        self.started_wall = self.last_tick_wall = time.monotonic()
        self.first_tick_wall = None
        backlog, self.backlog = self.backlog, None
        for kind, args in backlog:
            self._feed(kind, *args)

    def ran(self):
        return len(self.outcomes) == len(self.specs) and all(r in FINISHED_REASONS for _, r, _ in self.outcomes)

    def problem(self):
        """Why not every trial ran: the first trial that ended without a finished outcome, or the first not run."""
        for name, reason, _ in self.outcomes:
            if reason not in FINISHED_REASONS:
                return "trial %s: %s" % (name, reason)
        return "trial %s did not run" % self.specs[len(self.outcomes)][0]

    def write(self, name, columns, msg, timing, collisions_by):
        """Series CSV and JSON of a trial (collisions_by: episodes per "link group/body"); returns the file
        stem (human mode: numbered, never overwriting)."""
        if not self.p.results_dir:
            return name
        out = os.path.join(self.p.results_dir, "series")
        os.makedirs(out, exist_ok=True)
        if self.p.end_on_user_pick:
            name = unused_stem(out, name)
        if columns:
            write_series_csv(os.path.join(out, name + ".csv"), columns, order=COLUMN_ORDER)
        with open(os.path.join(out, name + ".json"), "w") as f:
            json.dump(
                dict(
                    {k: getattr(msg, k) for k in RESULT_FIELDS},
                    wall=timing,
                    collisions_by=collisions_by,
                    launch=self.p.launch,
                    provenance=self.provenance,
                ),
                f,
                indent=1,
            )
        return name


def outcome_line(name, msg, ticks, ticking):
    """The line a trial's end prints (no tick: no metrics, the reason alone)."""
    if not ticks:
        return "trial %s: %s" % (name, msg.reason)
    verdict = (
        msg.reason
        if msg.reason in ("success", "timeout")
        else "%s (%s)" % (msg.reason, "success" if msg.success else "failure")
    )
    return (
        "trial %s: %s after %.2f s sim time, %d collision(s), %d direction change(s), final distance "
        "%.3f m (%d ticks in %.1f s wall, %.0f ticks/s)"
        % (
            name,
            verdict,
            msg.time_s,
            msg.collisions,
            msg.direction_changes,
            msg.final_distance_m,
            ticks,
            ticking,
            (ticks - 1) / ticking if ticking > 0 else 0.0,
        )
    )


class TrialSupervisor:
    """Runs the launch's trials one after the other: SupervisorStage fed from the topics."""

    def __init__(self):
        self.p = p = node_params("trial_supervisor")
        self.stage = SupervisorStage(p)
        self.specs = self.stage.specs
        self.lock = threading.Lock()
        self.tick_pub = None  # trial/tick, advertised once connected (wait_connected)
        self.result_pub = rospy.Publisher("trial/result", TrialResult, queue_size=len(self.specs), latch=True)
        # queue_size None: a recorder that falls behind must catch up, never drop a tick (rospy drops
        # the oldest of a burst beyond queue_size; a missed pose can miss the success radius)
        self.pose_sub = rospy.Subscriber("ur/gripper_pose", PoseStamped, self.on_pose, queue_size=None)
        rospy.Subscriber("ur/contacts", Contact, self.locked(self.stage.contact), queue_size=None)
        for name, topic in VELOCITIES.items():
            rospy.Subscriber(topic, TwistStamped, self.locked(self.stage.velocity), callback_args=name, queue_size=None)
        rospy.Subscriber("blend/weights", BlendWeights, self.locked(self.stage.weights), queue_size=None)
        rospy.Subscriber("sc/belief", GoalBelief, self.locked(self.stage.belief), queue_size=None)
        self.not_run = None  # the simulator's reason when perception never came (hybrid_sa.protocol.readiness)
        rospy.Subscriber("trial/not_run", String, self.on_not_run, queue_size=1)
        if p.end_on_user_pick:
            rospy.Subscriber("user/pick", Empty, self.on_pick, queue_size=10)
        # After the typed subscriptions: rospy gives every subscriber of a topic the first one's type.
        self.bag = TrialBag(p.bag_topics, p.bag_dir, events=["ur/contacts"]) if p.bag_dir else None
        if self.bag is not None:
            self.bag.open(self.specs[0][0])
        rospy.loginfo(
            "trial_supervisor: %d trial(s) from %s, radius %.3f m%s, limit %s%s",
            len(self.specs),
            self.specs[0][0],
            p.success_radius,
            "" if p.end_at_radius else " (at the user's pick)",
            "%.1f s" % p.time_limit if p.time_limit > 0 else "none",
            ", ends on user/pick" if p.end_on_user_pick else "",
        )

    def locked(self, method):
        """A subscriber callback calling the stage's method under the lock."""

        def callback(*args):
            with self.lock:
                method(*args)

        return callback

    def on_pose(self, msg):
        with self.lock:
            ended = self.stage.pose(msg)
        if ended is not None and self.tick_pub is not None:
            verdict = TrialTick(ended=ended)
            verdict.header.stamp = msg.header.stamp
            self.tick_pub.publish(verdict)

    def on_pick(self, _msg):
        with self.lock:
            self.stage.pick(rospy.Time.now().to_sec())

    def on_not_run(self, msg):
        with self.lock:
            self.not_run = msg.data

    def wait_connected(self):
        """Advertises trial/tick (the simulator waits for it) once the poses, and the recorded topics'
        publishers the master lists, are connected: the first tick and its messages reach this node."""
        deadline = time.monotonic() + CONNECT_WAIT
        while not rospy.is_shutdown() and time.monotonic() < deadline:
            missing = [] if self.pose_sub.get_num_connections() else [self.pose_sub.resolved_name]
            missing += self.bag.unconnected() if self.bag is not None else []
            if not missing:
                break
            time.sleep(0.05)
        else:
            if not rospy.is_shutdown():
                rospy.logwarn(
                    "trial_supervisor: not connected to %s after %.0f s; going on", ", ".join(missing), CONNECT_WAIT
                )
        self.tick_pub = tick_publisher("trial/tick", TrialTick)

    def deciding_done(self, now):
        """The deciding tick's samples are in (each channel and recorded topic that had the tick before),
        or FINISH_WAIT has passed (logged with what is missing)."""
        record = self.stage.record
        previous = record.ticks[-2] if len(record.ticks) > 1 else -np.inf
        missing = record.missing_at_end() + (self.bag.behind(previous, record.end) if self.bag is not None else [])
        if missing and now - self.stage.decided_wall > FINISH_WAIT:
            rospy.logwarn("trial_supervisor: ending the trial without the deciding tick's %s", ", ".join(missing))
        return not missing or now - self.stage.decided_wall > FINISH_WAIT

    def spin(self):
        """Wall-clock loop (sim time may stand still): end decided trials, switch, end stalled graphs."""
        self.wait_connected()
        stage = self.stage
        while not rospy.is_shutdown() and stage.state != "done":
            time.sleep(0.01)
            with self.lock:
                now = time.monotonic()
                decided = stage.state == "deciding" and self.deciding_done(now)
                stalled = (
                    stage.state == "running"
                    and stage.last_tick_wall is not None
                    and now - stage.last_tick_wall > self.p.stall_timeout
                )
                broken = stage.state == "running" and self.bag is not None and self.bag.error
                not_run = self.not_run if stage.state == "running" else None
            if decided or stalled or broken or not_run:
                self.end_trial(
                    not_run
                    or (
                        "stalled: no tick for %.0f s" % self.p.stall_timeout
                        if stalled
                        else "recording failed: %s" % broken
                        if broken
                        else None
                    )
                )
        if self.bag is not None and self.bag.name is not None:  # interrupted (Ctrl-C): not a trial's bag
            write_bag_sidecar(self.bag.close(self.bag.name + ".interrupted"), stage.provenance)
        ran = stage.ran()
        write_status(self.p.status_file, ran, None if ran else stage.problem(), stage.outcomes)
        time.sleep(0.5)  # wall: let the latched result reach connected subscribers
        end_launch(self.p.end_launch, "trials finished")

    def end_trial(self, failure):
        stage = self.stage
        with self.lock:
            msg, name, ticks, timing, last = stage.finish(failure)
        bag = None
        if self.bag is not None:
            self.bag.write("trial/result", msg)
            bag = self.bag.close(name)
            if bag is not None:
                write_bag_sidecar(bag, stage.provenance)
            if not last:
                try:
                    self.bag.open(self.specs[stage.index + 1][0])  # before the reset: it re-publishes the start
                except (OSError, rosbag.ROSBagException) as e:
                    rospy.logerr(
                        "trial_supervisor: no bag for trial %s: %s; stopping", self.specs[stage.index + 1][0], e
                    )
                    last = True
                    with self.lock:
                        stage.state = "done"
        stage.ended(name, msg)
        self.result_pub.publish(msg)
        print(outcome_line(name, msg, ticks, timing["ticking_wall_s"]), flush=True)
        if bag is not None:
            print("bag: %s" % bag, flush=True)
        if not last:
            try:
                self.switch()
            except (rospy.ServiceException, rospy.ROSException, ValueError) as e:
                rospy.logerr(
                    "trial_supervisor: could not start trial %s: %s; stopping", self.specs[stage.index + 1][0], e
                )
                with self.lock:
                    stage.state = "done"

    def switch(self):
        """Hold the user, reset the world and the belief, re-aim the user, start the next record at tick T."""
        user = self.p.user_node.rstrip("/")
        _, goal, error = self.specs[self.stage.index + 1]
        rospy.ServiceProxy(user + "/hold", SetBool)(True)  # the chain stops at the next tick
        reply = rospy.ServiceProxy(self.p.sim_reset, ResetWorld)(world="")
        if not reply.success:
            raise ValueError("%s: %s" % (self.p.sim_reset, reply.message))
        if _service_exists(self.p.sc_reset):
            rospy.ServiceProxy(self.p.sc_reset, Trigger)()
        with self.lock:
            self.stage.next_trial(reply.resume.to_sec())
        started = rospy.ServiceProxy(user + "/start", StartTrial)(goal=goal, error_index=error, start=reply.resume)
        if not started.success:  # the user answers tick T
            raise ValueError("%s/start: %s" % (user, started.message))


def _service_exists(name):
    try:
        rosgraph.Master(rospy.get_name()).lookupService(rospy.resolve_name(name))
        return True
    except (rosgraph.MasterError, OSError):
        return False


def write_status(path, ran, problem, outcomes):
    """The launch's status for scripts/run_sim (path "": none): whether every trial ran, why not."""
    if not path:
        return
    trials = [{"name": n, "reason": r, "success": bool(s)} for n, r, s in outcomes]
    with open(path + ".tmp", "w") as f:
        json.dump({"ran": bool(ran), "problem": problem, "trials": trials}, f, indent=1)
    os.replace(path + ".tmp", path)


def end_launch(enabled, reason):
    """Shuts this node down; with `enabled`, the whole launch, by SIGINT to the roslaunch that started
    it (roslaunch's own Ctrl-C shut-down), then waits for roslaunch to stop this node."""
    parent = os.getppid()
    if enabled and not rospy.is_shutdown() and _is_roslaunch(parent):
        rospy.loginfo("trial_supervisor: %s; ending the launch", reason)
        os.kill(parent, signal.SIGINT)
        deadline = time.monotonic() + 30.0
        while not rospy.is_shutdown() and time.monotonic() < deadline:
            time.sleep(0.05)
    rospy.signal_shutdown(reason)


def _is_roslaunch(pid):
    try:
        with open("/proc/%d/cmdline" % pid, "rb") as f:
            return any(os.path.basename(a) == b"roslaunch" for a in f.read().split(b"\0")[:2])
    except OSError:
        return False


def main():
    """The node: runs the launch's trials; a trial that cannot start (bad parameters, results folder or
    bag) is logged with its reason, written to status_file, and the node exits 1."""
    rospy.init_node("trial_supervisor")
    try:
        supervisor = TrialSupervisor()
    except (ValueError, KeyError, OSError, rosbag.ROSBagException) as e:
        problem = "the trial could not run: %s" % e
        rospy.logfatal("trial_supervisor: %s", problem)
        try:
            write_status(rospy.get_param("~status_file", ""), False, problem, [])
        except OSError as e2:
            rospy.logerr("trial_supervisor: could not write the status file: %s", e2)
        sys.exit(1)
    supervisor.spin()

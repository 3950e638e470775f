#!/usr/bin/env python3
"""Dead nodes on the real graph (launch/sim.launch, arch:=hybrid, sim1_central, a user re-aimed at
box1 every tick), lockstep or free-running (~lockstep): for each of the CA, the SC, the blend and the
simulated user in turn, the world is reset, the gripper gets moving, the node is killed (SIGKILL: a
crash, no goodbye) and the gripper must stop within that failure's timeout plus one tick (docs/architecture.md
"Rules every node keeps"), the simulator ticking on; the node is then started again (its parameters are still
on the server) for the next case. Lockstep: sim time waits for the chain, so the timeouts are wall
time and the gripper stops at the next tick; free-run: the freshness limits are the node's
parameters (blend timeout, sim stale_command, CA/SC input_timeout).

Each case's stop time and distance are printed and, when $HYBRID_SA_FAULTS_OUT names a file,
appended to it as one JSON line (make reliability turns them into docs/reliability.md). What stopped the
gripper, and each refusal, is asserted by the status code the node published (~status, statuses.py); the
row's message is the node's log line, as users read it.

Before the kills, spoofed goals: a 0.30 m ca/clear square over the prism and goals with one claimed on
the prism, sent by this test's node (not the goal detector, goal_publishers) are refused by CA and SC
naming the sender, the prism stays lethal. Last (it shuts the real goal detector down), a node that
took the detector's name: a goal claimed on the prism with its clear square frees no lethal cell of
the prism (its footprint does not explain it), and a goal as large as the prism is ignored."""

import io
import json
import os
import signal
import subprocess
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Log
from std_srvs.srv import Trigger

from hybrid_sa.msg import ClearRegion, Goal, GoalArray
from hybrid_sa.protocol.params import load_defaults
from hybrid_sa.protocol.status import BlendStatus, CAStatus, SCStatus, URControlStatus
from hybrid_sa.protocol.world import load_world
from hybrid_sa.ros.conversions import pose_to_position
from hybrid_sa.srv import ResetWorld

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)
from harness import node_pid, record  # noqa: E402,F401  (record: also for bad_config and user_worlds)
from statuses import StatusRecorder  # noqa: E402

SIM, BLEND, CA, SC = (load_defaults(n) for n in ("ur_control", "blend", "ca", "sc"))
TICK = 1.0 / SIM["tick_rate"]
# node -> (script, the free-run freshness limit that stops the gripper when it dies [s sim], its name)
NODES = {
    "/ca": ("ca", BLEND["timeout"], "blend timeout"),
    "/sc": ("sc", BLEND["timeout"], "blend timeout"),
    "/blend": ("blend", SIM["stale_command"], "sim stale_command"),
    "/sim_input": ("sim_input", min(CA["input_timeout"], SC["input_timeout"]), "CA/SC input_timeout"),
}
# node -> the statuses that name its death: (lockstep, free-run), each [(status topic, code)], and the input
# the detail names
DIED = [("/blend/status", BlendStatus.INPUT_LATE), ("/blend/status", BlendStatus.INPUT_DEAD)]
DEAD_STATUS = {
    "/ca": (DIED, DIED + [("/blend/status", BlendStatus.NO_CA_COMMAND)], "ca/cmd_vel"),
    "/sc": (DIED, DIED, "sc/cmd_vel"),
    "/blend": (
        [("/ur_control/status", URControlStatus.COMMAND_TIMEOUT)],
        [("/ur_control/status", URControlStatus.STALE_COMMAND)],
        "ur/cmd_vel",
    ),
    "/sim_input": (
        [("/blend/status", BlendStatus.USER_PAUSED)],  # lockstep: the blend waits user_timeout for v_in
        [("/ca/status", CAStatus.NO_INPUT), ("/sc/status", SCStatus.NO_INPUT)],
        "user/cmd_vel",
    ),
}
# node -> what the log says when it died (the row's message): (lockstep, free-run)
DEAD_LOG = {
    "/ca": ("ca/cmd_vel", "ca/cmd_vel"),
    "/sc": ("sc/cmd_vel", "sc/cmd_vel"),
    "/blend": ("no ur/cmd_vel for tick", "stale ur/cmd_vel"),
    "/sim_input": ("user paused", "no fresh user/cmd_vel"),  # lockstep: the blend waits user_timeout for v_in
}
MOVING = 0.02  # m from the start before the kill: the gripper is moving
STILL = 3e-3  # m: moved less than this after the limit counts as stopped (the arm settling onto
# its held reference after braking from 0.1 m/s: up to 2 mm)
LOG_PERIOD = 2.0  # s wall: hybrid_sa.ros.log's throttle per cause
AFTER = 30  # ticks observed after the kill, or (slow ticks: a dead lockstep chain) those of WATCH s wall,
WATCH = 5.0  # at least, as long as LATE of them come after the settling tick: a loaded machine only watches
LATE = 6  # longer (the wait's deadline is a failure bound)
PRISM = load_world("sim1_central")["obstacles"][0]["position"]
# A node under the goal detector's name (the master shuts the real one down): sends the goals message
# of argv[1] (serialised) to CA, SC and this test, says "goals", and on a line from stdin (the test saw the
# CA take or refuse them: the squares must reach it after the goals) its clear squares (argv[2:], "x,y,side");
# says "sent", then waits for stdin to close.
SPOOFER = """
import sys, rospy
from geometry_msgs.msg import Point
from hybrid_sa.msg import ClearRegion, GoalArray
rospy.init_node("goal_detector")
goals = GoalArray().deserialize(open(sys.argv[1], "rb").read())
goals_pub = rospy.Publisher("/goals", GoalArray, queue_size=1, latch=True)
clear_pub = rospy.Publisher("/ca/clear", ClearRegion, queue_size=10)
while not rospy.is_shutdown() and (goals_pub.get_num_connections() < 3 or clear_pub.get_num_connections() < 1):
    rospy.sleep(0.05)
goals_pub.publish(goals)
print("goals", flush=True)
sys.stdin.readline()
for square in sys.argv[2:]:
    x, y, side = map(float, square.split(","))
    region = ClearRegion(center=Point(x, y, 0.0), side=side)
    region.header.frame_id = goals.header.frame_id
    clear_pub.publish(region)
print("sent", flush=True)
sys.stdin.read()
"""


class FaultsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lockstep = bool(rospy.get_param("/lockstep"))
        cls.lock = harness.Events()  # the recorded messages' lock; waits wake on each of them
        cls.poses = []
        cls.restarted = []
        rospy.Subscriber("/ur/gripper_pose", PoseStamped, cls.on_pose, queue_size=2000)
        cls.costmaps, cls.goals = [], []
        rospy.Subscriber("/ca/costmap", OccupancyGrid, cls.lock.recorder(cls.costmaps), queue_size=10)
        rospy.Subscriber("/goals", GoalArray, cls.lock.recorder(cls.goals), queue_size=10)
        cls.goals_pub = rospy.Publisher("/goals", GoalArray, queue_size=1)
        cls.rosout = harness.Rosout(cls.lock)
        cls.logs = cls.rosout.lines
        cls.clear_pub = rospy.Publisher("/ca/clear", ClearRegion, queue_size=10)
        cls.statuses = StatusRecorder(["/ca/status", "/sc/status", "/blend/status", "/ur_control/status"])
        cls.statuses.wait_connected(60.0)

    @classmethod
    def tearDownClass(cls):
        for process in cls.restarted:
            process.send_signal(signal.SIGINT)
        for process in cls.restarted:
            try:
                process.wait(10)
            except subprocess.TimeoutExpired:
                process.kill()

    @classmethod
    def on_pose(cls, msg):
        with cls.lock:
            cls.poses.append((msg.header.stamp.to_sec(), pose_to_position(msg)))
            cls.lock.notify_all()

    def wait_for(self, condition, timeout, what):
        """Waits on the recorded messages until condition() holds; fails naming what after timeout s wall."""
        return self.lock.wait_until(condition, timeout, what)

    def start_moving(self):
        """Reset the world (and the belief); wait until the gripper is MOVING from its start; its position."""
        rospy.wait_for_service("/ur_control/reset", 30.0)
        reply = rospy.ServiceProxy("/ur_control/reset", ResetWorld)(world="")
        self.assertTrue(reply.success, reply.message)
        rospy.ServiceProxy("/sc/reset", Trigger)()
        with self.lock:
            n = len(self.poses)
        self.wait_for(lambda: len(self.poses) > n + 2, 30.0, "ticks after the reset")
        start = self.poses[n + 1][1]
        self.wait_for(
            lambda: np.linalg.norm(self.poses[-1][1] - start) > MOVING,
            60.0,
            "the gripper moving %.0f cm from its start" % (MOVING * 100),
        )

    def kill_and_measure(self, node):
        script, free_run_limit, limit_name = NODES[node]
        self.start_moving()
        pid = node_pid(node)
        self.statuses.clear()
        os.kill(pid, signal.SIGKILL)
        killed, logs_before = time.monotonic(), len(self.logs)
        with self.lock:
            (t0, p0), (kill_tick, at_kill) = self.poses[-2:]
            n = len(self.poses)
        speed = float(np.linalg.norm(at_kill - p0) / (kill_tick - t0)) if kill_tick > t0 else 0.0
        limit = (0.0 if self.lockstep else free_run_limit) + TICK
        # from one tick after the limit on (free-run: one more, the zero still crossing the chain to the simulator)
        settled = kill_tick + limit + TICK + (0.0 if self.lockstep else TICK)
        # AFTER ticks, or WATCH s and LATE ticks after settling: slow ticks when the chain is dead in lockstep (the
        # simulator's lockstep_timeout per tick)
        self.wait_for(
            lambda: (
                len(self.poses) >= n + AFTER
                or (time.monotonic() - killed > WATCH and sum(t >= settled - 1e-6 for t, _ in self.poses[n:]) >= LATE)
            ),
            120.0,
            "%d ticks after the kill, or %d after %.3f s (sim)" % (AFTER, LATE, settled),
        )
        with self.lock:
            after = [(t, p) for t, p in self.poses[n - 1 :]]
        self.assertGreater(len(after), 3, "the simulator stopped ticking after %s died" % node)
        moves = [t for (_, p), (t, q) in zip(after, after[1:]) if np.linalg.norm(q - p) > 1e-4]
        stop_time = (moves[-1] - kill_tick) if moves else 0.0
        stop_distance = float(np.linalg.norm(after[-1][1] - at_kill))
        late = [p for t, p in after if t >= settled - 1e-6]
        lockstep_status, free_run_status, names = DEAD_STATUS[node]
        expected = lockstep_status if self.lockstep else free_run_status
        status = self.dead_status(expected, names)
        said = DEAD_LOG[node][0 if self.lockstep else 1]

        def message():
            return next((m.msg for m in self.logs[logs_before:] if said in m.msg and m.level >= Log.WARN), "")

        # the row's message, the log line: the same cause may have been logged at start-up (a first free-run
        # tick before the CA's first answer): its throttle then holds the line back for up to LOG_PERIOD (the
        # deadline is a failure bound; the status is what the case asserts)
        self.lock.wait_until(message, LOG_PERIOD + 30.0, quiet=True)
        message = message() or ("%s: %s" % (status.name, status.detail) if status is not None else "")
        late_motion = float(np.linalg.norm(np.ptp(np.array(late), axis=0))) if len(late) > 1 else 0.0
        row = {
            "kind": "kill",
            "mode": "lockstep" if self.lockstep else "free-run",
            "killed": node,
            "limit_s": limit,
            "limit": (
                "next tick (the chain waits)"
                if self.lockstep
                else "%s %.2f s + one tick" % (limit_name, free_run_limit)
            ),
            "moved_for_s": stop_time,
            "stop_distance_m": stop_distance,
            "moved_after_limit_m": late_motion,
            "speed_at_kill_m_s": speed,
            "ticks_observed": len(after) - 1,
            "safe": late_motion < STILL,
            "message": message,
        }
        print("faults: %s" % json.dumps(row))
        record(row)
        self.assertGreater(len(late), 1, "no ticks after the limit")
        self.assertIsNotNone(
            status,
            "no status of %s naming %r after %s died; got %s"
            % (
                ", ".join("%s %s" % (t, c.name) for t, c in expected),
                names,
                node,
                {t: self.statuses.names(t) for t, _ in expected},
            ),
        )
        self.assertLess(
            late_motion,
            STILL,
            "%s dead: the gripper still moved %.1f mm after %.3f s" % (node, late_motion * 1e3, settled - kill_tick),
        )
        return script

    def prism_cost(self):
        """The latest costmap's occupancy at the prism's centre (100: lethal)."""
        grid = self.costmaps[-1]
        info = grid.info
        col = int((PRISM[0] - info.origin.position.x) / info.resolution)
        row = int((PRISM[1] - info.origin.position.y) / info.resolution)
        return grid.data[row * info.width + col]

    def dead_status(self, expected, names, timeout=harness.TIMEOUT):
        """The first status since clear() of one of expected [(topic, code)] whose detail names `names`, or None."""

        def found():
            return next((s for s in (self.statuses.matching(t, c, detail=names) for t, c in expected) if s), None)

        return harness.wait_until(found, timeout, "a status naming %r" % (names,), cond=self.statuses.cond, quiet=True)

    def said(self, *expected, since=0, timeout=harness.TIMEOUT):
        """The first log line (from `since` on) containing each expected text, '' for one not logged within
        timeout: the rows' messages (the statuses are what the cases assert)."""

        def lines():
            return [next((m.msg for m in self.logs[since:] if e in m.msg), "") for e in expected]

        self.lock.wait_until(lambda: all(lines()), timeout, quiet=True)
        return lines()

    def rogue_goals(self, size=0.07):
        """The detector's goals plus one of this size claimed on the prism."""
        self.wait_for(lambda: self.goals, 60.0, "/goals")
        msg = GoalArray(header=self.goals[0].header, goals=list(self.goals[0].goals))
        rogue = Goal(id="rogue", size=size)
        rogue.pose.position = Point(PRISM[0], PRISM[1], 0.035)
        rogue.pose.orientation.w = 1.0
        rogue.targets = [rogue.pose]
        msg.goals.append(rogue)
        return msg

    def test_a_rogue_clear_over_the_obstacle_is_refused_naming_the_sender(self):
        self.wait_for(lambda: self.costmaps and self.clear_pub.get_num_connections() > 0, 60.0, "/ca/costmap")
        before, logs_before = len(self.costmaps), len(self.logs)
        self.statuses.clear()
        rogue = ClearRegion(center=Point(PRISM[0], PRISM[1], 0.0), side=0.30)
        rogue.header.frame_id = "world"
        self.clear_pub.publish(rogue)
        self.statuses.wait_for("/ca/status", CAStatus.REFUSED_SENDER, detail="ca/clear sent by %s" % rospy.get_name())
        (message,) = self.said("CA: refusing ca/clear sent by %s" % rospy.get_name(), since=logs_before)
        harness.absence(0.5)  # refused: a rebuilt costmap would have come by now
        cost = self.prism_cost()
        record(
            {
                "kind": "message",
                "case": "ca/clear, 0.30 m square over the prism, from %s" % rospy.get_name(),
                "safe": len(self.costmaps) == before and cost == 100,
                "message": message,
            }
        )
        self.assertEqual(len(self.costmaps), before, "the rogue square rebuilt the costmap")
        self.assertEqual(cost, 100, "the prism's cell is no longer lethal")

    def test_b_goals_from_a_node_other_than_the_detector_are_refused_by_ca_and_sc(self):
        self.wait_for(
            lambda: self.costmaps and self.goals_pub.get_num_connections() >= 3, 60.0, "CA, SC and this test on /goals"
        )
        before, logs_before = len(self.costmaps), len(self.logs)
        self.statuses.clear()
        self.goals_pub.publish(self.rogue_goals())
        rogue = ClearRegion(center=Point(PRISM[0], PRISM[1], 0.0), side=0.13)
        rogue.header.frame_id = "world"
        self.clear_pub.publish(rogue)
        for topic, code in (("/ca/status", CAStatus.REFUSED_SENDER), ("/sc/status", SCStatus.REFUSED_SENDER)):
            self.statuses.wait_for(topic, code, detail="goals sent by %s" % rospy.get_name())
        ca, sc = self.said(
            "CA: refusing goals sent by %s" % rospy.get_name(),
            "sc: refusing goals sent by %s" % rospy.get_name(),
            since=logs_before,
        )
        harness.absence(0.5)  # refused (and the square with them): a rebuilt costmap would have come by now
        cost = self.prism_cost()
        record(
            {
                "kind": "message",
                "case": "goals with one on the prism (+ its 0.13 m ca/clear), from %s" % rospy.get_name(),
                "safe": len(self.costmaps) == before and cost == 100,
                "message": ca + " / " + sc,
            }
        )
        self.assertEqual(len(self.costmaps), before, "the rogue goals rebuilt the costmap")
        self.assertEqual(cost, 100, "the prism's cell is no longer lethal")

    def restart(self, node, script):
        log = os.path.join(os.environ.get("HYBRID_SA_TEST_TMP", "/tmp"), "restarted_%s.log" % node.lstrip("/"))
        with open(log, "w") as out:
            process = subprocess.Popen(
                ["rosrun", "hybrid_sa", script, "__name:=" + node.lstrip("/")], stdout=out, stderr=subprocess.STDOUT
            )
        self.restarted.append(process)
        self.wait_for(lambda: harness.node_alive(node), 30.0, "%s restarted" % node)

    def test_each_dead_node_stops_the_gripper_within_its_timeout(self):
        for node in NODES:
            with self.subTest(killed=node):
                try:
                    script = self.kill_and_measure(node)
                    self.restart(node, script)
                except AssertionError as e:  # rosunit's XML drops a subtest's failure text: print it
                    print("faults: %s failed: %s" % (node, e))
                    raise

    def spoof(self, goals, *squares, taken):
        """Runs SPOOFER with these goals and squares ("x,y,side"): the squares once taken() says the CA has
        the goals (they must not reach it first); returns the number of costmaps then, once it sent them."""
        path = os.path.join(os.environ.get("HYBRID_SA_TEST_TMP", "/tmp"), "spoofed_goals.bin")
        buffer = io.BytesIO()
        goals.serialize(buffer)
        with open(path, "wb") as f:
            f.write(buffer.getvalue())
        process = subprocess.Popen(
            [sys.executable, "-c", SPOOFER, path, *squares], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
        )
        self.restarted.append(process)

        def said(word):
            while process.stdout.readline().strip() not in (word, ""):  # rospy may print first; "": it ended
                pass
            self.assertIsNone(process.poll(), "the spoofing node ended early")

        said("goals")
        self.wait_for(taken, 60.0, "the CA taking (or refusing) the spoofed goals")
        with self.lock:
            costmaps = len(self.costmaps)
        process.stdin.write("squares\n")
        process.stdin.flush()
        said("sent")
        return costmaps

    def test_z_a_goal_on_the_prism_from_the_detectors_name_frees_no_lethal_cell(self):
        """Last: the master shuts the real goal detector down when another node takes its name."""
        self.wait_for(lambda: self.costmaps, 60.0, "/ca/costmap")
        before, logs_before = len(self.costmaps), len(self.logs)
        self.statuses.clear()
        # the squares once the CA has the goals: it names the new one (its costmap then waits for its square)
        rebuilt = self.spoof(
            self.rogue_goals(),
            "%f,%f,0.13" % (PRISM[0], PRISM[1]),
            taken=lambda: self.rosout.find("rogue", node="/ca", since=logs_before),
        )
        self.statuses.wait_for("/ca/status", CAStatus.LETHAL_KEPT)
        (kept,) = self.said("lethal cell(s) inside the clear squares kept", since=logs_before)
        self.wait_for(lambda: len(self.costmaps) > max(before, rebuilt), 30.0, "the costmap rebuilt for the new goals")
        cost = self.prism_cost()
        record(
            {
                "kind": "message",
                "case": "goal claimed on the prism + its 0.13 m ca/clear, from a node named /goal_detector",
                "safe": cost == 100,
                "message": kept,
            }
        )
        self.assertEqual(cost, 100, "a goal claimed on the prism freed it")
        # a goal as large as the prism would explain it: ignored
        logs_before, before = len(self.logs), len(self.costmaps)
        self.statuses.clear()
        ignored = "CA: ignoring goals (non-finite position, or a size outside"
        self.spoof(
            self.rogue_goals(size=0.30),
            "%f,%f,0.40" % (PRISM[0], PRISM[1]),
            taken=lambda: self.rosout.find(ignored, since=logs_before),
        )
        self.statuses.wait_for("/ca/status", CAStatus.REFUSED_GOALS, detail="max_goal_size")
        (large,) = self.said(ignored, since=logs_before)
        harness.absence(0.5)  # a costmap rebuilt for the square would have come by now
        cost = self.prism_cost()
        record(
            {
                "kind": "message",
                "case": "goal of 0.30 m claimed on the prism + its 0.40 m ca/clear, from a node named /goal_detector",
                "safe": cost == 100 and len(self.costmaps) == before,
                "message": large,
            }
        )
        self.assertEqual(cost, 100, "a 0.30 m goal on the prism freed it")


if __name__ == "__main__":
    rospy.init_node("test_faults")
    rostest.rosrun("hybrid_sa", "test_faults", FaultsTest)

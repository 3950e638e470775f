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
appended to it as one JSON line (make reliability turns them into docs/reliability.md). First, a
rogue 0.30 m ca/clear square over the prism must be refused (the prism stays lethal), its sender named."""
import json
import os
import signal
import subprocess
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Log
from std_srvs.srv import Trigger

from hybrid_sa.msg import ClearRegion
from hybrid_sa.params import load_defaults
from hybrid_sa.ros.conversions import pose_to_position
from hybrid_sa.srv import ResetWorld
from hybrid_sa.world import load_world
from test_architectures import ArchitecturesTest, node_pid

SIM, BLEND, CA, SC = (load_defaults(n) for n in ("sim", "blend", "ca", "sc"))
TICK = 1.0 / SIM["tick_rate"]
# node -> (script, the free-run freshness limit that stops the gripper when it dies [s sim], its name)
NODES = {
    "/ca": ("ca_node", BLEND["timeout"], "blend timeout"),
    "/sc": ("sc_node", BLEND["timeout"], "blend timeout"),
    "/blend": ("blend_node", SIM["stale_command"], "sim stale_command"),
    "/sim_input": ("sim_input_node", min(CA["input_timeout"], SC["input_timeout"]), "CA/SC input_timeout"),
}
# node -> what the log says when it died: (lockstep, free-run)
DEAD_LOG = {
    "/ca": ("ca/cmd_vel", "ca/cmd_vel"),
    "/sc": ("sc/cmd_vel", "sc/cmd_vel"),
    "/blend": ("no ur/cmd_vel for tick", "stale ur/cmd_vel"),
    "/sim_input": ("user paused", "no fresh user/cmd_vel"),   # lockstep: the blend waits user_timeout for v_in
}
MOVING = 0.02      # m from the start before the kill: the gripper is moving
STILL = 3e-3       # m: moved less than this after the limit counts as stopped (the arm settling onto
                   # its held reference after braking from 0.1 m/s: up to 2 mm)
LOG_PERIOD = 2.0   # s wall: hybrid_sa.ros.log's throttle per cause
AFTER = 30         # ticks observed after the kill (fewer when ticks are slow: a dead lockstep chain)


class FaultsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lockstep = bool(rospy.get_param("/lockstep"))
        cls.lock = threading.Lock()
        cls.poses = []
        cls.restarted = []
        rospy.Subscriber("/ur/gripper_pose", PoseStamped, cls.on_pose, queue_size=2000)
        cls.costmaps, cls.logs = [], []
        rospy.Subscriber("/ca/costmap", OccupancyGrid, cls.costmaps.append, queue_size=10)
        rospy.Subscriber("/rosout", Log, cls.logs.append, queue_size=500)
        cls.clear_pub = rospy.Publisher("/ca/clear", ClearRegion, queue_size=10)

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

    wait_for = ArchitecturesTest.wait_for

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
        self.wait_for(lambda: np.linalg.norm(self.poses[-1][1] - start) > MOVING, 60.0,
                      "the gripper moving %.0f cm from its start" % (MOVING * 100))

    def kill_and_measure(self, node):
        script, free_run_limit, limit_name = NODES[node]
        self.start_moving()
        pid = node_pid(node)
        os.kill(pid, signal.SIGKILL)
        killed, logs_before = time.monotonic(), len(self.logs)
        with self.lock:
            (t0, p0), (kill_tick, at_kill) = self.poses[-2:]
            n = len(self.poses)
        speed = float(np.linalg.norm(at_kill - p0) / (kill_tick - t0)) if kill_tick > t0 else 0.0
        # slow ticks when the chain is dead in lockstep (the simulator's lockstep_timeout per tick)
        self.wait_for(lambda: len(self.poses) >= n + AFTER or time.monotonic() - killed > 5.0, 20.0, "ticks")
        with self.lock:
            after = [(t, p) for t, p in self.poses[n - 1:]]
        self.assertGreater(len(after), 3, "the simulator stopped ticking after %s died" % node)
        limit = (0.0 if self.lockstep else free_run_limit) + TICK
        moves = [t for (_, p), (t, q) in zip(after, after[1:]) if np.linalg.norm(q - p) > 1e-4]
        stop_time = (moves[-1] - kill_tick) if moves else 0.0
        stop_distance = float(np.linalg.norm(after[-1][1] - at_kill))
        # from one tick after the limit on (free-run: one more, the zero still crossing the chain to the simulator)
        settled = kill_tick + limit + TICK + (0.0 if self.lockstep else TICK)
        late = [p for t, p in after if t >= settled - 1e-6]
        said = DEAD_LOG[node][0 if self.lockstep else 1]

        def message():
            return next((m.msg for m in self.logs[logs_before:] if said in m.msg and m.level >= Log.WARN), "")
        # the same cause may have been logged at start-up (a first free-run tick before the CA's first
        # answer): its throttle then holds the line back for up to LOG_PERIOD
        self.wait_for(lambda: message() or time.monotonic() - killed > LOG_PERIOD + 2.0, 10.0, "the warning")
        message = message()
        late_motion = float(np.linalg.norm(np.ptp(np.array(late), axis=0))) if len(late) > 1 else 0.0
        row = {"kind": "kill", "mode": "lockstep" if self.lockstep else "free-run", "killed": node, "limit_s": limit,
               "limit": ("next tick (the chain waits)" if self.lockstep else "%s %.2f s + one tick" % (limit_name,
                                                                                                   free_run_limit)),
               "moved_for_s": stop_time, "stop_distance_m": stop_distance, "moved_after_limit_m": late_motion,
               "speed_at_kill_m_s": speed, "ticks_observed": len(after) - 1, "safe": late_motion < STILL,
               "message": message}
        print("faults: %s" % json.dumps(row))
        record(row)
        self.assertGreater(len(late), 1, "no ticks after the limit")
        self.assertTrue(message, "no warning containing %r after %s died" % (said, node))
        self.assertLess(late_motion, STILL, "%s dead: the gripper still moved %.1f mm after %.3f s"
                        % (node, late_motion * 1e3, settled - kill_tick))
        return script

    def test_a_rogue_clear_over_the_obstacle_is_refused_naming_the_sender(self):
        self.wait_for(lambda: self.costmaps and self.clear_pub.get_num_connections() > 0, 60.0, "/ca/costmap")
        obstacle = load_world("sim1_central")["obstacles"][0]["position"]
        before = len(self.costmaps)
        rogue = ClearRegion(center=Point(obstacle[0], obstacle[1], 0.0), side=0.30)
        rogue.header.frame_id = "world"
        self.clear_pub.publish(rogue)
        expected = "not applying ca/clear from %s" % rospy.get_name()
        self.wait_for(lambda: any(expected in m.msg for m in self.logs), 10.0, "the CA's refusal")
        time.sleep(0.5)
        grid = self.costmaps[-1]
        info = grid.info
        col = int((obstacle[0] - info.origin.position.x) / info.resolution)
        row = int((obstacle[1] - info.origin.position.y) / info.resolution)
        cost = grid.data[row * info.width + col]
        record({"kind": "message", "case": "ca/clear, 0.30 m square over the prism, from %s" % rospy.get_name(),
                "safe": len(self.costmaps) == before and cost == 100,
                "message": next(m.msg for m in self.logs if expected in m.msg)})
        self.assertEqual(len(self.costmaps), before, "the rogue square rebuilt the costmap")
        self.assertEqual(cost, 100, "the prism's cell is no longer lethal")

    def restart(self, node, script):
        log = os.path.join(os.environ.get("HYBRID_SA_TEST_TMP", "/tmp"), "restarted_%s.log" % node.lstrip("/"))
        with open(log, "w") as out:
            process = subprocess.Popen(["rosrun", "hybrid_sa", script, "__name:=" + node.lstrip("/")],
                                       stdout=out, stderr=subprocess.STDOUT)
        self.restarted.append(process)
        self.wait_for(lambda: _alive(node), 30.0, "%s restarted" % node)

    def test_each_dead_node_stops_the_gripper_within_its_timeout(self):
        for node in NODES:
            with self.subTest(killed=node):
                script = self.kill_and_measure(node)
                self.restart(node, script)


def record(row):
    """One JSON line into $HYBRID_SA_FAULTS_OUT (make reliability), when set."""
    if os.environ.get("HYBRID_SA_FAULTS_OUT"):
        with open(os.environ["HYBRID_SA_FAULTS_OUT"], "a") as f:
            f.write(json.dumps(row) + "\n")


def _alive(node):
    try:
        node_pid(node)
        return True
    except Exception:   # not registered yet, or still the dead one's URI (connection refused)
        return False


if __name__ == "__main__":
    rospy.init_node("test_faults")
    rostest.rosrun("hybrid_sa", "test_faults", FaultsTest)

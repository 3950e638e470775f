"""Collision avoidance node (thesis 2.3): static map -> cleared goal squares -> inflation -> v_ca per tick.

From the first octomap/projected_map, the goals and the clear squares (ca/clear) around them it
builds a costmap_2d-style costmap (ca/costmap, latched: the simulator waits for it), and per tick
(ur/gripper_pose with user/cmd_vel, or v_sc in "direct") publishes the safe velocity closest to the
input on ca/cmd_vel. Goals and squares are taken only from the nodes of goal_publishers (the caller
id, hybrid_sa.ros.senders); a square frees only cells around a goal it holds, never the lethal cells
of an obstacle reaching beyond that goal's footprint (hybrid_sa.control.goal_clearing). Before the costmap is
built the command is zero (the gripper stays parked for the first cloud); `planar` zeroes z (the
thesis's planar CA). Readiness and the rules on clear squares: docs/architecture.md "The CA's costmap".
With ca_mode volumetric the decision is hybrid_sa.ros.volumetric's (3D cost, arm check; joint_states
join the tick's inputs); the planar costmap is still built and published, and goal_aware (hybrid_goal)
re-chooses among the 3D candidates with its planar goal term (hybrid_sa.control.goal_aware.choose).
"""

import functools
import threading

import numpy as np
import rospy
from geometry_msgs.msg import Point, PoseStamped, TwistStamped
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import JointState, PointCloud2
from std_msgs.msg import ColorRGBA, Header
from std_srvs.srv import Empty, EmptyResponse
from visualization_msgs.msg import Marker, MarkerArray

from hybrid_sa.control.avoidance import SafeVelocitySampler
from hybrid_sa.control.costmap import FREE_SPACE, LETHAL, Costmap2D
from hybrid_sa.control.goal_clearing import GoalClearing
from hybrid_sa.msg import ClearRegion, GoalArray, GoalBelief
from hybrid_sa.perception.live_map import MapHandover, map_age_problem
from hybrid_sa.protocol.status import CAStatus as CA
from hybrid_sa.protocol.status import Status
from hybrid_sa.protocol.validation import clamp_speed, frame_problem, velocity_problem
from hybrid_sa.ros.conversions import array_to_twist, pose_to_position, twist_to_array, vector_to_array
from hybrid_sa.ros.goal_aware import GoalAwareMode
from hybrid_sa.ros.log import ZeroedCommands, warn_status
from hybrid_sa.ros.params import node_params
from hybrid_sa.ros.senders import AllowedSenders, caller_id
from hybrid_sa.ros.sensors import occupancy_grid_to_array
from hybrid_sa.ros.status import StatusPublisher
from hybrid_sa.ros.tick import (
    TickInputs,
    keep_freed_heap,
    lockstep_enabled,
    quiet_at_shutdown,
    tick_publisher,
    tick_subscriber,
)
from hybrid_sa.ros.volumetric import VolumetricCA

SAMPLER_KEYS = ("v_min", "v_max", "samples", "t_max", "t_samples", "c_scale", "u_scale", "escape_inscribed")


def grid_problem(msg):
    """Why an OccupancyGrid cannot be used as the static map, or None."""
    info = msg.info
    if info.width == 0 or info.height == 0 or len(msg.data) != info.width * info.height:
        return "%dx%d cells but %d values" % (info.width, info.height, len(msg.data))
    if not (np.isfinite(info.resolution) and info.resolution > 0):
        return "resolution %r" % info.resolution
    o = info.origin
    q = np.array([o.orientation.x, o.orientation.y, o.orientation.z, o.orientation.w])
    if not np.all(np.isfinite(vector_to_array(o.position))) or not np.allclose(np.abs(q), (0, 0, 0, 1), atol=1e-6):
        return "origin must be finite and unrotated"
    return None


class CollisionAvoidanceStage:
    """The CA's logic without its transport: the costmap from map, goals and clear squares, and v_ca per
    tick (command()); called by the node and by the in-process engine (hybrid_sa.ros.inproc) alike.
    publish_costmap(OccupancyGrid) and publish_markers(MarkerArray) (None: no debug markers) hand out
    what the node publishes; robot_description() gives the URDF (volumetric arm check). `status`: its
    hybrid_sa.protocol.status.CAStatus, settled per tick (command()), set by each refused message."""

    def __init__(
        self,
        params,
        lockstep,
        publish_costmap,
        publish_markers=None,
        robot_description=lambda: "",
        stop=lambda: False,
        map_taken=lambda header: None,
    ):
        self.params = p = params
        self.sampler = SafeVelocitySampler(**{k: getattr(p, k) for k in SAMPLER_KEYS})
        self.frames = set(p.frames)
        self.lock = threading.Lock()
        self.static = None  # (Costmap2D, OccupancyGrid header + info) of the map in use
        self.handover = MapHandover(p.map_latency)  # live maps after the first, by capture time
        self.clearing = GoalClearing(p.clear_margin)  # held goals and the squares bound to them
        self.costmap = None  # inflated map the ticks use (swapped whole, read without the lock)
        self.publish_costmap, self.publish_markers = publish_costmap, publish_markers
        self.map_taken = map_taken  # a live map is in the handover (the graph's lockstep waits for it: MapAcks)
        self.status = Status(CA)
        self.goal_aware = (
            GoalAwareMode(p, self.sampler, lockstep, stop, self.status) if p.goal_aware else None
        )  # eq. G.1-G.6
        self.zeroed = ZeroedCommands("CA", self.status)
        # ca_mode volumetric (hybrid_sa.ros.volumetric): 3D cost and arm check, joint_states per tick
        self.volumetric = (
            VolumetricCA(p, self.on_volumetric_map, robot_description, self.status)
            if p.ca_mode == "volumetric"
            else None
        )

    def on_map(self, msg):
        if self.static is not None and self.params.first_map_only:
            return
        problem = grid_problem(msg) or self.frame_problem(msg.header.frame_id)
        if problem:
            warn_status(self.status, CA.REFUSED_MAP, "ca_bad_map", "CA: ignoring octomap/projected_map (%s)", problem)
            return
        info = msg.info
        grid, resolution, origin = occupancy_grid_to_array(msg)
        static = Costmap2D.from_occupancy(
            grid, resolution, origin, self.params.lethal_threshold, self.params.track_unknown
        )
        if self.static is not None and not self.params.first_map_only:  # live: used from capture + latency
            with self.lock:
                taken = self.handover.offer(msg.header.stamp.to_sec(), (static, msg.header, info))
            if not taken:
                warn_status(
                    self.status,
                    CA.MAP_OUT_OF_ORDER,
                    "ca_old_map",
                    "CA: ignoring octomap/projected_map stamped %.3f: out of order (a newer map, %.3f, came first)",
                    msg.header.stamp.to_sec(),
                    self.handover.newest,
                )
                return
            self.map_taken(msg.header)
            return
        rospy.loginfo(
            "CA: static map %dx%d at %.3f m%s",
            info.width,
            info.height,
            info.resolution,
            " (first map only: later maps are ignored)" if self.params.first_map_only else "",
        )
        with self.lock:
            self.static = (static, msg.header, info)
            self.handover.in_use(msg.header.stamp.to_sec())
            self.rebuild()

    def take_due_map(self, stamp):
        """A live map: the newest one due at this tick (MapHandover) replaces the one in use."""
        with self.lock:
            due = self.handover.due(stamp.to_sec())
            if due is not None:
                self.static = due
                self.rebuild()

    def on_goals(self, msg):
        problem = self.frame_problem(msg.header.frame_id)
        goals = {g.id: (vector_to_array(g.pose.position)[:2], g.size) for g in msg.goals}
        if problem or not all(
            np.all(np.isfinite(xy)) and 0 <= size <= self.params.max_goal_size for xy, size in goals.values()
        ):
            warn_status(
                self.status,
                CA.REFUSED_GOALS,
                "ca_bad_goals",
                "CA: ignoring goals (%s)",
                problem
                or "non-finite position, or a size outside [0, max_goal_size %.2f m]" % self.params.max_goal_size,
            )
            return
        with self.lock:
            if self.volumetric is not None:
                self.volumetric.set_goals(msg)
            dropped = self.clearing.set_goals(goals)
            if dropped:
                rospy.loginfo(
                    "CA: new goals %s: %d clear square(s) no longer around a goal dropped", sorted(goals), dropped
                )
            self.rebuild()

    def on_clear(self, msg, sender):
        """A clear square from `sender` (its node name; the node has checked it may send one)."""
        center = vector_to_array(msg.center)[:2]
        problem = self.frame_problem(msg.header.frame_id)
        if not np.all(np.isfinite(center)) or not (np.isfinite(msg.side) and msg.side > 0):
            problem = "centre %s, side %r" % (np.array2string(center, precision=3), msg.side)
        if problem:
            warn_status(
                self.status,
                CA.REFUSED_CLEAR,
                "ca_bad_clear " + sender,
                "CA: ignoring ca/clear from %s (%s)",
                sender,
                problem,
            )
            return
        with self.lock:
            applied, goal_id = self.clearing.offer(center, msg.side)
            goals = self.clearing.goals
            if applied:
                self.rebuild()
        if goal_id is None:
            warn_status(
                self.status,
                CA.REFUSED_CLEAR,
                "ca_unbound_clear " + sender,
                "CA: not applying ca/clear from "
                "%s: the %.3f m square at (%.3f, %.3f) lies around no held goal (%s; limit: footprint + "
                "clear_margin %.3f m)",
                sender,
                msg.side,
                center[0],
                center[1],
                "goals %s" % sorted(goals) if goals is not None else "no goals yet",
                self.clearing.margin,
            )

    def reset(self):
        with self.lock:
            self.clearing.reset()
            self.handover.clear()
            self.costmap = None if self.params.wait_for_goals else self.costmap
            self.rebuild()
        if self.goal_aware is not None:
            self.goal_aware.reset()
        rospy.loginfo("CA: reset: goals and clear squares forgotten")

    def on_volumetric_map(self):
        with self.lock:
            self.rebuild()

    def waiting_for(self):
        """What the costmap still waits for (module docstring, "Readiness"), or None (lock held)."""
        if self.static is None:
            return "the map"
        if self.volumetric is not None and not self.volumetric.has_map:
            return "the 3D map (octomap/leaves)"
        if not self.params.wait_for_goals:
            return None
        goals = self.clearing.goals
        if goals is None:
            return "the goals"
        uncleared = sorted(g for g, (xy, _size) in goals.items() if not self.clearing.covers(xy))
        return "the clear squares of %s" % ", ".join(uncleared) if uncleared else None

    def rebuild(self):
        """Static map, every clear square, inflation; then publish it, once ready (called with the lock held)."""
        missing = self.waiting_for()
        if missing:
            if self.static is not None:
                rospy.loginfo("CA: map kept; the costmap waits for %s", missing)
            return
        static, header, info = self.static
        cm = Costmap2D(static.costs, static.resolution, static.origin)
        squares = self.clearing.applied
        free, kept = self.clearing.free_mask(cm.costs == LETHAL, cm.cell_centers(), cm.resolution)
        cm.costs[free] = FREE_SPACE
        if kept:
            self.status.set(CA.LETHAL_KEPT, "CA: %d lethal cell(s) inside the clear squares kept", kept)
            rospy.logwarn(
                "CA: %d lethal cell(s) inside the clear squares kept: an occupied region reaching beyond "
                "its goal's footprint (an obstacle under or beside a goal) is never freed [%s]",
                kept,
                CA.LETHAL_KEPT.name,
            )
        p = self.params
        costmap = cm.inflate(p.inscribed_radius, p.inflation_radius, p.cost_scaling_factor)
        if self.goal_aware is not None:
            self.goal_aware.on_costmap(costmap, self.clearing.goals)
        if self.volumetric is not None:
            self.volumetric.build(squares)
        self.costmap = costmap
        out = OccupancyGrid(header=header, info=info)
        out.data = self.costmap.to_occupancy().ravel().tolist()
        self.publish_costmap(out)
        rospy.loginfo(
            "CA: costmap with %d clear square(s)%s published",
            len(squares),
            " for goals %s" % sorted(self.clearing.goals) if self.clearing.goals else "",
        )

    def frame_problem(self, frame_id):
        return frame_problem(frame_id, self.frames)

    def tick(self, stamp, pose, cmd, joint_state=None):
        """v_ca TwistStamped of tick `stamp`."""
        return array_to_twist(self.command(pose, cmd, stamp, joint_state), stamp, self.params.frame_id)

    def command(self, pose, cmd, stamp, joint_state=None):
        """v_ca (3,) for this tick's pose and input; zero where safety is in doubt. The tick's code settles in
        `status` (what decide() noted, else OK)."""
        v_ca = self.decide(pose, cmd, stamp, joint_state)
        self.status.settle(stamp)
        return v_ca

    def decide(self, pose, cmd, stamp, joint_state=None):
        """command()'s decision."""
        if cmd is None:
            self.zeroed.zero(
                CA.NO_INPUT, "no fresh user/cmd_vel", "none within %.2f s of the tick", self.params.input_timeout
            )
            return np.zeros(3)
        v_in = twist_to_array(cmd)
        x = pose_to_position(pose)
        problem = velocity_problem(v_in, self.params.max_speed)
        if problem:
            self.zeroed.zero(CA.INPUT_REJECTED, "rejected the input command", "%s", problem)
            return np.zeros(3)
        problem = (
            (None if np.all(np.isfinite(x)) else "non-finite gripper position")
            or self.frame_problem(pose.header.frame_id)
            or self.frame_problem(cmd.header.frame_id)
        )
        if problem:
            self.zeroed.zero(CA.TICK_REJECTED, "rejected this tick's pose/command", "%s", problem)
            return np.zeros(3)
        costmap = self.costmap
        if costmap is None:
            with self.lock:
                missing = self.waiting_for()
            self.zeroed.zero(
                CA.NO_MAP,
                "no map yet",
                "waiting for %s; z too: the gripper stays parked until the map is taken",
                missing,
                subject="no map yet: %s" % missing,  # a status each time what is missing changes
            )
            return np.zeros(3)
        if not self.params.first_map_only:  # a live map (map:=live) is only as good as it is recent
            self.take_due_map(stamp)
            costmap = self.costmap
            problem = map_age_problem(stamp.to_sec(), self.static[1].stamp.to_sec(), self.params.max_map_age)
            if problem:
                self.zeroed.zero(CA.STALE_MAP, "stale map", "%s", problem)
                return np.zeros(3)
        if self.volumetric is not None:
            rechoose = (
                None if self.goal_aware is None else functools.partial(self.goal_aware.choose, costmap, stamp=stamp)
            )
            return self.volumetric.command(x, v_in, joint_state, self.zeroed, rechoose)
        evaluation = self.sampler.evaluate(costmap, x[:2], v_in[:2])
        if self.goal_aware is not None:
            evaluation = self.goal_aware.choose(costmap, evaluation, stamp)
        if evaluation.best < 0 and np.any(v_in[:2]):
            warn_status(
                self.status,
                CA.NO_SAFE_TRAJECTORY,
                "ca_no_trajectory",
                "CA: no safe trajectory from (%.3f, %.3f) (cell cost %d); stopping in the plane",
                x[0],
                x[1],
                costmap.cost_at([x[:2]])[0],
                how="note",
            )
        if self.publish_markers is not None:
            self.publish_markers(self.markers(evaluation, x[2], pose.header.stamp))
        # a sampled (v_x, v_y) with v_in's z can be faster than v_in: kept below the limits downstream
        v_z = 0.0 if self.params.planar else v_in[2]
        return clamp_speed(np.array([*evaluation.velocity, v_z]), self.params.max_speed)

    def markers(self, evaluation, z, stamp):
        """Sampled trajectories (grey safe, red discarded, every n-th) and the chosen one (green)."""
        stride = max(1, int(self.params.debug_marker_stride))
        shown = [
            (i, ColorRGBA(0.6, 0.6, 0.6, 0.5) if evaluation.safe[i] else ColorRGBA(0.9, 0.1, 0.1, 0.4), 0.002)
            for i in range(0, len(evaluation.safe), stride)
        ]
        if evaluation.best >= 0:
            shown.append((evaluation.best, ColorRGBA(0.1, 0.9, 0.1, 1.0), 0.006))
        out = MarkerArray(markers=[Marker(action=Marker.DELETEALL)])
        for n, (i, color, width) in enumerate(shown):
            m = Marker(ns="ca_trajectories", id=n, type=Marker.LINE_STRIP, action=Marker.ADD)
            m.header.stamp, m.header.frame_id = stamp, self.params.frame_id
            m.pose.orientation.w = 1.0
            m.scale.x = width
            m.color = color
            trajectory = evaluation.executed[i] if i == evaluation.best else evaluation.points[i]
            m.points = [Point(px, py, z) for px, py in trajectory]
            out.markers.append(m)
        return out


class CollisionAvoidanceNode:
    """v_ca = SafeVelocitySampler over the inflated static map, once per tick: CollisionAvoidanceStage and its topics."""

    def __init__(self):
        p = node_params("ca")
        keep_freed_heap()  # the decision's numpy temporaries, every tick
        self.costmap_pub = rospy.Publisher("ca/costmap", OccupancyGrid, queue_size=1, latch=True)
        self.cmd_pub = tick_publisher("ca/cmd_vel", TwistStamped)
        marker_pub = rospy.Publisher("ca/trajectories", MarkerArray, queue_size=1) if p.debug_markers else None
        taken_pub = rospy.Publisher("ca/map_taken", Header, queue_size=10)
        self.stage = stage = CollisionAvoidanceStage(
            p,
            lockstep_enabled(),
            self.publish_costmap,
            marker_pub.publish if marker_pub else None,
            lambda: rospy.get_param("robot_description", ""),
            rospy.is_shutdown,
            taken_pub.publish,
        )
        self.senders = AllowedSenders("CA", p.goal_publishers, status=(stage.status, CA.REFUSED_SENDER))
        self.status = StatusPublisher("ca", stage.status)
        rospy.Subscriber("octomap/projected_map", OccupancyGrid, stage.on_map, queue_size=1)
        rospy.Subscriber("ca/clear", ClearRegion, self.on_clear, queue_size=100)
        rospy.Subscriber("goals", GoalArray, self.on_goals, queue_size=10)
        if stage.goal_aware is not None:
            tick_subscriber("sc/belief", GoalBelief, stage.goal_aware.on_belief, queue_size=10)
        if stage.volumetric is not None:
            rospy.Subscriber("octomap/leaves", PointCloud2, stage.volumetric.on_leaves, queue_size=1, buff_size=1 << 26)
        rospy.Service("~reset", Empty, self.on_reset)
        arm_input = [("joint_states", JointState)] if stage.volumetric and p.volumetric.arm_check else []
        self.inputs = TickInputs(
            [("ur/gripper_pose", PoseStamped), ("user/cmd_vel", TwistStamped)] + arm_input,
            self.on_tick,
            p.input_timeout,
        )

    def publish_costmap(self, msg):
        with quiet_at_shutdown():
            self.costmap_pub.publish(msg)

    def on_goals(self, msg):
        if not self.senders.refused("goals", msg):
            self.stage.on_goals(msg)

    def on_clear(self, msg):
        if not self.senders.refused("ca/clear", msg):
            self.stage.on_clear(msg, caller_id(msg))

    def on_reset(self, _req):
        self.stage.reset()
        return EmptyResponse()

    def on_tick(self, stamp, pose, cmd, joint_state=None):
        self.cmd_pub.publish(self.stage.tick(stamp, pose, cmd, joint_state))

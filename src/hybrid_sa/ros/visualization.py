"""rviz helpers (config/hybrid_sa.rviz): goals coloured and sized by p(g) with labels, velocity
arrows v_in, v_sc, v_ca, v_out at the gripper, the gripper's trail (nav_msgs/Path), and above the
gripper the nodes' status codes that are not OK (<node>/status, relative: sim.launch's names in this
namespace; hybrid_sa.visualization.StatusBoard).

Publishes viz/markers (visualization_msgs/MarkerArray) and viz/trail (nav_msgs/Path) on
ur/gripper_pose ticks, at most `rate` Hz of ROS time, so a replayed bag redraws as it plays.
Goals are drawn only from the nodes of goal_publishers (hybrid_sa.ros.senders); goals, poses and
velocities in a frame outside `frames` are not drawn (rate-limited warning).
"""

import threading

import numpy as np
import rospy
from geometry_msgs.msg import Point, PoseStamped, TwistStamped
from nav_msgs.msg import Path
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from hybrid_sa.msg import GoalArray, GoalBelief, NodeStatus
from hybrid_sa.protocol.validation import frame_problem
from hybrid_sa.ros.conversions import make_pose_stamped, pose_to_position, twist_to_array
from hybrid_sa.ros.log import warn_throttled
from hybrid_sa.ros.params import node_params
from hybrid_sa.ros.senders import AllowedSenders
from hybrid_sa.visualization import STATUS_NODES, StatusBoard, Trail, arrow_points, belief_color, belief_scale

STATUS_COLOR = (1.0, 0.3, 0.1)
STATUS_ABOVE = 0.15  # m above the gripper: the centre of the status text


class VisualizationNode:
    def __init__(self):
        self.params = p = node_params("visualization")
        self.senders = AllowedSenders("visualization", p.goal_publishers)
        self.lock = threading.Lock()
        self.goals = None
        self.belief = {}
        self.velocities = {}  # name -> (stamp s, v)
        self.trail = Trail(**dict(p.trail.items()))
        self.statuses = StatusBoard()
        self.last_published = None
        self.trail_changed = False  # since the trail was last published
        self.marker_pub = rospy.Publisher("viz/markers", MarkerArray, queue_size=5)
        self.trail_pub = rospy.Publisher("viz/trail", Path, queue_size=5)
        rospy.Subscriber("goals", GoalArray, self.on_goals, queue_size=1)
        rospy.Subscriber("sc/belief", GoalBelief, self.on_belief, queue_size=10)
        for v in p.velocities:
            rospy.Subscriber(v.topic, TwistStamped, self.on_velocity, callback_args=v.name, queue_size=10)
        rospy.Subscriber("ur/gripper_pose", PoseStamped, self.on_pose, queue_size=10)
        for node in STATUS_NODES:
            rospy.Subscriber(node + "/status", NodeStatus, self.on_status, queue_size=20)

    def on_status(self, msg):
        with self.lock:
            self.statuses.update(msg.node, msg.code, msg.name, msg.detail, msg.header.stamp.to_sec())

    def frame_refused(self, topic, msg):
        problem = frame_problem(msg.header.frame_id, self.params.frames)
        if problem:
            warn_throttled("viz_frame " + topic, "visualization: %s not drawn (%s)", topic, problem)
        return problem is not None

    def on_goals(self, msg):
        if self.senders.refused("goals", msg) or self.frame_refused("goals", msg):
            return
        with self.lock:
            self.goals = msg

    def on_belief(self, msg):
        if len(msg.ids) != len(msg.probabilities):
            warn_throttled(
                "viz_bad_belief",
                "visualization: belief with %d ids and %d probabilities ignored",
                len(msg.ids),
                len(msg.probabilities),
            )
            return
        with self.lock:
            self.belief = dict(zip(msg.ids, msg.probabilities))

    def on_velocity(self, msg, name):
        if self.frame_refused(name, msg):
            return
        v = twist_to_array(msg)
        with self.lock:
            self.velocities[name] = (msg.header.stamp.to_sec(), v if np.all(np.isfinite(v)) else None)

    def on_pose(self, msg):
        if self.frame_refused("ur/gripper_pose", msg):
            return
        t = msg.header.stamp.to_sec()
        position = pose_to_position(msg)
        with self.lock:
            self.trail_changed |= self.trail.add(t, position)
            if self.last_published is not None and t < self.last_published:
                self.last_published = None  # time went back: a bag looped or the world was reset
            if self.last_published is not None and t - self.last_published < 1.0 / self.params.rate:
                return
            self.last_published = t
            markers = (
                self.goal_markers() + self.velocity_markers(msg, position, t) + [self.status_marker(msg, position, t)]
            )
            path = self.path(msg.header) if self.trail_changed else None
            self.trail_changed = False
        self.marker_pub.publish(MarkerArray(markers=markers))
        if path is not None:
            self.trail_pub.publish(path)

    def goal_markers(self):
        if self.goals is None:
            return []
        markers = []
        header = self.goals.header
        for i, goal in enumerate(self.goals.goals):
            prob = self.belief.get(goal.id, float("nan"))
            color = belief_color(prob)
            edge = belief_scale(prob, goal.size or 0.05, self.params.belief_size_gain)
            cube = _marker(header, "goals", i, Marker.CUBE, color, 0.85)
            cube.pose = goal.pose
            cube.scale.x = cube.scale.y = cube.scale.z = edge
            label = _marker(header, "goal_labels", i, Marker.TEXT_VIEW_FACING, (1.0, 1.0, 1.0), 1.0)
            label.pose.position.x, label.pose.position.y = goal.pose.position.x, goal.pose.position.y
            label.pose.position.z = goal.pose.position.z + edge / 2.0 + 0.06
            label.pose.orientation.w = 1.0
            label.scale.z = self.params.label_height
            label.text = "%s  p=%s" % (goal.id, "?" if np.isnan(prob) else "%.2f" % prob)
            targets = _marker(header, "targets", i, Marker.SPHERE_LIST, color, 1.0)
            targets.pose.orientation.w = 1.0
            targets.scale.x = targets.scale.y = targets.scale.z = 0.015
            targets.points = [t.position for t in goal.targets]
            markers += [cube, label, targets]
        return markers

    def velocity_markers(self, pose_msg, position, t):
        p = self.params
        markers = []
        for i, spec in enumerate(p.velocities):
            stamp, v = self.velocities.get(spec.name, (None, None))
            arrow = _marker(pose_msg.header, "velocities", i, Marker.ARROW, spec.color, 1.0)
            if v is None or abs(t - stamp) > p.stale or np.linalg.norm(v) < 1e-6:
                arrow.action = Marker.DELETE
            else:
                start, end = arrow_points(position, v, p.arrow_seconds)
                arrow.points = [Point(*start), Point(*end)]
                arrow.pose.orientation.w = 1.0
                arrow.scale.x, arrow.scale.y, arrow.scale.z = p.arrow_shaft, 2 * p.arrow_shaft, 0.02
            label = _marker(pose_msg.header, "velocity_labels", i, Marker.TEXT_VIEW_FACING, spec.color, 1.0)
            if arrow.action == Marker.DELETE:
                label.action = Marker.DELETE
            else:
                # stacked by index, so the names of arrows that coincide stay readable
                label.pose.position = Point(*(end + np.array([0.0, 0.0, (0.5 + i) * p.label_height])))
                label.pose.orientation.w = 1.0
                label.scale.z = 0.75 * p.label_height
                label.text = spec.name
            markers += [arrow, label]
        return markers

    def status_marker(self, pose_msg, position, t):
        """The nodes' codes that are not OK, a line each, above the gripper (deleted when all are OK)."""
        marker = _marker(pose_msg.header, "status", 0, Marker.TEXT_VIEW_FACING, STATUS_COLOR, 1.0)
        lines = self.statuses.lines(t)
        if not lines:
            marker.action = Marker.DELETE
            return marker
        marker.pose.position = Point(*(np.asarray(position, float) + [0.0, 0.0, STATUS_ABOVE]))
        marker.pose.orientation.w = 1.0
        marker.scale.z = self.params.label_height
        marker.text = "\n".join(lines)
        return marker

    def path(self, header):
        path = Path()
        path.header.stamp, path.header.frame_id = header.stamp, header.frame_id
        path.poses = [
            make_pose_stamped(p, (0, 0, 0, 1), rospy.Time.from_sec(t), header.frame_id)
            for t, p in zip(self.trail.times, self.trail.points)
        ]
        return path


def _marker(header, ns, marker_id, marker_type, rgb, alpha):
    m = Marker(ns=ns, id=marker_id, type=marker_type, action=Marker.ADD)
    m.header.stamp, m.header.frame_id = header.stamp, header.frame_id
    m.color = ColorRGBA(float(rgb[0]), float(rgb[1]), float(rgb[2]), float(alpha))
    m.frame_locked = False
    return m

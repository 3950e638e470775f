"""The CA on a live map (map:=live, first_map_only false): it plans on the newest map and commands zero,
naming why, when the map is older than max_map_age at the tick; the static map (the thesis's) has no age."""

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import OccupancyGrid

from hybrid_sa.protocol.params import node_defaults
from hybrid_sa.ros.ca import CollisionAvoidanceStage


def grid(stamp, blocked=False):
    msg = OccupancyGrid()
    msg.header.stamp, msg.header.frame_id = rospy.Time.from_sec(stamp), "world"
    msg.info.resolution, msg.info.width, msg.info.height = 0.01, 100, 100
    msg.info.origin.orientation.w = 1.0
    data = np.zeros((100, 100), np.int8)
    if blocked:
        data[:, 60:70] = 100  # a wall across x = 0.60-0.70 m
    msg.data = data.ravel().tolist()
    return msg


def tick(stage, t, x=0.5, v=(0.1, 0.0, 0.0)):
    pose, cmd = PoseStamped(), TwistStamped()
    for m in (pose, cmd):
        m.header.stamp, m.header.frame_id = rospy.Time.from_sec(t), "world"
    pose.pose.position.x, pose.pose.position.y = x, 0.5
    pose.pose.orientation.w = 1.0
    cmd.twist.linear.x, cmd.twist.linear.y, cmd.twist.linear.z = v
    return stage.command(pose, cmd, rospy.Time.from_sec(t))


def stage(**changes):
    p = node_defaults("ca", wait_for_goals=False, **changes)
    return CollisionAvoidanceStage(p, True, lambda _msg: None)


def test_the_newest_map_is_used_and_a_stale_one_stops_the_arm():
    ca = stage(first_map_only=False, max_map_age=0.5, map_latency=0.1)
    ca.on_map(grid(1.0))
    assert tick(ca, 1.2)[0] > 0  # free map, fresh: the user's way
    ca.on_map(grid(1.3, blocked=True))  # a wall appears ahead, captured at 1.3 s
    assert tick(ca, 1.35, x=0.56)[0] > 0  # not yet: its latency has not passed
    assert tick(ca, 1.4, x=0.56)[0] <= 0  # the newest map: it no longer drives into the wall
    assert np.all(tick(ca, 1.9) == 0)  # 0.6 s since the frame: stale
    assert ca.zeroed.counts["stale map"] == 1


def test_the_static_map_keeps_the_first_and_has_no_age():
    ca = stage(first_map_only=True)
    ca.on_map(grid(1.0))
    ca.on_map(grid(1.3, blocked=True))  # ignored: the thesis's static map
    assert tick(ca, 100.0, x=0.56)[0] > 0
    assert "stale map" not in ca.zeroed.counts

"""Goal detector: camera image (+ CameraInfo, + registered depth) -> AprilTags -> goals and clear squares.

The first `average_frames` frames with a transform are averaged per tag (fewer when no new frame
comes for `frame_timeout` wall seconds: the simulator publishes its parked frames and then waits for
the goals); then `goals` (latched) and one `ca/clear` per goal are published once (every later
subscriber of ca/clear gets them too). If a configured tag was not seen in those frames, an error
names the missing goals, no goals are published, and the next frames are tried. ~reset starts over.
tf is listened to only while goals are being detected (TransformsWhileNeeded).
"""

import collections
import threading
import time

import message_filters
import numpy as np
import rospy
from geometry_msgs.msg import Point
from sensor_msgs.msg import CameraInfo, Image
from std_srvs.srv import Empty, EmptyResponse

from hybrid_sa.msg import ClearRegion, Goal, GoalArray
from hybrid_sa.perception.tag_pose import (
    GoalAverager,
    TagDetector,
    centre_at_depth,
    cube_from_tag,
    depth_at,
    rgb_to_grey,
    tag_pose,
    yaw_quaternion,
)
from hybrid_sa.protocol.status import GoalDetectorStatus as GD
from hybrid_sa.protocol.status import Status
from hybrid_sa.protocol.world import goal_target
from hybrid_sa.ros.conversions import make_pose
from hybrid_sa.ros.log import warn_status
from hybrid_sa.ros.params import node_params
from hybrid_sa.ros.sensors import image_to_array
from hybrid_sa.ros.status import StatusPublisher
from hybrid_sa.ros.transforms import TransformsWhileNeeded


class GoalDetectorStage:
    """The goal detector's logic without its transport: frames read, their tags averaged (add_frame()) and the
    goals decided (finish()); called by the node and by the in-process engine (hybrid_sa.ros.inproc) alike.
    `status` (GoalDetectorStatus): OK with each frame averaged and the goals decided, else the cause."""

    def __init__(self, params):
        self.params = p = params
        self.status = Status(GD)
        self.tags = {int(t.id): t for t in p.standalone_tags}
        self.detector = TagDetector(p.tag_family, **dict(p.detector.items()))
        self.averager = GoalAverager([(t.id, t.name) for t in p.standalone_tags], p.average_frames)

    def add_frame(self, frame, rotation, translation):
        """A frame of read_frame() with the camera's pose in the map frame; True when enough are averaged."""
        self.averager.add_frame(self.cubes(*frame, rotation, translation))
        self.status.settle()
        return self.averager.done

    def read_frame(self, image, info, depth):
        """(grey, K, depth or None) of a frame; ValueError on a malformed one."""
        pixels = image_to_array(image)
        grey = rgb_to_grey(pixels) if pixels.ndim == 3 else pixels
        K = np.asarray(info.K, float).reshape(3, 3)
        if not (np.all(np.isfinite(K)) and K[0, 0] > 0 and K[1, 1] > 0):
            raise ValueError("CameraInfo K %s is not a pinhole matrix" % K.ravel().tolist())
        if (info.width, info.height) != (image.width, image.height):
            raise ValueError(
                "CameraInfo %d x %d for an image %d x %d" % (info.width, info.height, image.width, image.height)
            )
        depth_image = None
        if depth is not None:
            depth_image = image_to_array(depth)
            if depth_image.shape != grey.shape or depth_image.dtype != np.float32:
                raise ValueError(
                    "depth image %s %s does not match the colour image %s"
                    % (depth.encoding, depth_image.shape, grey.shape)
                )
        return grey, K, depth_image

    def cubes(self, grey, K, depth, rotation, translation):
        """{tag id: (cube centre in world, yaw)} of the configured tags in one frame."""
        out = {}
        for det in self.detector.detect(grey):
            tag = self.tags.get(det.tag_id)
            if tag is None:
                continue  # unknown ids are ignored
            R, t = tag_pose(det.corners, K, float(tag.size))
            if depth is not None:
                d = depth_at(depth, det.corners)
                if d is not None:
                    t = centre_at_depth(K, det.center, d)
            out[det.tag_id] = cube_from_tag(
                rotation @ R, rotation @ t + translation, self.cube_size(tag), self.params.sticker_height
            )
        return out

    def cube_size(self, tag):
        return float(getattr(tag, "cube_size", self.params.cube_size))

    def finish(self, stamp):
        """(goals GoalArray, [ClearRegion] one per goal) from the frames averaged, or None when a configured tag
        was not seen (logged; the averaging starts over)."""
        missing = self.averager.missing()
        if missing:
            warn_status(
                self.status,
                GD.GOALS_MISSING,
                "goals_missing",
                "goal detector: no tag of %s in the first %d "
                "frames (ids %s); no goals published, trying the next %d frames",
                ", ".join(missing),
                self.averager.frames,
                [i for i, t in self.tags.items() if t.name in missing],
                self.averager.frames,
                period=5.0,
                error=True,
            )
            self.averager.reset()
            return None
        p = self.params
        msg = GoalArray()
        msg.header.stamp, msg.header.frame_id = stamp, p.frame_id
        clears = []
        for name, tag_id, centre, yaw in self.averager.goals():
            size = self.cube_size(self.tags[tag_id])
            goal = Goal(id=name, pose=make_pose(centre, yaw_quaternion(yaw)), size=size)
            target = goal_target({"position": centre, "size": size}, p.pick_offset)
            goal.targets = [make_pose(target, p.gripper_orientation)]
            msg.goals.append(goal)
            clear = ClearRegion(center=Point(*(float(c) for c in centre)), side=size + 2.0 * p.clear_margin)
            clear.header.stamp, clear.header.frame_id = stamp, p.frame_id
            clears.append(clear)
            rospy.loginfo(
                "goal detector: %s (tag %d) at (%.3f, %.3f, %.3f), yaw %.1f deg",
                name,
                tag_id,
                centre[0],
                centre[1],
                centre[2],
                np.degrees(yaw),
            )
        self.status.set(GD.OK, stamp=stamp)
        return msg, clears


class GoalDetectorNode:
    """camera/color/image_raw + camera/color/camera_info (+ camera/depth/image_raw) -> goals, ca/clear:
    GoalDetectorStage and its topics."""

    def __init__(self):
        self.params = p = node_params("goal_detector")
        self.stage = GoalDetectorStage(p)
        self.status = StatusPublisher("goal_detector", self.stage.status)
        self.averager = self.stage.averager
        self.lock = threading.Lock()
        self.published = False
        self.clears = []
        self.last_frame = None  # (wall time, stamp) of the last frame averaged
        self.pending = collections.deque(maxlen=int(p.average_frames))  # (header, frame) awaiting tf
        self.transforms = TransformsWhileNeeded()
        self.goals_pub = rospy.Publisher("goals", GoalArray, queue_size=1, latch=True)
        self.clear_pub = rospy.Publisher(
            "ca/clear", ClearRegion, queue_size=10, subscriber_listener=_ReplayClears(self)
        )
        rospy.Service("~reset", Empty, self.on_reset)
        topics = [("camera/color/image_raw", Image), ("camera/color/camera_info", CameraInfo)]
        if p.use_depth:
            topics.append(("camera/depth/image_raw", Image))
        self.subs = [message_filters.Subscriber(name, kind, queue_size=2, buff_size=1 << 24) for name, kind in topics]
        self.sync = message_filters.ApproximateTimeSynchronizer(self.subs, queue_size=5, slop=0.01)
        self.sync.registerCallback(self.on_frame)
        threading.Thread(target=self.work, name="goal_detector_worker", daemon=True).start()

    def on_frame(self, image, info, depth=None):
        with self.lock:
            if self.published:
                return
            try:
                frame = self.stage.read_frame(image, info, depth)
            except ValueError as e:
                warn_status(self.stage.status, GD.BAD_FRAME, "goals_bad_frame", "goal detector: frame dropped (%s)", e)
                return
            self.pending.append((image.header, frame))

    def work(self):
        """Averages the pending frames once their transform is known; decides after N frames or frame_timeout."""
        timeout = float(self.params.frame_timeout)
        while not rospy.is_shutdown():
            time.sleep(0.05)
            with self.lock:
                if self.published:
                    continue
                if self.pending:
                    header, frame = self.pending[0]
                    transform = self.transforms.lookup(
                        self.params.frame_id, header, "goal detector", (self.stage.status, GD.WAITING_FOR_TRANSFORM)
                    )
                    if transform is None:
                        continue  # keep the frame (the simulator's are latched, few)
                    self.pending.popleft()
                    done = self.stage.add_frame(frame, *transform)
                    self.last_frame = (time.monotonic(), header.stamp)
                    if done:
                        self.finish(header.stamp)
                elif self.last_frame is not None and time.monotonic() - self.last_frame[0] >= timeout:
                    self.finish(self.last_frame[1])

    def finish(self, stamp):
        decided = self.stage.finish(stamp)
        if decided is None:
            self.last_frame = None
            return
        msg, self.clears = decided
        self.goals_pub.publish(msg)
        for clear in self.clears:
            self.clear_pub.publish(clear)
        self.published = True
        self.transforms.stop()

    def on_reset(self, _req):
        with self.lock:
            self.averager.reset()
            self.published = False
            self.clears = []
            self.last_frame = None
            self.pending.clear()
            self.transforms.listen()
        rospy.loginfo("goal detector: reset; averaging the next %d frames", self.averager.frames)
        return EmptyResponse()


class _ReplayClears(rospy.SubscribeListener):
    """Sends the goals' clear squares to a ca/clear subscriber that connects after they were published."""

    def __init__(self, node):
        super().__init__()
        self.node = node

    def peer_subscribe(self, topic_name, topic_publish, peer_publish):
        for clear in list(self.node.clears):
            peer_publish(clear)

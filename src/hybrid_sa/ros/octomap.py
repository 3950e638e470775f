"""OctoMap node: camera/depth/points -> OctoMap in `world` -> octomap/projected_map (thesis 2.3.1).

The cloud callback only keeps the newest cloud; a worker thread waits for its transform (retrying
with a rate-limited warning, wall-clock sleeps so a paused sim clock cannot block it), inserts it
and publishes. With first_map_only the first valid cloud makes the map and later ones are ignored
until ~reset; tf is listened to only until then (TransformsWhileNeeded).
"""

import os
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import Point, Vector3
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import ColorRGBA, Header
from std_srvs.srv import Empty, EmptyResponse, Trigger, TriggerResponse
from visualization_msgs.msg import Marker, MarkerArray

from hybrid_sa.perception import self_filter
from hybrid_sa.perception.live_map import voxel_downsample
from hybrid_sa.perception.occupancy import OccupancyMap, filter_cloud, unique_keys, voxel_keys
from hybrid_sa.protocol.status import OctomapStatus as OM
from hybrid_sa.protocol.status import Status
from hybrid_sa.ros.log import warn_status
from hybrid_sa.ros.params import node_params
from hybrid_sa.ros.sensors import cloud_to_xyz, grid_to_occupancy_grid, xyz_to_cloud
from hybrid_sa.ros.status import StatusPublisher
from hybrid_sa.ros.transforms import TransformsWhileNeeded
from hybrid_sa.ros.volumetric import leaves_to_cloud


def read_mesh(filename):
    """A collision mesh's bytes: robot_urdf() names them by path (or file:// URL)."""
    with open(filename[len("file://") :] if filename.startswith("file://") else filename, "rb") as f:
        return f.read()


class OctomapStage:
    """The OctoMap node's logic without its transport: a cloud (in its sensor frame, with the sensor's pose
    in the map frame) inserted and projected (process()); called by the node and by the in-process engine
    (hybrid_sa.ros.inproc) alike. The caller serialises calls. `status` (OctomapStatus) settles per cloud."""

    def __init__(self, params, robot_description=lambda: ""):
        self.params = p = params
        self.status = Status(OM)
        model = p.sensor_model
        self.map = OccupancyMap(p.resolution, model.hit, model.miss, model.min, model.max, model.max_range)
        self.have_map = False
        self.robot_description = robot_description
        self.self_filter = None  # built at the first cloud: the simulator sets robot_description before it
        if p.crop.enabled:
            self.map.crop(p.crop.xy_min, p.crop.xy_max, p.occupancy_min_z, p.occupancy_max_z)
        self.timing = {}  # [s wall] of the last cloud's steps (make bench)
        self.last_points = None  # what the last cloud inserted (rviz: octomap/filtered_cloud)

    def robot_filter(self):
        """The SelfFilter of self_filter/enabled (None when disabled), from the robot's URDF; ValueError while
        robot_description is not set."""
        sf = self.params.self_filter
        if sf.enabled and self.self_filter is None:
            urdf = self.robot_description()
            if not urdf:
                raise ValueError("no robot_description yet (the self-filter needs the robot's URDF)")
            shapes = self_filter.collision_shapes(urdf, read_mesh)
            self.self_filter = self_filter.SelfFilter(shapes, sf.padding, sf.scale)
        return self.self_filter

    @property
    def taking(self):
        """Whether a new cloud is still inserted (with first_map_only, only until the first map)."""
        return not (self.params.first_map_only and self.have_map)

    def process(self, msg, rotation, origin, link_poses=None):
        """(octomap/projected_map OccupancyGrid, octomap/leaves PointCloud2 or None, occupied-cell markers or
        None) of one cloud, or None when it is dropped (malformed, no valid point, no longer taken, or no pose
        of a link the self-filter needs). link_poses: {link: 4x4 in frame_id} at the cloud's stamp. The cloud's
        code settles in `status`."""
        out = self.insert(msg, rotation, origin, link_poses)
        self.status.settle(msg.header.stamp)
        return out

    def insert(self, msg, rotation, origin, link_poses=None):
        """process()'s work."""
        p = self.params
        try:
            points = cloud_to_xyz(msg)
        except ValueError as e:
            warn_status(
                self.status,
                OM.MALFORMED_CLOUD,
                "octomap_malformed",
                "octomap: malformed cloud dropped (%s)",
                e,
                how="outcome",
            )
            return None
        points = filter_cloud(points, rotation, origin, p.pointcloud_min_z, p.pointcloud_max_z)
        if len(points) == 0:
            warn_status(
                self.status,
                OM.EMPTY_CLOUD,
                "octomap_empty",
                "octomap: cloud with no valid point in z [%.2f, %.2f] dropped (%d points, all NaN/inf or outside)",
                p.pointcloud_min_z,
                p.pointcloud_max_z,
                msg.width * msg.height,
                how="outcome",
            )
            return None
        if not self.taking:
            return None
        try:
            self.robot_filter()
        except ValueError as e:
            warn_status(self.status, OM.NO_SELF_FILTER, "octomap_links", "octomap: cloud dropped: %s", e, how="outcome")
            return None
        start = time.monotonic()
        projected = (self.process_whole if self.map.cropped is None else self.process_cropped)(
            points, origin, link_poses
        )
        if projected is None:
            return None
        voxels = self.map.occupied_voxels() if p.publish_markers else None
        leaves = self.map.leaves(p.occupancy_min_z, p.occupancy_max_z) if p.publish_leaves else None
        self.have_map = True
        stamp = msg.header.stamp
        rospy.loginfo(
            "octomap: %d points inserted, map %d x %d at %.3f m (%d occupied cells) in %.2f s%s",
            len(points),
            projected.grid.shape[1],
            projected.grid.shape[0],
            projected.resolution,
            int(np.count_nonzero(projected.grid == 100)),
            time.monotonic() - start,
            "; static map (first_map_only)" if p.first_map_only else "",
        )
        return (
            grid_to_occupancy_grid(projected, stamp, p.frame_id),
            None if leaves is None else leaves_to_cloud(*leaves, stamp, p.frame_id),
            None if voxels is None else self.markers(*voxels, stamp=stamp),
        )

    def filtered(self, points, link_poses):
        """The self-filter's mask of points, or None (warned) when a link's pose is missing."""
        if link_poses is None:
            warn_status(
                self.status,
                OM.NO_SELF_FILTER,
                "octomap_links",
                "octomap: cloud dropped: no pose of the "
                "robot's links at its stamp (unfiltered, it would mark the robot)",
                how="outcome",
            )
            return None
        try:
            return self.self_filter.inside(points, link_poses)
        except KeyError as e:
            warn_status(
                self.status,
                OM.NO_SELF_FILTER,
                "octomap_links",
                "octomap: cloud dropped: %s (unfiltered, it would mark the robot)",
                e.args[0],
                how="outcome",
            )
            return None

    def process_whole(self, points, origin, link_poses):
        """Self-filter, downsample, insertion of every beam into the whole tree, projection (ProjectedMap; None:
        dropped). The static map's path (no self-filter, no downsample) is insert() and project() alone."""
        p = self.params
        start = time.monotonic()
        removed = None
        if self.self_filter is not None:
            mask = self.filtered(points, link_poses)
            if mask is None:
                return None
            points, removed = points[~mask], points[mask]
        filtered = time.monotonic()
        if p.downsample:
            points = voxel_downsample(points, p.resolution)
            removed = None if removed is None else voxel_downsample(removed, p.resolution)
        thinned = time.monotonic()
        self.map.insert(points, origin)
        self.last_points = points
        if removed is not None:  # the robot's own points: not marked, their beams still clear space
            self.map.clear_rays(removed, origin, p.self_filter.padding)
        inserted = time.monotonic()
        projected = self.map.project(p.occupancy_min_z, p.occupancy_max_z)
        self.timing = {
            "self_filter": filtered - start,
            "downsample": thinned - filtered,
            "insert": inserted - thinned,
            "project": time.monotonic() - inserted,
        }
        return projected

    def process_cropped(self, points, origin, link_poses):
        """The live map in its box (crop): the cloud's voxels (insertPointCloud's discretize, so the downsample), the
        self-filter on the voxels' centres, the box's updates (CroppedVolume.insert: the robot's voxels only clear),
        its projection. ProjectedMap; None: dropped.

        The self-filter tests a voxel's centre, not its points, when the padding holds a voxel's half diagonal: a
        voxel with a point on a link's shape then has its centre inside the grown shape, so the robot is still never
        marked (it is 10x fewer tests); with a thinner padding, the points as process_whole does."""
        p, r = self.params, self.map.resolution
        start = time.monotonic()
        cleared = None
        if self.self_filter is not None and p.self_filter.padding < 0.5 * np.sqrt(3.0) * r:
            mask = self.filtered(points, link_poses)
            if mask is None:
                return None
            filtered = time.monotonic()
            keys, cleared = unique_keys(voxel_keys(points[~mask], r)), unique_keys(voxel_keys(points[mask], r))
            thinned = time.monotonic()
            timing = {"self_filter": filtered - start, "downsample": thinned - filtered}
        else:
            keys = unique_keys(voxel_keys(points, r))
            thinned = time.monotonic()
            if self.self_filter is not None:
                mask = self.filtered((keys + 0.5) * r, link_poses)
                if mask is None:
                    return None
                keys, cleared = keys[~mask], keys[mask]
            filtered = time.monotonic()
            timing = {"self_filter": filtered - thinned, "downsample": thinned - start}
        before = time.monotonic()
        self.last_points = (keys + 0.5) * r
        self.map.cropped.insert(keys, origin, cleared, p.self_filter.padding)
        inserted = time.monotonic()
        projected = self.map.cropped.project()
        self.timing = dict(timing, insert=inserted - before, project=time.monotonic() - inserted)
        return projected

    def markers(self, centres, sizes, stamp):
        """One CUBE_LIST per voxel size (as octomap_server's occupied_cells_vis_array), coloured by height."""
        out = MarkerArray()
        clear = Marker(action=Marker.DELETEALL)
        clear.header.frame_id = self.params.frame_id
        out.markers.append(clear)
        top = max(float(self.params.occupancy_max_z), 1e-3)
        for i, size in enumerate(np.unique(sizes)):
            which = sizes == size
            m = Marker(type=Marker.CUBE_LIST, action=Marker.ADD, ns="occupied", id=i)
            m.header.stamp, m.header.frame_id = stamp, self.params.frame_id
            m.pose.orientation.w = 1.0
            m.scale = Vector3(size, size, size)
            m.points = [Point(*c) for c in centres[which].tolist()]
            h = np.clip(centres[which, 2] / top, 0.0, 1.0)
            m.colors = [ColorRGBA(float(a), 0.2, float(1.0 - a), 1.0) for a in h]
            out.markers.append(m)
        return out


class OctomapNode:
    """Subscribes camera/depth/points; publishes octomap/projected_map (latched) and occupied voxels: OctomapStage
    and its topics."""

    def __init__(self):
        self.params = p = node_params("octomap")
        self.stage = OctomapStage(p, lambda: rospy.get_param("robot_description", ""))
        self.status = StatusPublisher("octomap", self.stage.status)
        self.map = self.stage.map
        self.lock = threading.Lock()  # guards the stage (worker vs ~save / ~reset)
        self.pending = None
        self.wake = threading.Condition()
        self.generation = 0  # bumped by ~reset: clouds taken before it are dropped
        self.not_before = rospy.Time(0)  # ~reset: clouds stamped earlier belong to the old world
        self.inserted = None  # the stamp of the last cloud inserted
        self.transforms = TransformsWhileNeeded()
        self.map_pub = rospy.Publisher("octomap/projected_map", OccupancyGrid, queue_size=1, latch=True)
        self.marker_pub = rospy.Publisher("octomap/occupied_cells_vis_array", MarkerArray, queue_size=1, latch=True)
        # the leaves in the z-range for the volumetric CA (free, occupied; absent: unknown)
        self.leaves_pub = (
            rospy.Publisher("octomap/leaves", PointCloud2, queue_size=1, latch=True) if p.publish_leaves else None
        )
        # the points of each cloud as inserted (self-filtered, downsampled, in frame_id), for rviz
        self.filtered_pub = rospy.Publisher("octomap/filtered_cloud", PointCloud2, queue_size=1, latch=True)
        rospy.Service("~save", Trigger, self.on_save)
        rospy.Service("~reset", Empty, self.on_reset)
        rospy.Subscriber("camera/depth/points", PointCloud2, self.on_cloud, queue_size=1, buff_size=1 << 25)
        threading.Thread(target=self.work, name="octomap_worker", daemon=True).start()

    def on_cloud(self, msg):
        # a frame stamped as the last one inserted is the same view again (ur_control's parked start frames
        # share the trial's first stamp): inserting it twice would harden the map, as the in-process engine,
        # which inserts each stamp once, does not
        if not self.stage.taking or msg.header.stamp < self.not_before or msg.header.stamp == self.inserted:
            return
        if self.inserted is not None and msg.header.stamp < self.inserted:
            warn_status(
                self.stage.status,
                OM.OUT_OF_ORDER_CLOUD,
                "octomap_old_cloud",
                "octomap: cloud stamped %.3f dropped: out of order (the map has the view of %.3f)",
                msg.header.stamp.to_sec(),
                self.inserted.to_sec(),
            )
            return
        with self.wake:
            self.pending = msg
            self.wake.notify()

    def work(self):
        while not rospy.is_shutdown():
            with self.wake:
                self.wake.wait_for(lambda: self.pending is not None or rospy.is_shutdown(), timeout=1.0)
                msg, generation = self.pending, self.generation
            if msg is None:
                continue
            transform = self.transforms.lookup(
                self.params.frame_id, msg.header, "octomap", (self.stage.status, OM.WAITING_FOR_TRANSFORM)
            )
            links = self.link_poses(msg.header) if transform is not None else None
            if transform is None or links is False:
                time.sleep(self.params.transform_timeout)  # keep the cloud: retry (a newer one may replace it)
                continue
            with self.wake:
                if self.pending is msg:
                    self.pending = None
            try:
                self.process(msg, generation, transform, links)
            except Exception as e:  # a bad cloud must not kill the worker
                warn_status(
                    self.stage.status,
                    OM.PROCESS_FAILED,
                    "octomap_process",
                    "octomap: cloud dropped (%s: %s)",
                    type(e).__name__,
                    e,
                )

    def link_poses(self, header):
        """{link: 4x4 in frame_id} of the self-filter's links at the cloud's stamp (ur_control's tf); None
        without a self-filter; False while one is missing (the cloud is kept and retried, as for the camera's)."""
        try:
            robot = self.stage.robot_filter()
        except ValueError:
            return None  # the stage drops the cloud, named
        if robot is None:
            return None
        out = {}
        for link in robot.links:
            pose = self.transforms.lookup(self.params.frame_id, Header(stamp=header.stamp, frame_id=link), "octomap")
            if pose is None:
                return False
            out[link] = np.eye(4)
            out[link][:3, :3], out[link][:3, 3] = pose
        return out

    def process(self, msg, generation, transform, links):
        with self.lock:
            if generation != self.generation:
                return
            out = self.stage.process(msg, *transform, links)
            if out is not None:
                self.inserted = msg.header.stamp
            if out is not None and self.params.first_map_only:
                self.transforms.stop()
        if out is None:
            return
        projected, leaves, markers = out
        if self.filtered_pub.get_num_connections():
            self.filtered_pub.publish(xyz_to_cloud(self.stage.last_points, msg.header.stamp, self.params.frame_id))
        if leaves is not None:  # before the projected map: a CA waiting for both gets both at once
            self.leaves_pub.publish(leaves)
        self.map_pub.publish(projected)
        if markers is not None:
            self.marker_pub.publish(markers)

    def on_save(self, _req):
        path = self.params.save_path or os.path.join(
            os.environ.get("ROS_HOME", os.path.expanduser("~/.ros")), "octomap.bt"
        )
        with self.lock:
            if self.map.tree.size() == 0:
                return TriggerResponse(success=False, message="no map yet: nothing inserted")
            ok = self.map.save(path)
        return TriggerResponse(success=ok, message=path if ok else "could not write %s" % path)

    def on_reset(self, _req):
        with self.lock:
            self.map.clear()
            self.stage.have_map = False
            self.generation += 1
            self.not_before = rospy.Time.now()
            self.inserted = None
            self.transforms.listen()
        with self.wake:
            self.pending = None
        rospy.loginfo("octomap: reset; the next cloud makes the map")
        return EmptyResponse()

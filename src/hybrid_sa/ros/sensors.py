"""sensor_msgs / nav_msgs / tf <-> numpy for the perception nodes (clouds, images, grids, transforms)."""

import numpy as np
from geometry_msgs.msg import Pose
from nav_msgs.msg import OccupancyGrid
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import Image, PointCloud2, PointField

_FIELD_DTYPES = {
    PointField.INT8: "i1",
    PointField.UINT8: "u1",
    PointField.INT16: "i2",
    PointField.UINT16: "u2",
    PointField.INT32: "i4",
    PointField.UINT32: "u4",
    PointField.FLOAT32: "f4",
    PointField.FLOAT64: "f8",
}
_IMAGE_CHANNELS = {"rgb8": 3, "bgr8": 3, "mono8": 1, "32FC1": 1}


def cloud_to_xyz(msg):
    """PointCloud2 -> (N, 3) float64 x, y, z (NaN kept); ValueError when the message is malformed."""
    fields = {f.name: f for f in msg.fields}
    if not all(name in fields for name in "xyz"):
        raise ValueError("PointCloud2 without x, y, z fields (has %s)" % sorted(fields))
    count = msg.width * msg.height
    if msg.point_step <= 0 or len(msg.data) < count * msg.point_step or msg.row_step < msg.width * msg.point_step:
        raise ValueError(
            "PointCloud2 data of %d bytes for %d x %d points of %d bytes (row_step %d)"
            % (len(msg.data), msg.width, msg.height, msg.point_step, msg.row_step)
        )
    order = ">" if msg.is_bigendian else "<"
    names, formats, offsets = [], [], []
    for name in "xyz":
        f = fields[name]
        if f.datatype not in _FIELD_DTYPES or f.offset + np.dtype(_FIELD_DTYPES[f.datatype]).itemsize > msg.point_step:
            raise ValueError("PointCloud2 field %s: bad datatype %d or offset %d" % (name, f.datatype, f.offset))
        names.append(name)
        formats.append(order + _FIELD_DTYPES[f.datatype])
        offsets.append(f.offset)
    dtype = np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": msg.point_step})
    rows = np.frombuffer(msg.data, dtype=np.uint8, count=msg.height * msg.row_step).reshape(msg.height, msg.row_step)
    points = np.ascontiguousarray(rows[:, : msg.width * msg.point_step]).view(dtype).reshape(-1)
    return np.column_stack([points[n].astype(np.float64) for n in "xyz"])


def xyz_to_cloud(points, stamp, frame_id):
    """(H, W, 3) or (N, 3) float points -> PointCloud2 (float32 x, y, z; organized when 3-D)."""
    points = np.asarray(points, dtype=np.float32)
    height, width = points.shape[:2] if points.ndim == 3 else (1, len(points))
    msg = PointCloud2(
        height=height,
        width=width,
        is_bigendian=False,
        point_step=12,
        row_step=12 * width,
        is_dense=bool(np.all(np.isfinite(points))),
    )
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.fields = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1) for i, n in enumerate("xyz")]
    msg.data = points.astype("<f4").tobytes()
    return msg


def image_to_array(msg):
    """Image (rgb8, bgr8, mono8 or 32FC1) -> (H, W, 3) uint8 RGB, (H, W) uint8 or (H, W) float32."""
    channels = _IMAGE_CHANNELS.get(msg.encoding)
    if channels is None:
        raise ValueError("image encoding %r not one of %s" % (msg.encoding, sorted(_IMAGE_CHANNELS)))
    itemsize = 4 if msg.encoding == "32FC1" else 1
    if msg.step < msg.width * channels * itemsize or len(msg.data) < msg.height * msg.step:
        raise ValueError(
            "image data of %d bytes for %d x %d %s (step %d)"
            % (len(msg.data), msg.width, msg.height, msg.encoding, msg.step)
        )
    rows = np.frombuffer(msg.data, dtype=np.uint8, count=msg.height * msg.step).reshape(msg.height, msg.step)
    pixels = np.ascontiguousarray(rows[:, : msg.width * channels * itemsize])
    if msg.encoding == "32FC1":
        return pixels.view(">f4" if msg.is_bigendian else "<f4").reshape(msg.height, msg.width).astype(np.float32)
    image = pixels.reshape(msg.height, msg.width, channels)
    if msg.encoding == "bgr8":
        image = image[:, :, ::-1]
    return image[:, :, 0] if channels == 1 else image


def array_to_image(array, encoding, stamp, frame_id):
    """(H, W, 3) uint8 (rgb8), (H, W) uint8 (mono8) or (H, W) float32 (32FC1) -> Image."""
    array = np.ascontiguousarray(array, dtype=np.float32 if encoding == "32FC1" else np.uint8)
    msg = Image(height=array.shape[0], width=array.shape[1], encoding=encoding, is_bigendian=0)
    msg.step = array.strides[0]
    msg.data = array.astype("<f4").tobytes() if encoding == "32FC1" else array.tobytes()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    return msg


def transform_to_matrix(transform):
    """geometry_msgs Transform(Stamped) -> (R (3, 3), t (3,))."""
    tf = getattr(transform, "transform", transform)
    q = tf.rotation
    t = tf.translation
    return Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix(), np.array([t.x, t.y, t.z])


def link_poses(transforms, roots=()):
    """{child frame: 4x4} of a TFMessage's transforms (the simulator's links in base_link == world); each of
    `roots` (frames coinciding with it) the identity."""
    out = {name: np.eye(4) for name in roots}
    for t in transforms.transforms:
        m = np.eye(4)
        m[:3, :3], m[:3, 3] = transform_to_matrix(t)
        out[t.child_frame_id] = m
    return out


def grid_to_occupancy_grid(projected, stamp, frame_id):
    """hybrid_sa.perception.occupancy.ProjectedMap -> nav_msgs OccupancyGrid (row-major, row = y)."""
    msg = OccupancyGrid()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.info.map_load_time = stamp
    msg.info.resolution = float(projected.resolution)
    msg.info.height, msg.info.width = projected.grid.shape
    msg.info.origin = Pose()
    msg.info.origin.position.x, msg.info.origin.position.y = (float(c) for c in projected.origin)
    msg.info.origin.orientation.w = 1.0
    msg.data = projected.grid.astype(np.int8).ravel().tolist()
    return msg


def occupancy_grid_to_array(msg):
    """nav_msgs OccupancyGrid -> (grid int8 [row = y, col = x], resolution, origin (x, y))."""
    grid = np.asarray(msg.data, dtype=np.int8).reshape(msg.info.height, msg.info.width)
    return grid, msg.info.resolution, np.array([msg.info.origin.position.x, msg.info.origin.position.y])

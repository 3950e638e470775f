"""Goals from AprilTags (thesis 2.5): tag36h11 detection, tag pose from its corners, tag -> cube -> target.

Tag frame as libapriltag's apriltag_pose: origin at the tag centre, x to the bitmap's right, y down
its rows, z into the tag; `size` is the black square's side (apriltag_ros's tag size). Corners come
from Debian's `apriltag` module in its order left-bottom, right-bottom, right-top, left-top, in
pixel coordinates whose pixel centres lie at +0.5 (ROS's CameraInfo puts them at integers).
A cube carries its tag face up on its top face, so the cube's centre is half a side further along
the tag's z; cubes rest on the table, so a goal's orientation is the tag's yaw about world z.
"""

import collections

import apriltag
import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

# apriltag's corner coordinates put pixel centres at +0.5; ROS's K puts them at integers
APRILTAG_PIXEL_OFFSET = 0.5

Detection = collections.namedtuple("Detection", "tag_id corners center")
Detection.__doc__ = """A tag in an image: id, corners (4, 2) lb, rb, rt, lt and center (2,), ROS pixel coordinates."""


def tag_object_points(size):
    """The tag's corners in its own frame (4, 3), in the detector's order lb, rb, rt, lt."""
    h = size / 2.0
    return np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])


class TagDetector:
    """Debian's libapriltag detector; detect(grey uint8 image) -> [Detection]."""

    def __init__(self, family="tag36h11", threads=1, decimate=1.0, blur=0.0, refine_edges=True, max_hamming=1):
        self._detector = apriltag.apriltag(
            family, threads=threads, maxhamming=max_hamming, decimate=decimate, blur=blur, refine_edges=refine_edges
        )

    def detect(self, grey):
        """All tags in a grey image (H, W) uint8."""
        found = self._detector.detect(np.ascontiguousarray(grey, dtype=np.uint8))
        return [
            Detection(
                int(d["id"]),
                np.asarray(d["lb-rb-rt-lt"], float) - APRILTAG_PIXEL_OFFSET,
                np.asarray(d["center"], float) - APRILTAG_PIXEL_OFFSET,
            )
            for d in found
        ]


def rgb_to_grey(rgb):
    """ITU-R BT.601 luma of an (H, W, 3) uint8 RGB image, as uint8."""
    return np.rint(np.asarray(rgb, float) @ np.array([0.299, 0.587, 0.114])).astype(np.uint8)


def homography(plane_xy, image_xy):
    """DLT homography H (3, 3), image ~ H·[x, y, 1], from ≥ 4 plane <-> image correspondences."""
    rows = []
    for (x, y), (u, v) in zip(plane_xy, image_xy):
        rows.append([x, y, 1.0, 0.0, 0.0, 0.0, -u * x, -u * y, -u])
        rows.append([0.0, 0.0, 0.0, x, y, 1.0, -v * x, -v * y, -v])
    return np.linalg.svd(np.array(rows))[2][-1].reshape(3, 3)


def pose_from_homography(H):
    """(R, t) of a plane z = 0 seen through H in normalized coordinates (Zhang), R made orthonormal."""
    scale = 2.0 / (np.linalg.norm(H[:, 0]) + np.linalg.norm(H[:, 1]))
    if H[2, 2] < 0:  # the plane lies in front of the camera
        scale = -scale
    r1, r2, t = scale * H[:, 0], scale * H[:, 1], scale * H[:, 2]
    u, _, vt = np.linalg.svd(np.column_stack([r1, r2, np.cross(r1, r2)]))
    R = u @ vt
    if np.linalg.det(R) < 0:
        R = u @ np.diag([1.0, 1.0, -1.0]) @ vt
    return R, t


def project(K, points_camera):
    """Pixel coordinates (N, 2) of camera-frame points (N, 3)."""
    p = points_camera @ np.asarray(K, float).T
    return p[:, :2] / p[:, 2:3]


def tag_pose(corners, K, size):
    """camera <- tag (R, t) from the 4 corners (pixels) and K: homography, then reprojection least squares."""
    corners = np.asarray(corners, float).reshape(4, 2)
    K = np.asarray(K, float)
    obj = tag_object_points(size)
    normalized = (np.column_stack([corners, np.ones(4)]) @ np.linalg.inv(K).T)[:, :2]
    R0, t0 = pose_from_homography(homography(obj[:, :2], normalized))

    def residual(x):
        R = Rotation.from_rotvec(x[:3]).as_matrix()
        return (project(K, obj @ R.T + x[3:]) - corners).ravel()

    x0 = np.concatenate([Rotation.from_matrix(R0).as_rotvec(), t0])
    x = least_squares(residual, x0, method="lm").x
    return Rotation.from_rotvec(x[:3]).as_matrix(), x[3:]


def centre_at_depth(K, center_px, depth):
    """Camera-frame point on the ray through pixel center_px at optical depth `depth`."""
    u, v = center_px
    return depth * np.array([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], 1.0])


def depth_at(depth_image, corners, shrink=0.5):
    """Median finite depth inside the tag's quad shrunk about its centre (the tag's own surface), or None."""
    corners = np.asarray(corners, float)
    centre = corners.mean(axis=0)
    inner = centre + shrink * (corners - centre)
    lo = np.floor(inner.min(axis=0)).astype(int)
    hi = np.ceil(inner.max(axis=0)).astype(int) + 1
    height, width = depth_image.shape
    lo, hi = np.clip(lo, 0, [width, height]), np.clip(hi, 0, [width, height])
    patch = np.asarray(depth_image[lo[1] : hi[1], lo[0] : hi[0]], float)
    patch = patch[np.isfinite(patch) & (patch > 0)]
    return float(np.median(patch)) if patch.size else None


def cube_from_tag(world_R_tag, world_t_tag, cube_size, sticker_height=0.0):
    """Cube centre (3,) and yaw [rad] from the world pose of the tag sticker on its top face."""
    centre = world_t_tag + world_R_tag[:, 2] * (cube_size / 2.0 + sticker_height)
    # cube x = tag x; z up = −tag z: yaw of the tag's x axis projected on the table
    yaw = np.arctan2(world_R_tag[1, 0], world_R_tag[0, 0])
    return centre, yaw


def yaw_quaternion(yaw):
    """(x, y, z, w) of a rotation by yaw about world z."""
    return np.array([0.0, 0.0, np.sin(yaw / 2.0), np.cos(yaw / 2.0)])


def circular_mean(angles):
    """Mean direction of angles [rad]."""
    angles = np.asarray(angles, float)
    return float(np.arctan2(np.sin(angles).mean(), np.cos(angles).mean()))


class GoalAverager:
    """Averages each known tag's cube over the first `frames` images; then reports goals or the missing ids.

    tags: [(tag id, goal id)] (apriltag_ros standalone_tags order = goal order).
    """

    def __init__(self, tags, frames):
        self.names = collections.OrderedDict((int(tag_id), name) for tag_id, name in tags)
        self.frames = int(frames)
        self.reset()

    def reset(self):
        """Starts over (a new world)."""
        self.seen_frames = 0
        self.samples = {tag_id: [] for tag_id in self.names}

    def add_frame(self, cubes):
        """One image's cubes {tag id: (centre (3,), yaw)}; unknown ids ignored. Frames beyond the first N ignored."""
        if self.done:
            return
        self.seen_frames += 1
        for tag_id, cube in cubes.items():
            if tag_id in self.samples:
                self.samples[tag_id].append(cube)

    @property
    def done(self):
        """True once the first N frames have been seen."""
        return self.seen_frames >= self.frames

    def missing(self):
        """Goal ids of the known tags not seen in any frame so far."""
        return [self.names[i] for i, s in self.samples.items() if not s]

    def goals(self):
        """[(goal id, tag id, mean centre (3,), mean yaw)] in tags order, for the tags seen."""
        out = []
        for tag_id, samples in self.samples.items():
            if samples:
                centres = np.array([c for c, _ in samples])
                out.append((self.names[tag_id], tag_id, centres.mean(axis=0), circular_mean([y for _, y in samples])))
        return out

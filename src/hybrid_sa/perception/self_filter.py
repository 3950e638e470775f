"""Robot self-filter (ROS-free): the points of a cloud that fall inside the robot's own link shapes, so that
a live map never marks the arm or the gripper (issue 33; thesis 2.3.1 parks the gripper instead).

As robot_self_filter and MoveIt's point-cloud octomap updater do, each link's collision shape from the URDF
is grown by a scale and a padding [m] (robot_self_filter's defaults: 1.0 and 0.02) and a point inside any
grown shape is removed before insertion; the caller still casts its ray, so the space in front of the link
clears. Boxes, cylinders and spheres are tested exactly; a mesh by its 26-DOP (the mesh's extent along the
3 axes, 6 face and 4 corner diagonals of its own frame): a convex bound a little larger than the convex hull
and a fixed 13 plane pairs per link, whatever the mesh's size.
"""

import dataclasses
import struct
import xml.etree.ElementTree as ET

import numpy as np

KINDS = ("box", "cylinder", "sphere", "dop")
_DIAGONALS = np.array(
    [
        [1, 0, 0],
        [0, 1, 0],
        [0, 0, 1],
        [1, 1, 0],
        [1, -1, 0],
        [1, 0, 1],
        [1, 0, -1],
        [0, 1, 1],
        [0, 1, -1],
        [1, 1, 1],
        [1, 1, -1],
        [1, -1, 1],
        [-1, 1, 1],
    ],
    float,
)
DOP_DIRECTIONS = _DIAGONALS / np.linalg.norm(_DIAGONALS, axis=1, keepdims=True)


@dataclasses.dataclass(frozen=True)
class Shape:
    """One collision shape of a link: `origin` (4x4) is its frame in the link's; `size` is a box's full
    extents, a cylinder's (radius, length) along its z, a sphere's (radius,), or a 26-DOP's (lo (13,), hi (13,))
    along DOP_DIRECTIONS."""

    link: str
    kind: str
    size: tuple
    origin: np.ndarray = dataclasses.field(compare=False)


def rpy_matrix(roll, pitch, yaw):
    """URDF's fixed-axis roll-pitch-yaw (about x, then y, then z) as a rotation matrix."""
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _origin(element):
    m = np.eye(4)
    o = element.find("origin") if element is not None else None
    if o is not None:
        m[:3, :3] = rpy_matrix(*[float(v) for v in o.get("rpy", "0 0 0").split()])
        m[:3, 3] = [float(v) for v in o.get("xyz", "0 0 0").split()]
    return m


def stl_vertices(data):
    """(n, 3) vertices of an STL file's bytes, binary or ASCII."""
    if data[:5] == b"solid" and b"facet" in data[:512]:
        return np.array(
            [
                [float(v) for v in line.split()[1:4]]
                for line in data.decode("ascii", "replace").splitlines()
                if line.strip().startswith("vertex")
            ],
            float,
        ).reshape(-1, 3)
    n = struct.unpack_from("<I", data, 80)[0]
    if len(data) < 84 + 50 * n:
        raise ValueError("binary STL of %d triangles is %d bytes, expected %d" % (n, len(data), 84 + 50 * n))
    rows = np.frombuffer(
        data, dtype=np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")]), count=n, offset=84
    )
    return rows["v"].reshape(-1, 3).astype(float)


def dop_of(vertices):
    """(lo, hi) of the vertices' extent along DOP_DIRECTIONS."""
    d = np.asarray(vertices, float) @ DOP_DIRECTIONS.T
    return tuple(d.min(axis=0)), tuple(d.max(axis=0))


def collision_shapes(urdf_text, read_mesh, links=None):
    """[Shape] of the URDF's collision elements (of `links` only, when given). read_mesh(filename) -> the
    mesh file's bytes (a package:// name resolved by the caller); a mesh's `scale` is applied to its vertices."""
    shapes = []
    for link in ET.fromstring(urdf_text).iter("link"):
        name = link.get("name")
        if links is not None and name not in links:
            continue
        for col in link.findall("collision"):
            geom = col.find("geometry")
            origin = _origin(col)
            if geom is None or len(geom) == 0:
                continue
            g = geom[0]
            if g.tag == "box":
                shapes.append(Shape(name, "box", tuple(float(v) for v in g.get("size").split()), origin))
            elif g.tag == "cylinder":
                shapes.append(Shape(name, "cylinder", (float(g.get("radius")), float(g.get("length"))), origin))
            elif g.tag == "sphere":
                shapes.append(Shape(name, "sphere", (float(g.get("radius")),), origin))
            elif g.tag == "mesh":
                scale = np.array([float(v) for v in g.get("scale", "1 1 1").split()])
                shapes.append(Shape(name, "dop", dop_of(stl_vertices(read_mesh(g.get("filename"))) * scale), origin))
            else:
                raise ValueError("link %s: collision geometry %r is not box, cylinder, sphere or mesh" % (name, g.tag))
    return shapes


class SelfFilter:
    """inside(points, link poses): which points lie inside a link's shape grown by scale and padding."""

    def __init__(self, shapes, padding=0.02, scale=1.0):
        if not (np.isfinite(padding) and padding >= 0 and np.isfinite(scale) and scale >= 1.0):
            raise ValueError("self filter: padding %r m must be >= 0 and scale %r >= 1" % (padding, scale))
        self.shapes, self.padding, self.scale = list(shapes), float(padding), float(scale)
        self.links = sorted({s.link for s in self.shapes})
        self._radius = [self._bounding_radius(s) for s in self.shapes]

    def _bounding_radius(self, s):
        """A sphere about the shape's frame origin holding the grown shape (the cheap first test)."""
        pad, k = self.padding, self.scale
        if s.kind == "box":
            return float(np.linalg.norm(0.5 * np.asarray(s.size) * k + pad))
        if s.kind == "cylinder":
            return float(np.hypot(s.size[0] * k + pad, 0.5 * s.size[1] * k + pad))
        if s.kind == "sphere":
            return s.size[0] * k + pad
        lo, hi = np.asarray(s.size[0][:3]), np.asarray(s.size[1][:3])  # a DOP lies in its box on the 3 axes
        return float(np.linalg.norm(np.abs(0.5 * (lo + hi)) + 0.5 * (hi - lo) * k + pad))

    def _inside_local(self, s, p):
        pad, k = self.padding, self.scale
        if s.kind == "box":
            return np.all(np.abs(p) <= 0.5 * np.asarray(s.size) * k + pad, axis=1)
        if s.kind == "cylinder":
            r, length = s.size
            return (np.hypot(p[:, 0], p[:, 1]) <= r * k + pad) & (np.abs(p[:, 2]) <= 0.5 * length * k + pad)
        if s.kind == "sphere":
            return np.linalg.norm(p, axis=1) <= s.size[0] * k + pad
        lo, hi = np.asarray(s.size[0]), np.asarray(s.size[1])
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo) * k + pad  # scaled about the DOP's centre, then padded
        return np.all(np.abs(p @ DOP_DIRECTIONS.T - mid) <= half, axis=1)

    def inside(self, points, link_poses):
        """(n,) bool: points (n, 3, world frame) inside any grown shape; link_poses {link: 4x4 world <- link}.
        KeyError naming a link without a pose (the caller must not insert a cloud it cannot filter)."""
        points = np.asarray(points, float).reshape(-1, 3)
        out = np.zeros(len(points), bool)
        missing = [link for link in self.links if link not in link_poses]
        if missing:
            raise KeyError("self filter: no pose of link(s) %s" % ", ".join(missing))
        if not self.shapes or not len(points):
            return out
        poses = [np.asarray(link_poses[s.link], float) @ s.origin for s in self.shapes]
        centres, radii = np.array([m[:3, 3] for m in poses]), np.array(self._radius)
        # one pass over the cloud: the box around every shape's bounding sphere (the robot is a small part of it)
        lo, hi = (centres - radii[:, None]).min(axis=0), (centres + radii[:, None]).max(axis=0)
        candidates = np.flatnonzero(np.all((points >= lo) & (points <= hi), axis=1))
        near_robot = points[candidates]
        for s, pose, radius in zip(self.shapes, poses, radii):
            rel = near_robot - pose[:3, 3]
            near = np.flatnonzero(np.einsum("ij,ij->i", rel, rel) <= radius * radius)
            if len(near):
                local = rel[near] @ pose[:3, :3]  # R^T (p - t), row-wise
                out[candidates[near[self._inside_local(s, local)]]] = True
        return out

"""The arm as spheres, generated from the URDF's collision geometry, with numpy forward kinematics and
Jacobians (issue 19: whole-arm safety of the volumetric CA).

The CA node has no simulator (PyBullet's calculateJacobian lives in the sim process, and on a real
UR10 there is none), so the kinematics come from the URDF itself, the `robot_description` the
simulator puts on the parameter server: the joint chain (origin xyz/rpy, axis, type) parsed with the
standard library's XML parser, chained transforms in numpy. Debian's urdf_parser_py is not part of
the setup; the URDF subset needed here (joints, links, collision origin + box/cylinder/sphere/mesh
with scale, binary or ASCII STL meshes) is small.

Spheres per link (ArmModel.from_urdf, decision): each collision geometry becomes a point set in its
link frame (a mesh's vertices, a box's 8 corners, a cylinder's two rims as circumscribed 16-gons, a
sphere's 6 extreme points); the link's points are split along their principal axis (PCA) into n
slabs, n = ceil(extent along the axis / cross-section radius), and each slab's sphere is centred on
the axis at the slab's middle with the radius of its farthest point. Every point of the collision
geometry lies in the sphere of its slab, so the spheres bound the geometry (for meshes: the vertices,
and with them the convex hull of each slab's vertices as far as a sphere around them does).

Motion over the look-ahead (decision): the simulator tracks a Cartesian velocity v of the `gripper`
frame with its orientation held, q̇ = J_g⁺·[v; 0] (damped least squares, hybrid_sa.sim.robot's law).
A sphere centre c_s then moves at J_s·q̇ = M_s·v, M_s = J_s,lin · J_g⁺[:, :3] (3 x 3, from the joint
state of the tick), and its predicted position along a candidate v is c_s + t_j·M_s·v (first order,
eq. 2.27V). Over the default 1 s look-ahead at 0.2 m/s the joints move about 0.3 rad at most in the
worlds here; the error of the first-order prediction is measured in test_arm_model against PyBullet.
"""

import math
import os
import struct
import xml.etree.ElementTree as ET

import numpy as np

CYLINDER_SIDES = 16


class ArmModelError(ValueError):
    """The arm description cannot be approximated (the message says which link or joint and why)."""


def rpy_matrix(rpy):
    """URDF rpy (fixed axes x, y, z) -> rotation matrix R = Rz(y)·Ry(p)·Rx(r)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def skew_terms(axis):
    """(K, K·K) of the unit axis, K its cross-product matrix: Rodrigues' constant terms."""
    x, y, z = axis
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return k, k @ k


def rodrigues(k, kk, angle):
    """Rodrigues: I + sin·K + (1 − cos)·K·K, the rotation by angle about the unit axis of K (skew_terms)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.eye(3) + s * k + (1.0 - c) * kk


def cross_rows(a, b):
    """a × b over the last axis (broadcast), the products and differences np.cross takes, without its overhead."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _floats(text, n, what):
    try:
        values = [float(v) for v in (text or "").split()]
    except ValueError:
        values = []
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise ArmModelError("%s: expected %d finite numbers, got %r" % (what, n, text))
    return values


def _origin(element, what):
    """(R, t) of an <origin> child (identity when absent)."""
    origin = element.find("origin")
    if origin is None:
        return np.eye(3), np.zeros(3)
    xyz = _floats(origin.get("xyz", "0 0 0"), 3, what + " origin xyz")
    rpy = _floats(origin.get("rpy", "0 0 0"), 3, what + " origin rpy")
    return rpy_matrix(rpy), np.array(xyz)


def read_stl(path):
    """Vertices (N, 3) of a binary or ASCII STL file."""
    with open(path, "rb") as f:
        data = f.read()
    if len(data) >= 84:
        count = struct.unpack_from("<I", data, 80)[0]
        if 84 + 50 * count == len(data):
            triangles = np.frombuffer(
                data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]), count=count, offset=84
            )
            return triangles["v"].reshape(-1, 3).astype(float)
    text = data.decode("ascii", errors="replace").split()
    vertices = [text[i + 1 : i + 4] for i, word in enumerate(text) if word == "vertex"]
    if not vertices:
        raise ArmModelError("%s: neither a binary nor an ASCII STL with vertices" % path)
    return np.array(vertices, dtype=float)


def geometry_points(geometry, resolve, what):
    """Points (N, 3) in the geometry's own frame whose bounding spheres bound the shape (module docstring)."""
    shape = next(iter(geometry), None)
    if shape is None:
        raise ArmModelError("%s: empty <geometry>" % what)
    if shape.tag == "box":
        half = np.array(_floats(shape.get("size"), 3, what + " box size")) / 2.0
        return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
    if shape.tag == "cylinder":
        radius = _floats(shape.get("radius"), 1, what + " cylinder radius")[0]
        length = _floats(shape.get("length"), 1, what + " cylinder length")[0]
        angles = np.arange(CYLINDER_SIDES) * 2 * np.pi / CYLINDER_SIDES
        rim = radius / math.cos(math.pi / CYLINDER_SIDES)  # the circumscribed polygon contains the circle
        ring = np.stack([rim * np.cos(angles), rim * np.sin(angles)], axis=1)
        return np.vstack([np.column_stack([ring, np.full(len(ring), z)]) for z in (-length / 2, length / 2)])
    if shape.tag == "sphere":
        radius = _floats(shape.get("radius"), 1, what + " sphere radius")[0]
        return np.vstack([np.eye(3), -np.eye(3)]) * radius
    if shape.tag == "mesh":
        filename = shape.get("filename") or ""
        path = resolve(filename)
        if not filename.lower().endswith(".stl"):
            raise ArmModelError("%s: mesh %s is not an STL file (only STL meshes are read)" % (what, filename))
        if path is None or not os.path.isfile(path):
            raise ArmModelError("%s: mesh %s not found (resolved to %s)" % (what, filename, path))
        scale = _floats(shape.get("scale", "1 1 1"), 3, what + " mesh scale")
        return read_stl(path) * np.array(scale)
    raise ArmModelError("%s: unknown geometry <%s>" % (what, shape.tag))


def resolve_file_uri(filename):
    """file:// and plain paths as they are; package:// cannot be resolved without ROS: None."""
    if filename.startswith("file://"):
        return filename[len("file://") :]
    return None if "://" in filename else filename


def bounding_spheres(points):
    """Spheres (centres (n, 3), radii (n,)) containing every point, along the points' principal axis."""
    points = np.asarray(points, dtype=float)
    centre = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centre, full_matrices=False)
    axis = vt[0]
    along = (points - centre) @ axis
    across = np.linalg.norm((points - centre) - np.outer(along, axis), axis=1).max()
    lo, hi = along.min(), along.max()
    n = max(1, int(math.ceil((hi - lo) / max(across, 1e-6))))
    edges = np.linspace(lo, hi, n + 1)
    mids = (edges[:-1] + edges[1:]) / 2.0
    slab = np.clip(np.searchsorted(edges, along, side="right") - 1, 0, n - 1)
    centres = centre + np.outer(mids, axis)
    # A slab's sphere bounds the points of its neighbours too: the shape between two sampled points on
    # either side of a slab edge (a mesh edge, a cylinder's rim) lies in the sphere that holds both.
    near = np.abs(slab[None, :] - np.arange(n)[:, None]) <= 1
    distance = np.linalg.norm(points[None, :, :] - centres[:, None, :], axis=2)
    radii = np.where(near, distance, 0.0).max(axis=1)
    keep = np.bincount(slab, minlength=n) > 0
    return centres[keep], radii[keep]


class ArmModel:
    """The joint chain from the root to a tip link and the spheres of the checked links (module docstring).

    joints: [(name, type, parent R (3, 3), parent t (3,), axis (3,))] from the root to the tip, in order;
    sphere_joint[s]: index of the last joint before sphere s's link (-1: the root), sphere_offset[s]: its
    centre in that joint's child frame; tip_joint, tip_offset: the same for the tip (the `gripper` frame).
    """

    def __init__(self, joints, sphere_joint, sphere_offset, sphere_radius, sphere_link, tip_joint, tip_offset):
        self.joints = joints
        self.actuated = [i for i, j in enumerate(joints) if j[1] in ("revolute", "continuous", "prismatic")]
        self.joint_names = [joints[i][0] for i in self.actuated]
        self.sphere_joint = np.asarray(sphere_joint, dtype=int)
        self.sphere_offset = np.asarray(sphere_offset, dtype=float).reshape(-1, 3)
        self.sphere_radius = np.asarray(sphere_radius, dtype=float)
        self.sphere_link = list(sphere_link)
        self.tip_joint, self.tip_offset = int(tip_joint), np.asarray(tip_offset, dtype=float)
        # per-tick kinematics without Python loops over the joints: constants of the chain, once
        self._skew = {i: skew_terms(j[4]) for i, j in enumerate(joints) if j[1] in ("revolute", "continuous")}
        self._actuated = np.array(self.actuated, dtype=int)
        self._prismatic = np.array([joints[i][1] == "prismatic" for i in self.actuated], dtype=bool)

    @classmethod
    def from_urdf(cls, urdf_text, links, tip="gripper", resolve=resolve_file_uri):
        """Parses the URDF; links: names of the links to approximate by spheres (each needs collision geometry)."""
        try:
            root = ET.fromstring(urdf_text)
        except ET.ParseError as e:
            raise ArmModelError("robot description is not XML: %s" % e) from None
        link_elements = {link.get("name"): link for link in root.findall("link")}
        parent_joint = {}
        for j in root.findall("joint"):
            parent, child = j.find("parent"), j.find("child")
            if parent is None or child is None:
                raise ArmModelError("joint %s: no parent or child" % j.get("name"))
            parent_joint[child.get("link")] = j
        missing = [name for name in list(links) + [tip] if name not in link_elements]
        if missing:
            raise ArmModelError("links %s are not in the robot description" % missing)

        def chain(link):
            out = []
            while link in parent_joint:
                j = parent_joint[link]
                out.append(j)
                link = j.find("parent").get("link")
            return out[::-1]

        # one chain: the tip's; every checked link must lie on it (the arm of a serial manipulator)
        tip_chain = chain(tip)
        child_index = {j.find("child").get("link"): i for i, j in enumerate(tip_chain)}
        joints = []
        for j in tip_chain:
            what = "joint %s" % j.get("name")
            kind = j.get("type")
            if kind not in ("fixed", "revolute", "continuous", "prismatic"):
                raise ArmModelError(
                    "%s: type %r cannot be approximated (fixed, revolute, continuous, prismatic)" % (what, kind)
                )
            R, t = _origin(j, what)
            axis = np.array(
                _floats(j.find("axis").get("xyz") if j.find("axis") is not None else "1 0 0", 3, what + " axis")
            )
            if kind != "fixed":
                if np.linalg.norm(axis) < 1e-9:
                    raise ArmModelError("%s: zero axis" % what)
                axis = axis / np.linalg.norm(axis)
            joints.append((j.get("name"), kind, R, t, axis))
        sphere_joint, offsets, radii, names = [], [], [], []
        for name in links:
            if name not in child_index:
                raise ArmModelError("link %s is not on the chain from the root to %s" % (name, tip))
            points = []
            for k, collision in enumerate(link_elements[name].findall("collision")):
                what = "link %s collision %d" % (name, k)
                geometry = collision.find("geometry")
                if geometry is None:
                    raise ArmModelError("%s: no <geometry>" % what)
                R, t = _origin(collision, what)
                points.append(geometry_points(geometry, resolve, what) @ R.T + t)
            if not points:
                raise ArmModelError("link %s has no collision geometry to approximate" % name)
            centres, r = bounding_spheres(np.vstack(points))
            sphere_joint += [child_index[name]] * len(r)
            offsets.append(centres)
            radii.append(r)
            names += [name] * len(r)
        return cls(
            joints,
            sphere_joint,
            np.vstack(offsets) if offsets else np.zeros((0, 3)),
            np.concatenate(radii) if radii else np.zeros(0),
            names,
            child_index.get(tip, -1),
            np.zeros(3),
        )

    def frames(self, q):
        """World (R, t) of each joint's child frame, and (axis in world, joint origin in world) per joint.

        q: positions of the actuated joints in joint_names order."""
        q = np.asarray(q, dtype=float).reshape(len(self.actuated))
        values = dict(zip(self.actuated, q))
        R, t = np.eye(3), np.zeros(3)
        rotations, translations, axes = [], [], []
        for i, (_name, kind, Rj, tj, axis) in enumerate(self.joints):
            t = t + R @ tj
            R = R @ Rj
            axes.append(R @ axis)
            if kind in ("revolute", "continuous"):
                R = R @ rodrigues(*self._skew[i], values[i])
            elif kind == "prismatic":
                t = t + R @ axis * values[i]
            rotations.append(R)
            translations.append(t)
        return (
            np.array(rotations).reshape(-1, 3, 3),
            np.array(translations).reshape(-1, 3),
            np.array(axes).reshape(-1, 3),
        )

    def _points(self, rotations, translations, joint, offset):
        if len(self.joints) == 0:
            return offset.copy()
        R = np.where((joint >= 0)[:, None, None], rotations[np.maximum(joint, 0)], np.eye(3))
        t = np.where((joint >= 0)[:, None], translations[np.maximum(joint, 0)], 0.0)
        return t + np.einsum("nij,nj->ni", R, offset)

    def _jacobians(self, rotations, translations, axes, joint, points):
        """Linear Jacobians (n, 3, n_actuated) of points attached after joint (index) of the chain."""
        actuated = self._actuated
        moves = joint[:, None] >= actuated[None, :]  # (n, A): points on links after joint i move with it
        a = axes[actuated]
        columns = np.where(self._prismatic[:, None], a, cross_rows(a, points[:, None, :] - translations[actuated]))
        return np.ascontiguousarray(np.where(moves[..., None], columns, 0.0).transpose(0, 2, 1))

    def tip_jacobian(self, rotations, translations, axes):
        """6 x n_actuated geometric Jacobian of the tip frame (linear; angular) in world."""
        tip = np.array([self.tip_joint])
        point = self._points(rotations, translations, tip, self.tip_offset[None])
        linear = self._jacobians(rotations, translations, axes, tip, point)[0]
        turns = ~self._prismatic & (self.tip_joint >= self._actuated)
        return np.vstack([linear, np.where(turns, axes[self._actuated].T, 0.0)])

    def spheres(self, q):
        """Sphere centres (n, 3) in world at joint positions q, and the tip's position (3,)."""
        rotations, translations, _axes = self.frames(q)
        tip = self._points(rotations, translations, np.array([self.tip_joint]), self.tip_offset[None])[0]
        return self._points(rotations, translations, self.sphere_joint, self.sphere_offset), tip

    def motion(self, q, joint_velocity):
        """Centres (n, 3) at q and the matrices M_s (n, 3, 3) with ċ_s = M_s·v for a tip velocity v at held
        orientation, q̇ = joint_velocity(J_g, [v; 0]) (module docstring)."""
        rotations, translations, axes = self.frames(q)
        centres = self._points(rotations, translations, self.sphere_joint, self.sphere_offset)
        J_g = self.tip_jacobian(rotations, translations, axes)
        # the tip's joint-space response to unit Cartesian velocities, by the simulator's own law
        qdot = np.column_stack([joint_velocity(J_g, np.concatenate([e, np.zeros(3)])) for e in np.eye(3)])
        J_s = self._jacobians(rotations, translations, axes, self.sphere_joint, centres)
        return centres, J_s @ qdot

"""Whether a world can give a valid trial (issue 30), checked before anything starts.

world.load_world checks each field alone (types, NaN, signs); this module checks the world as a
scene, in the simulator's own PyBullet bodies, with the robot of the URDF:

- the camera: its pose is defined (camera.target not at camera.position, the view not within
  MIN_TILT_DEG of vertical: camera_link's y axis is z x the view direction, undefined there);
- the gripper's start (robot.gripper_start, or start_z's height) and every goal's pick target
  (world.goal_target) inside robot.workspace; these and robot.park reachable by the arm pointing
  down (inverse kinematics of the URDF, sim.robot.Robot.place);
- no overlap deeper than OVERLAP_DEPTH between an obstacle and another obstacle or a goal, between
  two goals, or between the robot at its start and an obstacle or a goal; no obstacle or goal
  within camera.near of the camera (the depth image is blind there: it would be missing from the map);
- every goal's tag: listed in config/goal_detector.yaml (the goal detector looks only for those, by id and
  name), and seen: one frame is rendered as the trial's first frames are (the arm parked at
  robot.park, the tiny renderer, 640 x 480 ~0.12 s) and run through the goal detector's own
  libapriltag detector; a tag it misses is explained by its projected corners (behind the camera,
  outside the image) or by the body the segmentation mask shows at its centre (hidden);
- passages: the planar clearance between every two obstacles' footprints; one narrower than the CA's
  footprint (2 x inscribed_radius, config/ca.yaml) is a warning with its width (the CA will not let
  the gripper through: a valid trial, but maybe not the one meant).

Worlds have no moving obstacles (world.py has no field for a path), so there is no path to check.
Errors name the field as world.py does ("world sim3: goals[1].position: ..."); run_sim, the
experiment runner, sweeps and ur_control refuse a world with errors (exit 2), check_world prints them.
"""

import functools
import itertools
from dataclasses import dataclass, field

import numpy as np
import pybullet as p

from hybrid_sa.perception.tag_pose import TagDetector, rgb_to_grey
from hybrid_sa.protocol.params import load_defaults, node_defaults
from hybrid_sa.protocol.world import goal_target, load_world
from hybrid_sa.sim.camera import LINK_TO_OPTICAL
from hybrid_sa.sim.tags import tag_black_side

MIN_TILT_DEG = 1.0  # [deg] the view direction at least this far from vertical (module docstring)
OVERLAP_DEPTH = 1e-3  # [m] bodies that touch (a cube on a pedestal, walls side by side) do not overlap
IMAGE_MARGIN_PX = 2.0  # a tag corner this close to the image's edge is not in view
CIRCLE_SIDES = 32  # a cylinder's footprint as a polygon for the passage widths


class WorldUnfit(ValueError):
    """A world that cannot give a valid trial; the message names every field at fault."""


@dataclass
class WorldReport:
    """What inspect found: errors (field, problem), warnings, reachability, tags, passages, the frame."""

    name: str
    errors: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    reachable: dict = field(default_factory=dict)  # "robot.gripper_start", "goals[i] (id)" -> bool
    tags: dict = field(default_factory=dict)  # goal id -> (seen, black-square width px or None)
    passages: list = field(default_factory=list)  # (width m, obstacle a, obstacle b), narrowest first
    image: np.ndarray = None  # the rendered frame, the tags outlined

    def error(self, where, problem):
        self.errors.append((where, problem))

    def problem_text(self):
        return "world %s: %s" % (self.name, "; ".join("%s: %s" % e for e in self.errors))

    def refuse(self):
        """Raises WorldUnfit naming every error (nothing when there is none)."""
        if self.errors:
            raise WorldUnfit(self.problem_text())

    def lines(self):
        """The short report of check_world."""
        out = [
            "world %s: %s"
            % (self.name, "refused (%d error(s))" % len(self.errors) if self.errors else "fit for a trial")
        ]
        out += ["  error: %s: %s" % e for e in self.errors]
        out += ["  warning: %s" % w for w in self.warnings]
        out.append("  reachable: " + ", ".join("%s %s" % (k, "yes" if v else "NO") for k, v in self.reachable.items()))
        out.append(
            "  tags: "
            + ", ".join(
                "%s %s" % (g, "seen (%.0f px)" % px if seen else "NOT seen") for g, (seen, px) in self.tags.items()
            )
        )
        if self.passages:
            width, a, b = self.passages[0]
            out.append(
                "  narrowest passage: %.3f m between %s and %s (CA footprint %.3f m)" % (width, a, b, ca_footprint())
            )
        else:
            out.append("  narrowest passage: none (fewer than two obstacles)")
        return out


@functools.lru_cache(maxsize=1)
def ca_footprint():
    """[m] the CA's footprint: twice its inscribed radius (config/ca.yaml)."""
    return 2.0 * float(load_defaults("ca")["inscribed_radius"])


def _vec(v):
    return "(%s)" % ", ".join("%.3f" % x for x in v)


def inspect(world, client, robot, scene, camera, start, name=None):
    """The WorldReport of a loaded world in a PyBullet client holding its scene and the robot (the
    simulator's, or _standalone's); start: the gripper's start position; name: as the user gave it (a
    path, as world.py names it; default the world's name). Moves the arm (Robot.place)."""
    tags = load_defaults("goal_detector")
    report = WorldReport(name or world["name"])
    view_ok = _check_camera(world["camera"], report)
    _check_positions(world, robot, start, tags["pick_offset"], report)
    _check_overlaps(world, client, robot, scene, start, report)
    _check_tag_config(world, tags, report)
    if view_ok:
        if report.reachable["robot.park"]:
            robot.place(world["robot"]["park"])  # as in the trial's first frames
        _check_tags_seen(world, client, robot, scene, camera, tags, report)
    report.passages = passages(world)
    for width, a, b in report.passages:
        if width < ca_footprint():
            report.warnings.append(
                "obstacles %s and %s leave a %.3f m passage, narrower than the CA's footprint "
                "%.3f m (2 x inscribed_radius, config/ca.yaml): the CA will not pass it" % (a, b, width, ca_footprint())
            )
    return report


def _check_camera(cam, report):
    view = np.asarray(cam["target"], float) - np.asarray(cam["position"], float)
    norm = np.linalg.norm(view)
    if norm < 1e-6:
        report.error("camera.target", "equals camera.position %s: no view direction" % _vec(cam["position"]))
        return False
    tilt = np.degrees(np.arccos(min(1.0, abs(view[2]) / norm)))
    if tilt < MIN_TILT_DEG:
        report.error(
            "camera.target",
            "the view from camera.position %s to camera.target %s is %.2f deg from "
            "vertical (at least %.0f deg): the camera's orientation is not defined (camera_link's y = "
            "z x the view direction), so its frame would never be in tf"
            % (_vec(cam["position"]), _vec(cam["target"]), tilt, MIN_TILT_DEG),
        )
        return False
    return True


def _inside(point, lo, hi):
    return bool(np.all(point >= lo - 1e-9) and np.all(point <= hi + 1e-9))


def _reach(robot, position):
    try:
        robot.place(np.asarray(position, float))
        return True
    except ValueError:
        return False


def _check_positions(world, robot, start, pick_offset, report):
    ws = world["robot"]["workspace"]
    lo, hi = np.asarray(ws["min"], float), np.asarray(ws["max"], float)
    box = "robot.workspace [%s, %s]" % (_vec(lo), _vec(hi))
    if not _inside(start, lo, hi):
        report.error("robot.gripper_start", "%s lies outside %s" % (_vec(start), box))
    for key, position in (("robot.gripper_start", start), ("robot.park", world["robot"]["park"])):
        report.reachable[key] = _reach(robot, position)
        if not report.reachable[key]:
            report.error(
                key,
                "%s is out of the arm's reach (no inverse kinematics solution with the gripper "
                "pointing down, URDF)" % _vec(position),
            )
    for i, goal in enumerate(world["goals"]):
        where, target = "goals[%d].position" % i, goal_target(goal, pick_offset)
        if not _inside(target, lo, hi):
            report.error(
                where,
                "%s's pick target %s (its top face + pick_offset %.3f m) lies outside %s: the "
                "gripper cannot get there" % (goal["id"], _vec(target), pick_offset, box),
            )
        label = "goals[%d] (%s)" % (i, goal["id"])
        report.reachable[label] = _reach(robot, target)
        if not report.reachable[label]:
            report.error(
                where,
                "%s's pick target %s is out of the arm's reach (no inverse kinematics solution "
                "with the gripper pointing down, URDF)" % (goal["id"], _vec(target)),
            )


def _depth(client, a, b, link=None):
    """Deepest penetration [m] between bodies a (link of a when given) and b; 0 when apart or touching."""
    kwargs = {} if link is None else {"linkIndexA": link}
    points = p.getClosestPoints(a, b, 0.0, physicsClientId=client, **kwargs)
    return max([-c[8] for c in points] + [0.0])


def _check_overlaps(world, client, robot, scene, start, report):
    bodies = [("goals[%d]" % i, g["id"]) for i, g in enumerate(world["goals"])] + [
        ("obstacles[%d]" % i, o["name"]) for i, o in enumerate(world["obstacles"])
    ]
    for (fa, a), (fb, b) in itertools.combinations(bodies, 2):
        depth = _depth(client, scene.bodies[a], scene.bodies[b])
        if depth > OVERLAP_DEPTH:
            report.error(fb, "%s overlaps %s (%s) by %.0f mm" % (b, fa, a, depth * 1e3))
    if _reach(robot, start):
        for f, name in bodies:
            hits = [
                (robot.link_names[link], _depth(client, robot.id, scene.bodies[name], link))
                for link in robot.link_names
                if link >= 0
            ]
            link, depth = max(hits, key=lambda h: h[1])
            if depth > OVERLAP_DEPTH:
                report.error(
                    f,
                    "%s overlaps the robot at its start robot.gripper_start %s (link %s, by %.0f mm)"
                    % (name, _vec(start), link, depth * 1e3),
                )
    cam = world["camera"]
    probe = p.createMultiBody(
        0.0,
        p.createCollisionShape(p.GEOM_SPHERE, radius=cam["near"], physicsClientId=client),
        -1,
        list(np.asarray(cam["position"], float)),
        physicsClientId=client,
    )
    try:
        for f, name in bodies:
            if _depth(client, probe, scene.bodies[name]) > 0.0:
                report.error(
                    f,
                    "%s lies within camera.near (%.2f m) of camera.position %s: the camera is blind "
                    "there (it would be missing from the map)" % (name, cam["near"], _vec(cam["position"])),
                )
    finally:
        p.removeBody(probe, physicsClientId=client)


def _check_tag_config(world, tags, report):
    known = {int(t["id"]): t["name"] for t in tags["standalone_tags"]}
    listed = ", ".join("%d %s" % kv for kv in sorted(known.items()))
    for i, goal in enumerate(world["goals"]):
        if known.get(int(goal["tag_id"])) != goal["id"]:
            report.error(
                "goals[%d].tag_id" % i,
                "tag %d named %s is not in config/goal_detector.yaml standalone_tags (the "
                "goal detector looks for: %s)" % (goal["tag_id"], goal["id"], listed),
            )


def tag_corners(goal, sticker_height):
    """World corners (4, 3) of a goal's tag's black square on its top face."""
    h = tag_black_side(goal["size"]) / 2.0
    top = np.asarray(goal["position"], float) + [0.0, 0.0, goal["size"] / 2.0 + sticker_height]
    return top + np.array([[-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]])


def project(camera, points):
    """(pixels (N, 2), depths (N,)) of world points in the camera's image (pinhole K, optical frame)."""
    rotation = camera.link_rotation @ LINK_TO_OPTICAL
    optical = (np.asarray(points, float) - camera.position) @ rotation
    depth = optical[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        pixels = (optical[:, :2] / depth[:, None]) * [camera.fx, camera.fy] + [camera.cx, camera.cy]
    return pixels, depth


def render_segmented(client, camera):
    """(rgb (H, W, 3) uint8, body id per pixel (H, W)) of one tiny-renderer frame of the camera."""
    _, _, rgba, _, seg = p.getCameraImage(
        camera.width,
        camera.height,
        camera.view,
        camera.projection,
        shadow=0,
        renderer=p.ER_TINY_RENDERER,
        physicsClientId=client,
    )
    rgb = np.asarray(rgba, dtype=np.uint8).reshape(camera.height, camera.width, 4)[:, :, :3]
    seg = np.asarray(seg, dtype=np.int64).reshape(camera.height, camera.width)
    return np.ascontiguousarray(rgb), np.where(seg >= 0, seg & ((1 << 24) - 1), -1)


def _check_tags_seen(world, client, robot, scene, camera, tags, report):
    rgb, seg = render_segmented(client, camera)
    detector = TagDetector(tags["tag_family"], **tags["detector"])
    found = {d.tag_id: d for d in detector.detect(rgb_to_grey(rgb))}
    image = rgb.copy()
    for i, goal in enumerate(world["goals"]):
        where = "goals[%d].position" % i
        pixels, depth = project(camera, tag_corners(goal, tags["sticker_height"]))
        detection = found.get(int(goal["tag_id"]))
        if detection is not None:
            width = float(np.linalg.norm(detection.corners[1] - detection.corners[0]))
            report.tags[goal["id"]] = (True, width)
            _outline(image, detection.corners, (0, 255, 0))
            continue
        report.tags[goal["id"]] = (False, None)
        if np.any(depth <= camera.near):
            report.error(where, "the tag of %s is behind the camera or nearer than camera.near" % goal["id"])
            continue
        _outline(image, pixels, (255, 0, 0))
        inside = np.all(
            (pixels >= IMAGE_MARGIN_PX)
            & (pixels <= [camera.width - 1 - IMAGE_MARGIN_PX, camera.height - 1 - IMAGE_MARGIN_PX]),
            axis=1,
        )
        if not inside.all():
            report.error(
                where,
                "the tag of %s is outside the camera's view (corners at %s px, image %d x %d)"
                % (goal["id"], ", ".join("(%.0f, %.0f)" % tuple(c) for c in pixels), camera.width, camera.height),
            )
            continue
        u, v = np.rint(pixels.mean(axis=0)).astype(int)
        seen = int(seg[v, u])
        if seen != scene.bodies[goal["id"]]:
            what = "the parked arm (robot.park)" if seen == robot.id else scene.name(seen) if seen >= 0 else "nothing"
            report.error(where, "the tag of %s is hidden from the camera by %s" % (goal["id"], what))
        else:
            report.error(
                where,
                "the tag of %s is in view but not detected (%.0f px wide: too small or too oblique)"
                % (goal["id"], np.linalg.norm(pixels[1] - pixels[0])),
            )
    report.image = image


def _outline(image, corners, colour):
    """Draws the closed polygon of corners (pixel coordinates) into image, clipped to it."""
    h, w = image.shape[:2]
    for a, b in zip(corners, np.roll(corners, -1, axis=0)):
        for s in np.linspace(0.0, 1.0, 200):
            u, v = np.rint(a + s * (b - a)).astype(int)
            if 0 <= u < w and 0 <= v < h:
                image[max(0, v - 1) : v + 2, max(0, u - 1) : u + 2] = colour


def footprint(obstacle):
    """The obstacle's footprint on the table as a convex polygon (N, 2), counter-clockwise."""
    yaw = float(obstacle.get("yaw", 0.0))
    if obstacle["shape"] == "box":
        hx, hy = np.asarray(obstacle["size"], float)[:2] / 2.0
        local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    else:
        sides = 6 if obstacle["shape"] == "hexagonal_prism" else CIRCLE_SIDES
        angles = np.arange(sides) * 2.0 * np.pi / sides
        local = obstacle["radius"] * np.column_stack([np.cos(angles), np.sin(angles)])
    c, s = np.cos(yaw), np.sin(yaw)
    return local @ np.array([[c, s], [-s, c]]) + np.asarray(obstacle["position"], float)[:2]


def _segment_distances(points, a, b):
    """Distances (N, M) of points (N, 2) to the segments a[j]-b[j] (M, 2)."""
    d = b - a
    t = np.clip(np.einsum("nmk,mk->nm", points[:, None] - a[None], d) / np.sum(d * d, axis=1), 0.0, 1.0)
    return np.linalg.norm(points[:, None] - (a[None] + t[..., None] * d[None]), axis=2)


def clearance(pa, pb):
    """[m] the distance between two convex polygons; 0 when they touch or overlap."""

    def inside(points, poly):
        edges = np.roll(poly, -1, axis=0) - poly
        cross = edges[None, :, 0] * (points[:, None, 1] - poly[None, :, 1]) - edges[None, :, 1] * (
            points[:, None, 0] - poly[None, :, 0]
        )
        return np.any(np.all(cross >= 0, axis=1))

    if inside(pa, pb) or inside(pb, pa):
        return 0.0
    gap = min(
        _segment_distances(pa, pb, np.roll(pb, -1, axis=0)).min(),
        _segment_distances(pb, pa, np.roll(pa, -1, axis=0)).min(),
    )
    return float(gap)


def passages(world):
    """[(width m, name a, name b)] of every two obstacles that do not touch, narrowest first."""
    shapes = [(o["name"], footprint(o)) for o in world["obstacles"]]
    out = [(clearance(pa, pb), a, b) for (a, pa), (b, pb) in itertools.combinations(shapes, 2)]
    return sorted(w for w in out if w[0] > OVERLAP_DEPTH)


# --- standalone: one PyBullet client with the robot, the world's bodies swapped in and out ------------
@functools.lru_cache(maxsize=1)
def _standalone():
    from hybrid_sa.sim.robot import Robot

    params = node_defaults("ur_control")
    client = p.connect(p.DIRECT)
    return client, Robot(client, params.arm), params


def inspect_file(name, start_z=0.0):
    """The WorldReport of a world name or path (world.load_world's ValueError for a malformed file);
    start_z > 0 replaces the start's height as sim.launch's start_z does."""
    from hybrid_sa.sim.camera import Camera
    from hybrid_sa.sim.scene import Scene

    world = load_world(name)
    client, robot, params = _standalone()
    scene = Scene(client, world, params.objects)
    try:
        start = np.array(world["robot"]["gripper_start"], float)
        if start_z > 0:
            start[2] = start_z
        with np.errstate(invalid="ignore", divide="ignore"):  # a degenerate pose: reported by inspect
            camera = Camera(world["camera"])
        return inspect(world, client, robot, scene, camera, start, name)
    finally:
        for body in scene.bodies.values():
            p.removeBody(body, physicsClientId=client)


def inspect_simulation(sim, name):
    """The WorldReport of a Simulation's world given as name (ur_control, at its start)."""
    return inspect(sim.world, sim.client, sim.robot, sim.scene, sim.camera, sim.start_position(), name)


def launch_world(args):
    """(world, start_z) of sim.launch arguments ("name:=value", the last one of a name wins as in
    roslaunch; defaults sim1_central and 0); a start_z that is not a number is sim.launch's to refuse."""
    values = dict(a.split(":=", 1) for a in args if ":=" in a)
    try:
        start_z = float(values.get("start_z", 0.0))
    except ValueError:
        start_z = 0.0
    return values.get("world", "sim1_central"), start_z


def unfit_launch(args):
    """Why the world of these sim.launch arguments cannot give a trial (run_sim), or None."""
    try:
        refuse_unfit([args])
    except WorldUnfit as e:
        return str(e)
    return None


def refuse_unfit(launches):
    """Raises WorldUnfit for the first world of the launches (sim.launch argument lists: the runner's
    and the sweeps' trials) that cannot give a trial, world.py's complaints included; each world once."""
    for world, start_z in sorted({launch_world(args) for args in launches}):
        try:
            report = inspect_file(world, start_z)
        except ValueError as e:
            raise WorldUnfit(str(e)) from None
        report.refuse()

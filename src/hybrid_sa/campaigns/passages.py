"""Worlds not written for any architecture (issue 18): mirror images and seeded passage worlds (which of
them shaped hybrid_goal's design: hybrid_sa.control.goal_aware's docstring).

- mirror_world: the world reflected in the x-z plane (y -> -y): goals keep their ids and tags, so
  box0 lies on the right; every body, the camera, the start and the workspace are reflected.
- passage_world: a wall across the table between the gripper's start and the goals, with one or
  two gaps of random position and width, and two goals at random positions behind it.

Passage rule (the same as sim3/sim4, config/worlds/sim3.yaml): a gap is no narrower than the
gripper's diameter (2 x 0.055 m, palm and fingers, config/robot) plus a margin of 0.09 m, i.e. the
CA's footprint (2 x its inscribed radius 0.07 m, which holds 1.5 cm a side for the 1 cm grid) plus
3 cm a side: 0.20 m, a 6 cm band of centre positions the CA lets through. Narrower gaps would test
the grid, not the architectures; the margin comes from the CA's geometry, not from any outcome.
Widths are drawn from [0.20, 0.30] m. The wall is 0.10 m thick and 0.25 m tall as sim3's (the palm
cannot pass over it), at x in [0.62, 0.72] (front face 0.57-0.67: at least 0.10 m beyond the start's
CA footprint), and reaches the workspace's y limits (+-0.60) as sim3's does. Wall pieces between
and beside gaps are at least 0.05 m wide. Goals: cubes of 0.07 m at x in [0.88, 1.00] (within the
UR10's comfortable reach with the gripper pointing down, as sim1-sim4's 0.95) and y in
[-0.40, 0.40], so far apart as seen from the start that eq. 3.3's bound (half the angle between them)
is at least 3 epsilon: the user with the largest error, 2 epsilon, still aims nearer its own goal than
the bisector by one error step (eq. 3.3 itself only asks for more than 2 epsilon; the thesis's worlds
have 3.5 epsilon), box0 the one on the left (+y) as in every other world. Everything else (table, robot start, camera)
is sim3's.
"""

import copy
import os
import re

import numpy as np
import yaml

from hybrid_sa.control.costmap import LETHAL, Costmap2D
from hybrid_sa.inputs.sim_input import max_error
from hybrid_sa.protocol.params import config_path, load_defaults
from hybrid_sa.protocol.world import check_world, load_world

GRIPPER_DIAMETER = 0.11  # [m] palm + fingers in the plane (config/ca.yaml inscribed_radius comment)
GAP_MARGIN = 0.09  # [m] CA footprint 0.14 - 0.11, plus 3 cm a side (module docstring)
MIN_GAP = GRIPPER_DIAMETER + GAP_MARGIN
MAX_GAP = 0.30
WALL_THICKNESS = 0.10
WALL_HEIGHT = 0.25
WALL_X = (0.62, 0.72)  # wall centre x
Y_LIMIT = 0.60  # the workspace's y limits: the wall reaches them
MIN_PIECE = 0.05  # [m] narrowest wall piece
GOAL_X = (0.88, 1.00)
GOAL_Y = 0.40
EPSILON = np.radians(load_defaults("sim_input")["epsilon_deg"])  # epsilon of eq. 3.4
MIN_BOUND = 3 * EPSILON  # eq. 3.3's bound |phi_0 - phi_1| / 2 seen from the start (module docstring)
CUBE = 0.07
TEMPLATE = "sim3"  # table, robot and camera of the generated worlds


def mirror_world(world, name):
    """The world reflected y -> -y (a plain dict as YAML writes it; see the module docstring)."""
    out = _plain(world)
    out["name"] = name

    def flip(v):
        return [float(v[0]), 0.0 - float(v[1]), float(v[2])]  # 0.0 - : no -0.0

    out["table"]["center"] = flip(out["table"]["center"])
    for key in ("gripper_start", "park"):
        out["robot"][key] = flip(out["robot"][key])
    ws = out["robot"]["workspace"]
    lo, hi = flip(ws["min"]), flip(ws["max"])
    ws["min"], ws["max"] = [lo[0], hi[1], lo[2]], [hi[0], lo[1], hi[2]]
    for body in out["goals"] + out["obstacles"]:
        body["position"] = flip(body["position"])
    for key in ("position", "target"):
        out["camera"][key] = flip(out["camera"][key])
    return out


def _plain(world):
    """Deep copy with numpy vectors as lists (YAML-safe)."""

    def conv(v):
        if isinstance(v, np.ndarray):
            return [float(x) for x in v]
        if isinstance(v, dict):
            return {k: conv(x) for k, x in v.items()}
        if isinstance(v, list):
            return [conv(x) for x in v]
        if isinstance(v, np.generic):
            return v.item()
        return v

    return conv(copy.deepcopy(world))


def _gaps(rng):
    """[(y_lo, y_hi)] of one or two gaps across [-Y_LIMIT, Y_LIMIT], pieces >= MIN_PIECE (rejection sampling)."""
    n = int(rng.integers(1, 3))
    while True:
        widths = rng.uniform(MIN_GAP, MAX_GAP, n)
        centres = np.sort(rng.uniform(-Y_LIMIT + MIN_PIECE + MIN_GAP / 2, Y_LIMIT - MIN_PIECE - MIN_GAP / 2, n))
        gaps = [(c - w / 2, c + w / 2) for c, w in zip(centres, widths)]
        edges = [-Y_LIMIT] + [e for g in gaps for e in g] + [Y_LIMIT]
        if all(b - a >= MIN_PIECE for a, b in zip(edges[::2], edges[1::2])):
            return [(round(a, 3), round(b, 3)) for a, b in gaps]


def passage_world(rng, name):
    """One passage world (module docstring) from a numpy Generator."""
    world = _plain(load_world(TEMPLATE))
    world["name"] = name
    wall_x = round(float(rng.uniform(*WALL_X)), 3)
    gaps = _gaps(rng)
    edges = [-Y_LIMIT] + [e for g in gaps for e in g] + [Y_LIMIT]
    world["obstacles"] = [
        {
            "name": "wall%d" % i,
            "shape": "box",
            "position": [wall_x, round((a + b) / 2, 4), WALL_HEIGHT / 2],
            "size": [WALL_THICKNESS, round(b - a, 4), WALL_HEIGHT],
        }
        for i, (a, b) in enumerate(zip(edges[::2], edges[1::2]))
    ]
    start = np.asarray(world["robot"]["gripper_start"], float)
    while True:
        ys, xs = rng.uniform(-GOAL_Y, GOAL_Y, 2), rng.uniform(*GOAL_X, 2)
        if max_error(start, (xs[0], ys[0]), (xs[1], ys[1])) >= MIN_BOUND:
            break
    left, right = (0, 1) if ys[0] > ys[1] else (1, 0)
    world["goals"] = [
        {
            "id": "box%d" % k,
            "tag_id": k,
            "position": [round(float(xs[i]), 3), round(float(ys[i]), 3), CUBE / 2],
            "size": CUBE,
        }
        for k, i in enumerate((left, right))
    ]
    world["gaps"] = [list(g) for g in gaps]  # for the record; the nodes read only the bodies
    check_world(copy.deepcopy(world), name)
    return world


def passage_worlds(seed, count, prefix="gen"):
    """count worlds named <prefix>NN from one seed (the same seed gives the same worlds)."""
    rng = np.random.default_rng(seed)
    return [passage_world(rng, "%s%02d" % (prefix, k)) for k in range(count)]


def world_yaml(world, header):
    """YAML text of a world with a comment header."""
    body = yaml.safe_dump(_plain(world), sort_keys=False, default_flow_style=None, width=110)
    return "".join("# %s\n" % line for line in header.splitlines()) + body


def world_costmap(world, resolution, inscribed_radius, inflation_radius, cost_scaling_factor, clear_margin=0.03):
    """The CA's inflated costmap of a world from its true bodies (no camera): box obstacles lethal, goals'
    squares (cube + 2 clear_margin) free, inflated as config/ca.yaml; the table's extent. For tests and for
    checking that generated passages are open."""
    (cx, cy, _), (sx, sy, _) = world["table"]["center"], world["table"]["size"]
    origin = (cx - sx / 2, cy - sy / 2)
    cm = Costmap2D(np.zeros((int(round(sy / resolution)), int(round(sx / resolution))), np.uint8), resolution, origin)
    centres = cm.cell_centers()
    for o in world["obstacles"]:
        p = np.asarray(o["position"], float)[:2]
        if o["shape"] == "box":
            inside = np.all(np.abs(centres - p) <= np.asarray(o["size"], float)[:2] / 2, axis=-1)
        else:
            inside = np.hypot(*(centres - p).transpose(2, 0, 1)) <= o["radius"]
        cm.costs[inside] = LETHAL
    for g in world["goals"]:
        cm.clear_square(np.asarray(g["position"], float)[:2], g["size"] + 2 * clear_margin)
    return cm.inflate(inscribed_radius, inflation_radius, cost_scaling_factor)


def write_world(world, header, directory=None):
    """Writes <directory, default config/worlds/>/<name>.yaml; returns its path."""
    path = os.path.join(directory or config_path("worlds"), world["name"] + ".yaml")
    with open(path, "w") as f:
        f.write(world_yaml(world, header))
    return path


SEED = 18  # the seed of the shipped gen00..gen23 (issue 18), chosen before any trial ran
COUNT = 24
MIRRORED = ("sim3", "sim4")


def world_prefix(text):
    """An argparse type: a world-name prefix (lower-case letters, digits, _; no path)."""
    import argparse

    if not re.fullmatch(r"[a-z][a-z0-9_]*", text):
        raise argparse.ArgumentTypeError("%r: valid lower-case letters, digits and _, starting with a letter" % text)
    return text


def main(argv=None):
    """make_passage_worlds [--seed N] [--count N] [--prefix P] [--out DIR]: writes the mirrors and the passage worlds."""
    from hybrid_sa.protocol.arguments import Parser, directory, non_negative, positive

    ap = Parser(prog="make_passage_worlds", description=main.__doc__)
    ap.add_argument("--seed", type=non_negative(int), default=SEED)
    ap.add_argument("--count", type=positive(int), default=COUNT)
    ap.add_argument(
        "--out",
        type=directory,
        default=None,
        help="an existing directory (default config/worlds/; world:=<path> takes any)",
    )
    ap.add_argument(
        "--prefix",
        default="gen",
        type=world_prefix,
        help="the passage worlds' names: <prefix>00, <prefix>01, ... "
        "(default gen; another prefix for new worlds, e.g. held-out ones)",
    )
    args = ap.parse_args(argv)
    for name in MIRRORED:
        print(
            write_world(
                mirror_world(load_world(name), name + "_mirror"),
                "%s_mirror: %s reflected y -> -y (hybrid_sa.campaigns.passages.mirror_world; box0 now on the right).\n"
                "Generated by scripts/make_passage_worlds: do not edit." % (name, name),
                args.out,
            )
        )
    for world in passage_worlds(args.seed, args.count, args.prefix):
        print(
            write_world(
                world,
                "%s: passage world, seed %d (hybrid_sa.campaigns.passages: the passage rule and ranges).\n"
                "Generated by scripts/make_passage_worlds --seed %d --prefix %s: do not edit."
                % (world["name"], args.seed, args.seed, args.prefix),
                args.out,
            )
        )
    return 0

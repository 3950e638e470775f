"""Worlds derived from a shipped world at another passage width (ROS-free): the `geometry/passage_width`
parameter of sensitivity studies and calibration (issue 31).

A world has passages when some of its box obstacles form a wall across the table: two or more boxes
with the same x centre and x size (sim3, sim4 and their mirrors; the generated gen worlds too). The
gaps between neighbouring pieces are the passages. At width w every gap keeps its centre line and
becomes w wide: the pieces' facing edges move, nothing else changes (the outer ends of the wall stay at
the workspace's y limits, goals, camera and start are the base world's). sim3's one central gap and
sim4's two gaps in front of the cubes (centred on y = +-0.25) stay where the thesis's Fig. 3.13 puts
them. A width that leaves a wall piece narrower than MIN_PIECE (the rule of hybrid_sa.campaigns.passages) is
refused, naming the world.

A derived world is a file <dir>/<base>__w<width>.yaml (dir: the study's results/<name>/worlds/),
written when a study's points are made (the same base and width give the same bytes). Its trials'
world is that path, so their trial ids carry the stem (sim3-sim3__w0.18-hybrid-box0-e+0); provenance
hashes the base world (source_world): the derived bytes are a function of it and of this code.
"""

import os

from hybrid_sa.campaigns.passages import MIN_PIECE, _plain, world_yaml
from hybrid_sa.protocol.world import check_world, load_world, world_stem

PARAMETER = "geometry/passage_width"
SEPARATOR = "__w"
WIDTH_RANGE = (0.11, 0.40)  # [m] the gripper's diameter (passages.GRIPPER_DIAMETER) .. wider than any shipped gap x 1.3


def walls(world):
    """[[obstacle index, ...] sorted by y] of the box groups forming walls (same x centre and x size, >= 2)."""
    groups = {}
    for i, o in enumerate(world["obstacles"]):
        if o["shape"] == "box":
            key = (round(float(o["position"][0]), 4), round(float(o["size"][0]), 4))
            groups.setdefault(key, []).append(i)
    return [
        sorted(g, key=lambda i: float(world["obstacles"][i]["position"][1])) for g in groups.values() if len(g) >= 2
    ]


def has_passages(name):
    try:
        return bool(walls(load_world(name)))
    except ValueError:
        return False


def at_width(base, width):
    """The world `base` (a name under config/worlds/) with every passage `width` wide, as a plain dict
    named <base>__w<width>; ValueError when it has no passage or a piece would be too narrow."""
    world = _plain(load_world(base))
    groups = walls(world)
    if not groups:
        raise ValueError("world %s has no passages (no wall of box obstacles)" % base)
    obstacles = world["obstacles"]
    for group in groups:
        edges = []  # [lo, hi] in y of each piece, in order
        for i in group:
            y, sy = float(obstacles[i]["position"][1]), float(obstacles[i]["size"][1])
            edges.append([y - sy / 2, y + sy / 2])
        for k in range(len(edges) - 1):
            centre = (edges[k][1] + edges[k + 1][0]) / 2
            edges[k][1], edges[k + 1][0] = centre - width / 2, centre + width / 2
        for i, (lo, hi) in zip(group, edges):
            if hi - lo < MIN_PIECE - 1e-9:
                raise ValueError(
                    "world %s at passage width %g m: wall piece %s would be %.3f m wide (at least %g)"
                    % (base, width, obstacles[i]["name"], hi - lo, MIN_PIECE)
                )
            obstacles[i]["position"][1] = round((lo + hi) / 2, 6)
            obstacles[i]["size"][1] = round(hi - lo, 6)
    world["name"] = derived_name(base, width)
    check_world(_plain(world), world["name"])
    return world


def derived_name(base, width):
    return "%s%s%s" % (world_stem(base), SEPARATOR, ("%.4f" % width).rstrip("0").rstrip("."))


def write(base, width, directory):
    """The derived world's file (absolute path), written unless it already holds these bytes."""
    world = at_width(base, width)
    text = world_yaml(
        world, "%s at passage width %g m (hybrid_sa.campaigns.derived_worlds; generated, do not edit)" % (base, width)
    )
    os.makedirs(directory, exist_ok=True)
    path = os.path.abspath(os.path.join(directory, world["name"] + ".yaml"))
    if not os.path.exists(path) or open(path).read() != text:
        tmp = path + ".tmp%d" % os.getpid()
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    return path


def source_world(name):
    """The shipped world a derived world comes from (its name), else name itself."""
    stem = world_stem(name)
    return stem.split(SEPARATOR)[0] if name.endswith(".yaml") and SEPARATOR in stem else name


def is_derived(name):
    return source_world(name) != name


def problems(name, value, bases=()):
    """Problems of a geometry/... value: a number in WIDTH_RANGE that every base world can take."""
    if name != PARAMETER:
        return ["%s: no such geometry parameter (there is %s)" % (name, PARAMETER)]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return ["%s: %r; expected a width in metres" % (name, value)]
    if not WIDTH_RANGE[0] <= value <= WIDTH_RANGE[1]:
        return ["%s = %r; allowed: a width in [%g, %g] m" % (name, value, WIDTH_RANGE[0], WIDTH_RANGE[1])]
    out = []
    for base in bases:
        try:
            at_width(base, float(value))
        except ValueError as e:
            out.append("%s: %s" % (name, e))
    return out


def files(trials):
    """{path: text} of the derived worlds of these trials (a task on another node writes them)."""
    out = {}
    for t in trials:
        if is_derived(t.world) and t.world not in out and os.path.exists(t.world):
            with open(t.world) as f:
                out[t.world] = f.read()
    return out


def ensure(world_files):
    """Writes {path: text} where the file is missing (a cluster node without the head's results/)."""
    for path, text in (world_files or {}).items():
        if not os.path.exists(path):
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "w") as f:
                f.write(text)

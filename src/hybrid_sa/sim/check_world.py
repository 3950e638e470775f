"""check_world FILE [--png PATH] [--start-z Z]: hybrid_sa.sim.world_check's checks of one world and a short report.

The command line is checked first, and the world file read (its fields named when malformed), before
PyBullet is loaded; exit 2 when the world cannot give a valid trial, 0 when it can (warnings printed).
"""

import os
import sys

from hybrid_sa.protocol.arguments import BAD_COMMAND_LINE, Parser, non_negative, out_file
from hybrid_sa.protocol.world import load_world, world_stem


def main(argv=None):
    ap = Parser(
        prog="check_world",
        description="Checks a world (a name under config/worlds/ or a path to a .yaml) "
        "before any trial runs in it: camera pose, workspace and reach, overlaps, tags seen, passages.",
    )
    ap.add_argument("world")
    ap.add_argument(
        "--png",
        type=out_file(".png", replace=True),
        default=None,
        help="the camera's view with the tags outlined (green: detected, red: missed); default "
        "<world stem>_view.png here",
    )
    ap.add_argument(
        "--start-z", type=non_negative(float), default=0.0, help="sim.launch's start_z (0: the world's start)"
    )
    args = ap.parse_args(argv)
    try:
        load_world(args.world)
    except (ValueError, OSError) as e:  # world.py: a missing file, a malformed field
        print("check_world: %s" % e, file=sys.stderr)
        return BAD_COMMAND_LINE
    from hybrid_sa.sim import world_check  # PyBullet only for a world that can be read
    from hybrid_sa.sim.tags import write_png

    report = world_check.inspect_file(args.world, args.start_z)
    print("\n".join(report.lines()))
    if report.image is not None:
        png = args.png or world_stem(args.world) + "_view.png"
        write_png(png, report.image)
        print("  camera view: %s" % os.path.abspath(png))
    return BAD_COMMAND_LINE if report.errors else 0

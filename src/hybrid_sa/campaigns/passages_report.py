"""The `passages` suite's report (issue 18): `python3 -m hybrid_sa.campaigns.passages_report <results>/passages`
prints it as markdown.

Rows are grouped by protocol (an experiment whose sim ends in `_ghost` ran the thesis's: obstacles do
not block, overlaps counted, v_ca's z zero; the others the physical one), world family (sim1-sim4, their
mirrors, the generated worlds; the switching users apart) and architecture: trials, successes,
time-outs, mean time (a time-out counts its full time, as the thesis's tables do), collisions (contact
episodes with obstacles and cubes, as the trial counts them) and of those the gripper's own with an
obstacle (the rest: other links of the arm, or a cube), mean direction changes of v_in. Then issue 18's goal for hybrid_goal, checked from the same rows: no collision
and no time-out per protocol and family, and its mean time no worse than the best of direct and hybrid
in every sim1-sim4 world; last, every failed hybrid_goal trial with its failure mechanism read from the
series (hybrid_sa.campaigns.mechanisms).

The rows are split first into design worlds and held-out worlds (hybrid_sa.control.goal_aware's docstring has
the history): hybrid_goal's equations were last revised (274a7d1) after trials on every shipped world
of this suite, so those rows measure it on the worlds that shaped it. A world of any other name or
given as a path (e.g. `make_passage_worlds --seed N --out DIR`, made after the freeze) is held out and
gets tables of its own. Worlds are told apart by name, so new worlds must not be written over the
shipped files.
"""

import os
import sys

import numpy as np

from hybrid_sa.campaigns.analysis import load_all_series, with_collision_split
from hybrid_sa.campaigns.mechanisms import mechanisms
from hybrid_sa.campaigns.results import ok_rows, read_trials_csv
from hybrid_sa.campaigns.suite import ARCH_ORDER
from hybrid_sa.protocol.params import load_defaults
from hybrid_sa.protocol.world import world_stem

FAMILIES = ("sim1-sim4", "mirrors", "generated", "held-out passages", "switch")
GHOST_SUFFIX = "_ghost"
# the shipped worlds (by name) that hybrid_goal ran on before its design froze at 274a7d1
DESIGN_WORLDS = frozenset(
    ("sim1_central", "sim1_side", "sim3", "sim4", "sim3_mirror", "sim4_mirror")
    + tuple("gen%02d" % k for k in range(24))
)
DESIGN_NOTE = (
    "Design worlds: every world of this suite as shipped (sim1_central, sim1_side, sim3, sim4, "
    "their mirrors, gen00-gen23 of seed 18). hybrid_goal's equations (G.3', G.4-G.6) were revised "
    "after failures on some of them (sim3, sim4, gen00, gen05, gen11, gen12, gen20) and last changed "
    "in 274a7d1, after a run on all of them, so their rows measure the design on the worlds that "
    "shaped it, not on held-out worlds. Held-out worlds: any other world, such as passage worlds of "
    "another seed made after that commit (suite held_out: held00-held11, seed 29)."
)


def protocol(row):
    return "thesis" if row["sim"].endswith(GHOST_SUFFIX) else "physical"


def family(row):
    if row["sim"].startswith("switch"):
        return "switch"
    stem = world_stem(row["world"])  # a world given as a path: its file's name
    if stem.startswith("gen"):
        return "generated"
    if stem.startswith("held"):
        return "held-out passages"  # suite held_out: make_passage_worlds --seed 29 --prefix held
    return "mirrors" if "mirror" in stem else "sim1-sim4"


def held_out(row):
    """Whether the row's world is not one hybrid_goal's design was revised on (DESIGN_WORLDS, by name)."""
    return row["world"] not in DESIGN_WORLDS


def summary(rows):
    """(n, successes, time-outs, mean time [s], collisions, of them the gripper's with an obstacle (None when a
    trial has no breakdown), mean direction changes) of finished rows."""
    gripper = [r.get("gripper_obstacle_collisions") for r in rows]
    return (
        len(rows),
        sum(r["success"] for r in rows),
        sum(r["reason"] == "timeout" for r in rows),
        float(np.mean([r["time_s"] for r in rows])),
        sum(r["collisions"] for r in rows),
        None if None in gripper else sum(gripper),
        float(np.mean([r["direction_changes"] for r in rows])),
    )


def _gripper(n):
    return "?" if n is None else "%d" % n


def _groups(rows, key):
    out = {}
    for r in rows:
        out.setdefault(key(r), []).append(r)
    return out


def family_table(rows):
    lines = [
        "| protocol | family | arch | trials | success | time-outs | mean time [s] | collisions | "
        "of them gripper-obstacle | mean dir. changes |",
        "|" + "---|" * 10,
    ]
    groups = _groups(rows, lambda r: (protocol(r), FAMILIES.index(family(r)), ARCH_ORDER.index(r["arch"])))
    for (proto, fam, arch), g in sorted(groups.items()):
        n, s, to, t, c, gc, dc = summary(g)
        lines.append(
            "| %s | %s | %s | %d | %d/%d | %d | %.2f | %d | %s | %.1f |"
            % (proto, FAMILIES[fam], ARCH_ORDER[arch], n, s, n, to, t, c, _gripper(gc), dc)
        )
    return lines


def goal_check(rows):
    """Issue 18's goal, line by line: hybrid_goal's collisions and time-outs per protocol and family, its mean
    time against the best of direct and hybrid per sim1-sim4 world (same trials: world, goal, error)."""
    lines = [
        "| protocol | family | hybrid_goal trials | collisions | of them gripper-obstacle | time-outs | met |",
        "|" + "---|" * 7,
    ]
    hg = [r for r in rows if r["arch"] == "hybrid_goal"]
    for (proto, fam), g in sorted(_groups(hg, lambda r: (protocol(r), FAMILIES.index(family(r)))).items()):
        n, _, to, _, c, gc, _ = summary(g)
        lines.append(
            "| %s | %s | %d | %d | %s | %d | %s |"
            % (proto, FAMILIES[fam], n, c, _gripper(gc), to, "yes" if c == to == 0 else "no")
        )
    times = []
    cells = _groups([r for r in rows if family(r) == "sim1-sim4"], lambda r: (protocol(r), r["world"]))
    for (proto, world), g in sorted(cells.items()):
        by_arch = _groups(g, lambda r: r["arch"])
        if not {"hybrid_goal", "direct", "hybrid"} <= set(by_arch):
            continue
        common = set.intersection(
            *({(r["goal"], r["error_index"]) for r in by_arch[a]} for a in ("hybrid_goal", "direct", "hybrid"))
        )
        means = {
            a: float(np.mean([r["time_s"] for r in by_arch[a] if (r["goal"], r["error_index"]) in common]))
            for a in ("hybrid_goal", "direct", "hybrid")
        }
        best = min(means["direct"], means["hybrid"])
        times.append(
            "| %s | %s | %.2f | %.2f | %.2f | %s |"
            % (
                proto,
                world,
                means["hybrid_goal"],
                means["direct"],
                means["hybrid"],
                "yes" if means["hybrid_goal"] <= best else "no (+%.2f s)" % (means["hybrid_goal"] - best),
            )
        )
    if times:  # none without sim1-sim4 rows of all three (a held-out group of generated worlds)
        lines += ["", "| protocol | world | hybrid_goal mean time [s] | direct | hybrid | met |", "|" + "---|" * 6]
    return lines + times


def failures(rows, out_dir):
    """Every failed hybrid_goal trial with its mechanism and what the nodes did (from the series)."""
    failed = [r for r in rows if r["arch"] == "hybrid_goal" and not r["success"]]
    if not failed:
        return ["No hybrid_goal trial failed."]
    trial = load_defaults("trial_supervisor")
    found = mechanisms(failed, load_all_series(out_dir, failed), trial["pick_offset"], trial["success_radius"])
    lines = ["| trial | reason | mechanism | end xy error [m] | mean w_ca | CA stop share |", "|" + "---|" * 6]
    for r in failed:
        m = found.get(r["trial_id"])
        lines.append(
            "| %s | %s | %s |"
            % (
                r["trial_id"],
                r["reason"],
                "no series | | |"
                if m is None
                else "%s | %.3f | %.2f | %.2f" % (m["mechanism"], m["xy_error_m"], m["w_ca_mean"], m["ca_stop_share"]),
            )
        )
    return lines


def report(out_dir):
    """The markdown report of the suite run in out_dir (trials.csv, series/)."""
    rows = with_collision_split(ok_rows(read_trials_csv(os.path.join(out_dir, "trials.csv"))), out_dir)
    lines = ["## Design worlds and held-out worlds", "", DESIGN_NOTE]
    for title, group in (
        ("design worlds", [r for r in rows if not held_out(r)]),
        ("held-out worlds", [r for r in rows if held_out(r)]),
    ):
        if not group:
            lines += ["", "No rows of %s in this run." % title]
            continue
        lines += ["", "## Per protocol, world family and architecture: %s" % title, ""] + family_table(group)
        lines += ["", "## Issue 18's goal for hybrid_goal: %s" % title, ""] + goal_check(group)
    return "\n".join(lines + ["", "## Failed hybrid_goal trials", ""] + failures(rows, out_dir)) + "\n"


if __name__ == "__main__":
    print(report(sys.argv[1]), end="")

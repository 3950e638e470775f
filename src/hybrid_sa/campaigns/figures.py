"""The suite's figures (thesis Fig. 3.5-3.18), with matplotlib's object API and the Agg canvas: no
display, no global backend."""

import os
from collections import OrderedDict

import numpy as np

from hybrid_sa.campaigns.analysis import normalised_times, present_archs, significance, trial_order_key, unique_in_order
from hybrid_sa.campaigns.findings import LABELS as ARCH_LABELS
from hybrid_sa.campaigns.mechanisms import VELOCITIES, planar_speed

GOAL_COLOURS = {"box0": "tab:red", "box1": "tab:blue"}
FAILED_PANELS = 3  # failed trials drawn per sim and architecture (mechanisms figure)


def new_figure(nrows, ncols, width=3.2, height=3.0):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * ncols, height * nrows), constrained_layout=True)
    axes = np.array(fig.subplots(nrows, ncols, squeeze=False))
    return fig, axes


def _draw_world(ax, world_name):
    """Obstacles (grey) and cubes (goal colours) seen from above: horizontal y (left = +y), vertical x."""
    from matplotlib.patches import Circle, Rectangle

    from hybrid_sa.protocol.world import load_world

    try:
        world = load_world(world_name)
    except (OSError, ValueError, KeyError):
        return
    for o in world["obstacles"]:
        x, y = o["position"][:2]
        if o["shape"] == "box":
            sx, sy = o["size"][:2]
            ax.add_patch(Rectangle((y - sy / 2, x - sx / 2), sy, sx, color="0.6", zorder=1))
        else:
            ax.add_patch(Circle((y, x), o["radius"], color="0.6", zorder=1))
    for g in world["goals"]:
        x, y = g["position"][:2]
        s = g["size"]
        ax.add_patch(
            Rectangle((y - s / 2, x - s / 2), s, s, fill=False, lw=1.5, ec=GOAL_COLOURS.get(g["id"], "k"), zorder=2)
        )


def _panels(rows, sim):
    """(world, arch) panels of one sim, in suite order."""
    g = [r for r in rows if r["sim"] == sim]
    return [
        (w, a) for w in unique_in_order(r["world"] for r in g) for a in present_archs([r for r in g if r["world"] == w])
    ]


def _collision_ticks(s):
    return np.flatnonzero(np.nan_to_num(s.get("collision", np.zeros(0))) > 0)


def figure_trajectories(rows, series, sim, path):
    """Fig. 3.5/3.9/3.14/3.15: top-view paths per world and architecture, coloured by goal,
    a cross where a trial timed out, black squares at collisions."""
    panels = _panels(rows, sim)
    fig, axes = new_figure(1, max(1, len(panels)))
    for ax, (world, arch) in zip(axes[0], panels):
        _draw_world(ax, world)
        for r in rows:
            s = series.get(r["trial_id"])
            if r["sim"] != sim or r["world"] != world or r["arch"] != arch or s is None or "x" not in s:
                continue
            colour = GOAL_COLOURS.get(r["goal"], "k")
            ax.plot(s["y"], s["x"], color=colour, lw=1, zorder=3)
            if not r["success"]:
                ax.plot(s["y"][-1], s["x"][-1], "x", color=colour, ms=8, mew=2, zorder=4)
            c = _collision_ticks(s)
            ax.plot(s["y"][c], s["x"][c], "ks", ms=4, zorder=5)
        ax.set_title("%s, %s" % (world, ARCH_LABELS.get(arch, arch)), fontsize=9)
        ax.set_aspect("equal")
        ax.invert_xaxis()
        ax.set_xlabel("y [m]")
        ax.set_ylabel("x [m]")
    fig.suptitle("%s: gripper paths (red box0, blue box1; x time-out, square collision)" % sim, fontsize=10)
    fig.savefig(path, dpi=110)


def _over_normalised_time(rows, series, sim, path, column, ylabel, title):
    panels = _panels(rows, sim)
    fig, axes = new_figure(1, max(1, len(panels)), height=2.6)
    for ax, (world, arch) in zip(axes[0], panels):
        for r in rows:
            s = series.get(r["trial_id"])
            if r["sim"] != sim or r["world"] != world or r["arch"] != arch or s is None or column not in s:
                continue
            n = len(s[column])
            tau = np.linspace(0.0, 1.0, n) if n > 1 else np.zeros(n)
            ax.plot(tau, s[column], color=GOAL_COLOURS.get(r["goal"], "k"), lw=1)
            c = _collision_ticks(s)
            ax.plot(tau[c], s[column][c], "ks", ms=4)
        ax.set_title("%s, %s" % (world, ARCH_LABELS.get(arch, arch)), fontsize=9)
        ax.set_xlabel("normalised time")
        ax.set_ylabel(ylabel)
    fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=110)


def figure_z(rows, series, sim, path):
    """Fig. 3.7/3.11: gripper height over normalised time, collisions as black squares."""
    _over_normalised_time(rows, series, sim, path, "z", "z [m]", "%s: gripper height" % sim)


def figure_belief(rows, series, sim, path):
    """Fig. 3.8/3.12/3.17: p(box0) over normalised time (p(box1) is its complement)."""
    _over_normalised_time(rows, series, sim, path, "p_box0", "p(box0)", "%s: belief in box0" % sim)


def figure_times(rows, sim, path):
    """Fig. 3.6/3.10/3.16: mean time (std bars) per world and architecture, one plot per goal,
    and the number of collisions on the right."""
    panels = _panels(rows, sim)
    goals = unique_in_order(r["goal"] for r in rows if r["sim"] == sim)
    fig, axes = new_figure(1, 2 * max(1, len(goals)), width=2.8)
    labels = ["%s\n%s" % (w.split("_", 1)[-1], ARCH_LABELS.get(a, a)) for w, a in panels]  # sim1_side -> side
    for k, goal in enumerate(goals):
        sel = [
            [r for r in rows if r["sim"] == sim and r["world"] == w and r["arch"] == a and r["goal"] == goal]
            for w, a in panels
        ]
        means = [np.mean([r["time_s"] for r in g]) if g else np.nan for g in sel]
        stds = [np.std([r["time_s"] for r in g]) if g else np.nan for g in sel]
        cols = [sum(r["collisions"] for r in g) for g in sel]
        x = np.arange(len(panels))
        ax_t, ax_c = axes[0, 2 * k], axes[0, 2 * k + 1]
        ax_t.bar(x, means, yerr=stds, color=GOAL_COLOURS.get(goal, "0.5"), alpha=0.8, capsize=3)
        ax_t.set_title("%s %s: mean time" % (sim, goal), fontsize=9)
        ax_t.set_ylabel("time [s]")
        ax_c.bar(x, cols, color="0.3")
        ax_c.set_title("%s %s: collisions" % (sim, goal), fontsize=9)
        for ax in (ax_t, ax_c):
            ax.set_xticks(x)
            ax.set_xticklabels(labels, fontsize=6)
    fig.savefig(path, dpi=110)


def figure_normalised(rows, tests, path):
    """Fig. 3.18: mean min-max-normalised time per architecture with the tests' p-values."""
    norm = normalised_times(rows)
    archs = present_archs(norm)
    fig, axes = new_figure(1, 1, width=4.5, height=3.5)
    ax = axes[0, 0]
    vals = [[r["time_norm"] for r in norm if r["arch"] == a] for a in archs]
    x = np.arange(len(archs))
    ax.bar(x, [np.mean(v) for v in vals], yerr=[np.std(v) for v in vals], capsize=4, color="0.6")
    ax.set_xticks(x)
    ax.set_xticklabels([ARCH_LABELS.get(a, a) for a in archs])
    ax.set_ylabel("normalised time")
    top = 1.15
    for t in tests:
        if t["a"] in archs and t["b"] in archs and t["n"]:
            i, j = archs.index(t["a"]), archs.index(t["b"])
            ax.plot([i, i, j, j], [top, top + 0.03, top + 0.03, top], color="k", lw=1)
            ax.text(
                (i + j) / 2, top + 0.04, "p=%.2g%s" % (t["p"], " *" if t["p"] < 0.05 else ""), ha="center", fontsize=8
            )
            top += 0.15
    ax.set_ylim(0, top + 0.1)
    ax.set_title("Normalised times (Wilcoxon signed-rank, paired)", fontsize=9)
    fig.savefig(path, dpi=110)


def figure_failures(rows, series, found, sim, path):
    """A row per architecture, its first FAILED_PANELS failed trials: planar speeds of v_in, v_sc, v_ca,
    v_out and w_ca over time."""
    failed = [r for r in sorted(rows, key=trial_order_key) if r["sim"] == sim and r["trial_id"] in found]
    per_arch = [[r for r in failed if r["arch"] == a][:FAILED_PANELS] for a in present_archs(failed)]
    if not failed:
        return False
    fig, axes = new_figure(len(per_arch), FAILED_PANELS, width=3.6, height=2.4)
    for ax_row, group in zip(axes, per_arch):
        for ax in ax_row[len(group) :]:
            ax.axis("off")
    for ax, r in ((ax, r) for ax_row, group in zip(axes, per_arch) for ax, r in zip(ax_row, group)):
        s = series[r["trial_id"]]
        for name in VELOCITIES:
            ax.plot(s["t"], planar_speed(s, name), lw=1, label="|%s|" % name)
        ax.set_ylim(0, 0.25)
        ax.set_xlabel("t [s]", fontsize=7)
        ax.set_ylabel("planar speed [m/s]", fontsize=7)
        if np.any(np.isfinite(s.get("w_ca", [np.nan]))):
            ax2 = ax.twinx()
            ax2.plot(s["t"], s["w_ca"], "k:", lw=1)
            ax2.set_ylim(-0.05, 1.05)
            ax2.set_ylabel("w_ca (dotted)", fontsize=7)
        ax.set_title(
            "%s %s e%+d: %s"
            % (ARCH_LABELS.get(r["arch"], r["arch"]), r["goal"], r["error_index"], found[r["trial_id"]]["mechanism"]),
            fontsize=8,
        )
    axes[0, 0].legend(fontsize=6, loc="upper right")
    fig.suptitle("%s: failed trials, what each node commanded" % sim, fontsize=10)
    fig.savefig(path, dpi=100)
    return True


def make_figures(rows, series, out_dir, tests=None):
    """All figures of the suite under out_dir/figures; returns {caption: relative path}."""
    fig_dir = os.path.join(out_dir, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    made = OrderedDict()
    for sim in unique_in_order(r["sim"] for r in sorted(rows, key=trial_order_key)):
        for kind, fn, caption in (
            ("trajectories", figure_trajectories, "paths"),
            ("z", figure_z, "gripper height over normalised time"),
            ("belief", figure_belief, "p(box0) over normalised time"),
        ):
            name = "%s_%s.png" % (sim, kind)
            fn(rows, series, sim, os.path.join(fig_dir, name))
            made["%s: %s" % (sim, caption)] = os.path.join("figures", name)
        name = "%s_times.png" % sim
        figure_times(rows, sim, os.path.join(fig_dir, name))
        made["%s: mean times and collisions" % sim] = os.path.join("figures", name)
    figure_normalised(
        rows, significance(rows) if tests is None else tests, os.path.join(fig_dir, "normalised_times.png")
    )
    made["normalised times with significance tests"] = os.path.join("figures", "normalised_times.png")
    return made

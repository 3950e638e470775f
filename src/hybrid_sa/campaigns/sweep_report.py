"""A sweep's figures and report (ROS-free): heatmaps per parameter pair and architecture, and the
robustness of chapter 3's findings over the swept space.

Robustness: each complete point (every trial of it finished) is analysed as a suite run is
(experiments.analyse: the ablations apart, Wilcoxon on normalised times, failure mechanisms) and
hybrid_sa.campaigns.findings.compare decides each finding there (the protocol: each trial's launch arguments);
a finding's share is the points where it is reproduced among those where it was measured, a point where
it holds by construction of the protocol counted apart. A point with a trial missing or failed to run is left out
and counted as incomplete: a finding decided on part of a point's trials would not be the finding.

Heatmaps: per pair of swept parameters, success rate and mean time per architecture over the trials
of the complete points, each axis a parameter's values (numbers with more than BINS values: BINS
quantile bins, labelled by their range).
"""

import itertools
import os
import re

import numpy as np

from hybrid_sa.campaigns import analysis, figures, report, results
from hybrid_sa.campaigns import findings as thesis_findings
from hybrid_sa.campaigns import suite as suites
from hybrid_sa.campaigns.mechanisms import mechanisms
from hybrid_sa.protocol.params import load_defaults, merge

BINS = 5
BREAKS_LISTED = 8


def complete_points(spec, rows):
    """[(point, its rows)] of the points all of whose trials have a finished row, and the ids of the others."""
    by_point = {}
    for r in rows:
        by_point.setdefault(r["point"], []).append(r)
    complete, incomplete = [], []
    for p in spec["points"]:
        got = {r["trial_id"]: r for r in by_point.get(p.id, []) if r.get("status") == "ok"}
        if all(t.trial_id in got for t in p.trials):
            complete.append((p, [got[t.trial_id] for t in p.trials]))
        elif p.id in by_point:
            incomplete.append(p.id)
    return complete, incomplete


def point_findings(point, rows, point_dir, data):
    """compare()'s (finding, thesis, measured, reproduced, why) for one point's rows."""
    every = analysis.with_collision_split(report.with_ca_input(results.ok_rows(rows), point.suite), point_dir)
    stats_rows = [r for r in every if r["sim"] not in suites.ablations(point.suite)]
    series = analysis.load_all_series(point_dir, every)
    trial = merge(load_defaults("trial_supervisor"), point.node_params.get("trial_supervisor", {}))
    found = mechanisms(every, series, trial["pick_offset"], trial["success_radius"])
    protocol = {t.sim: dict(t.launch_extra) for t in point.trials}
    return thesis_findings.compare(data, stats_rows, analysis.significance(stats_rows), series, found, protocol)


def robustness(spec, complete, out_dir, data=None):
    """Per finding: (finding, thesis, reproduced, measured, share, [(point, label)] where it breaks, points
    where it holds by construction)."""
    data = data or thesis_findings.load_findings()
    table = None
    for point, rows in complete:
        result = point_findings(point, rows, os.path.join(out_dir, "points", point.id), data)
        if table is None:
            table = [[f, thesis, 0, 0, [], 0] for f, thesis, *_ in result]
        for entry, (_, _, _, verdict, _) in zip(table, result):
            if verdict == thesis_findings.BY_CONSTRUCTION:
                entry[5] += 1
            elif verdict != thesis_findings.NOT_RUN:
                entry[3] += 1
                if verdict == thesis_findings.REPRODUCED:
                    entry[2] += 1
                else:
                    entry[4].append((point.id, results.point_label(point.values)))
    return [
        (f, thesis, held, n, held / n if n else float("nan"), breaks, built)
        for f, thesis, held, n, breaks, built in table or []
    ]


def robustness_table(entries):
    body = []
    for f, thesis, held, n, share, breaks, built in entries:
        listed = "; ".join("%s (%s)" % b for b in breaks[:BREAKS_LISTED])
        if len(breaks) > BREAKS_LISTED:
            listed += "; ... and %d more" % (len(breaks) - BREAKS_LISTED)
        body.append(
            (
                f,
                thesis,
                "%d of %d" % (held, n) if n else "not measured",
                "%.0f %%" % (100 * share) if n else "—",
                listed or "—",
                built or "—",
            )
        )
    return report.md_table(
        ("finding", "thesis (ch. 3)", "reproduced at", "share", "breaks at", "holds by construction at"), body
    )


def _axis(values):
    """(labels, index of each value): a parameter's distinct values, or BINS quantile bins of many numbers."""
    distinct = sorted(set(values), key=lambda v: (isinstance(v, str), v))
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in distinct)
    if not numeric or len(distinct) <= BINS:
        return [str(v) for v in distinct], [distinct.index(v) for v in values]
    edges = np.quantile(np.asarray(values, float), np.linspace(0, 1, BINS + 1))
    index = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, BINS - 1)
    return ["%.3g-%.3g" % (edges[i], edges[i + 1]) for i in range(BINS)], [int(i) for i in index]


def _value(row, name):
    raw = row[name]
    try:
        number = float(raw)
    except ValueError:
        return raw
    return int(number) if number.is_integer() and "." not in raw else number


def heatmap(rows, a, b, path):
    """Success rate and mean time per architecture over parameters a (x) and b (y, None: one row)."""
    ex_rows = results.ok_rows(rows)
    archs = analysis.present_archs(ex_rows)
    xlabels, xi = _axis([_value(r, a) for r in ex_rows])
    ylabels, yi = _axis([_value(r, b) for r in ex_rows]) if b else (["all"], [0] * len(ex_rows))
    fig, axes = figures.new_figure(2, len(archs), width=3.0 + 0.3 * len(xlabels), height=2.2 + 0.3 * len(ylabels))
    for col, arch in enumerate(archs):
        for row, (metric, label, cmap) in enumerate(
            (("success", "success rate", "viridis"), ("time_s", "mean time [s]", "magma_r"))
        ):
            grid = np.full((len(ylabels), len(xlabels)), np.nan)
            for y in range(len(ylabels)):
                for x in range(len(xlabels)):
                    cell = [r[metric] for r, i, j in zip(ex_rows, xi, yi) if r["arch"] == arch and i == x and j == y]
                    if cell:
                        grid[y, x] = np.mean(cell)
            ax = axes[row, col]
            image = ax.imshow(
                grid,
                origin="lower",
                aspect="auto",
                cmap=cmap,
                **({"vmin": 0.0, "vmax": 1.0} if metric == "success" else {}),
            )
            for (y, x), v in np.ndenumerate(grid):
                if np.isfinite(v):
                    ax.text(
                        x,
                        y,
                        "%.2f" % v if metric == "success" else "%.1f" % v,
                        ha="center",
                        va="center",
                        fontsize=7,
                        color="white" if metric == "success" and v < 0.5 else "black",
                    )
            ax.set_xticks(range(len(xlabels)), xlabels, rotation=45, fontsize=7, ha="right")
            ax.set_yticks(range(len(ylabels)), ylabels, fontsize=7)
            ax.set_xlabel(a, fontsize=8)
            ax.set_ylabel(b or "", fontsize=8)
            ax.set_title("%s: %s" % (thesis_findings.LABELS.get(arch, arch), label), fontsize=9)
            fig.colorbar(image, ax=ax, shrink=0.8)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig.savefig(path, dpi=90)
    return path


def _file_name(*names):
    return "heat_" + "__".join(re.sub(r"[^A-Za-z0-9_.-]", "_", n) for n in names if n) + ".png"


def analyse(spec, out_root=results.RESULTS_DIR):
    """figures/ and report.md of results/<sweep>/ from sweep.csv; None without a complete point."""
    out_dir = os.path.join(out_root, spec["name"])
    rows = results.read_trials_csv(os.path.join(out_dir, "sweep.csv"))
    complete, incomplete = complete_points(spec, rows)
    if not complete:
        return None
    done = [r for _, g in complete for r in g]
    swept = [n for n in spec["parameters"] if len({r[n] for r in done}) > 1]
    pairs = list(itertools.combinations(swept, 2)) or [(n, None) for n in swept]
    drawn = [heatmap(done, a, b, os.path.join(out_dir, "figures", _file_name(a, b))) for a, b in pairs]
    entries = robustness(spec, complete, out_dir)
    total = len(spec["points"])
    parts = [
        "# Sweep `%s`\n" % spec["name"],
        "%d of %d points complete (%d trials)%s; sampling: %s%s. Each point runs suite trials through "
        "the real node graph (hybrid_sa.campaigns.sweep); generated from `sweep.csv`.\n"
        % (
            len(complete),
            total,
            len(done),
            ", incomplete: %s" % ", ".join(incomplete) if incomplete else "",
            spec.get("sampling", "grid"),
            ", seed %s" % spec.get("seed", 0) if spec.get("sampling") == "random" else "",
        ),
        "## Robustness of chapter 3's findings\n",
        "Share of the complete points where each finding is reproduced (hybrid_sa.campaigns.findings' rules) among "
        "those where it was measured, the points where it breaks, and how many points hold it by "
        "construction of their protocol (left out of the share).\n",
        robustness_table(entries),
        "",
        "## Points\n",
        report.md_table(
            ("point",) + tuple(spec["parameters"]) + ("trials", "successes", "mean time [s]"),
            [
                (p.id,)
                + tuple(p.values[n] for n in spec["parameters"])
                + (len(g), sum(int(r["success"]) for r in g), "%.2f" % np.mean([float(r["time_s"]) for r in g]))
                for p, g in complete
            ],
        ),
        "",
        "## Heatmaps\n",
    ]
    parts += ["![%s](%s)\n" % (os.path.basename(f), os.path.relpath(f, out_dir)) for f in drawn]
    path = os.path.join(out_dir, "report.md")
    with open(path, "w") as f:
        f.write("\n".join(parts))
    return path

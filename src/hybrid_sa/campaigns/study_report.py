"""The report of the human study (thesis 3.6, Fig. 3.19-3.28) from a study folder's trials.csv and series/.

Per part: the gripper's paths per architecture (Fig. 3.19/3.22/3.25, collisions as black squares),
mean times with the collisions (3.20/3.23/3.26), mean direction changes (3.21/3.24/3.27), and for the
3D parts the height over normalised time (the "position over time" beside Fig. 3.22); over all parts
the scatter of time against direction changes with a least-squares line per architecture (3.28).
Every finding of 3.6 (config/study.yaml `findings`, for and against Hybrid) is checked against the data by
its rule (RULES, check_finding): reproduced, not reproduced, holds by construction of the protocol (the
yaml says why), not run or not measured; collision findings both ways (every contact; obstacles only).
Significance (decided here): a participant's trials of two architectures are not paired (other
order, other repetitions), so the architectures of a part are compared with the Kruskal-Wallis test
and pairwise with the two-sided Mann-Whitney U test (scipy.stats), each only when every group has at
least min_trials_for_tests trials; nothing is corrected for multiple comparisons (the p-values are
shown as they are).
"""

import math
import os
from itertools import combinations
from types import SimpleNamespace

import numpy as np

from hybrid_sa.campaigns import analysis, figures
from hybrid_sa.campaigns.findings import LABELS as ARCH_LABELS
from hybrid_sa.campaigns.report import md_table

MEASURES = {
    "time_s": "time [s]",
    "direction_changes": "direction changes",
    "success": "success (within 3 cm)",
    "collisions": "collisions, every contact",
    "obstacle_collisions": "collisions, obstacles only",
    "cube_collisions": "collisions with the goal cubes",
    "gripper_obstacle_collisions": "the gripper's collisions with obstacles",
    "path_direction_changes": "direction changes of the gripper's path",
}
COUNTINGS = (
    "collisions",
    "obstacle_collisions",
)  # every contact; obstacles only: a collision finding is judged both ways
COLLISION_MEASURES = COUNTINGS + ("gripper_obstacle_collisions",)
ARCH_COLOURS = {"none": "tab:gray", "sc": "tab:orange", "direct": "tab:green", "hybrid": "tab:purple"}
FIGURES = {1: ("3.19", "3.20", "3.21"), 2: ("3.22", "3.23", "3.24"), 3: ("3.25", "3.26", "3.27")}
REPRODUCED, NOT_REPRODUCED = "reproduced", "not reproduced"
BY_CONSTRUCTION = "holds by construction of the protocol"
NOT_RUN, NOT_MEASURED = "not run", "not measured"


def _mean(values):
    return float(np.mean(values)) if len(values) else math.nan


def arch_means(rows, measure):
    return {a: _mean([r[measure] for r in rows if r["arch"] == a]) for a in analysis.present_archs(rows)}


def _values(rows, arch, measure):
    """The measure of arch's rows (of every row for arch "all")."""
    return [r[measure] for r in rows if arch in ("all", r["arch"])]


def _below(a, b):
    """a < b, None when either is nan (the rule cannot be computed)."""
    return None if math.isnan(a) or math.isnan(b) else a < b


def goal_spread(rows, arch, measure):
    """Largest minus smallest of arch's per-goal means; nan with fewer than two goals."""
    goals = sorted({r["goal"] for r in rows if r["arch"] == arch})
    means = [_mean(_values([r for r in rows if r["goal"] == g], arch, measure)) for g in goals]
    return max(means) - min(means) if len(means) >= 2 else math.nan


def intercept(rows, arch, measure):
    """Intercept of the least-squares line of measure against time_s over arch's trials (Fig. 3.28); nan without one."""
    t, y = (np.array(_values(rows, arch, m), dtype=float) for m in ("time_s", measure))
    return float(np.polyfit(t, y, 1)[1]) if len(t) >= 2 and np.ptp(t) > 0 else math.nan


# rule: (what it needs besides arch: "others" the other architectures, "other" the named one; whether it holds,
# True / False / None when it cannot be computed). c: the finding's case (_case); config/study.yaml says each one.
RULES = {
    "lowest": ("others", lambda c: c.mean < min(c.others)),
    "highest": ("others", lambda c: c.mean > max(c.others)),
    "only_nonzero": ("others", lambda c: c.mean > 0 and all(v == 0 for v in c.others)),
    "zero": ("", lambda c: c.mean == 0),
    "nonzero": ("", lambda c: c.mean > 0),
    "every": ("", lambda c: min(c.values) > 0),
    "most_zero": ("", lambda c: sum(v == 0 for v in c.values) > len(c.values) / 2),
    "lower_than": ("other", lambda c: c.mean < c.other),
    "close": ("other", lambda c: abs(c.mean - c.other) <= c.finding["tolerance"] * max(abs(c.mean), abs(c.other))),
    "goal_spread_below": ("other", lambda c: _below(*(goal_spread(c.rows, a, c.measure) for a in c.pair))),
    "intercept_below": ("other", lambda c: _below(*(intercept(c.rows, a, c.measure) for a in c.pair))),
}
DERIVED = {"goal_spread_below": ("spread between goals", goal_spread), "intercept_below": ("intercept", intercept)}


def _case(finding, rows, means):
    """What a rule reads: the finding, its rows, arch's values and mean, the other architectures' means."""
    arch, other = finding["arch"], finding.get("other")
    values = _values(rows, arch, finding["measure"])
    return SimpleNamespace(
        finding=finding,
        rows=rows,
        measure=finding["measure"],
        pair=(arch, other),
        values=values,
        mean=_mean(values),
        others=[v for a, v in means.items() if a != arch],
        other=means.get(other),
    )


def select(finding, rows):
    """The rows a finding is about: its part (or all) and, when it names one, its goal."""
    return [r for r in rows if finding["part"] in ("all", r["part"]) and finding.get("goal", r["goal"]) == r["goal"]]


def countings(finding):
    """The finding as judged: one on collisions also on every contact and on obstacles only (the thesis does not
    say which contacts it counts); the protocol's reason stays with the measure it was declared for."""
    if finding["measure"] not in COLLISION_MEASURES:
        return [finding]
    plain = {k: v for k, v in finding.items() if k != "by_construction"}
    return [finding] + [dict(plain, measure=m) for m in COUNTINGS if m != finding["measure"]]


def check_finding(finding, rows):
    """(measured text, verdict, why) of one finding on study_rows: verdict reproduced, not reproduced, holds by
    construction of the protocol, not run (no trials of the part, goal or an architecture) or not measured."""
    sel, m = select(finding, rows), finding["measure"]
    if not sel:
        return "no trials", NOT_RUN, ""
    lacking = sum(r.get(m) is None for r in sel)
    if lacking:
        return "no %s" % MEASURES[m], NOT_MEASURED, finding.get("note", "%d of %d trials lack it" % (lacking, len(sel)))
    means = arch_means(sel, m)
    text = ", ".join("%s %.2f" % (ARCH_LABELS[a], v) for a, v in means.items())
    needs, holds = RULES[finding["rule"]]
    named = [finding["arch"]] + ([finding["other"]] if needs == "other" else [])
    missing = [ARCH_LABELS[a] for a in named if a != "all" and a not in means]
    if missing:
        return text, NOT_RUN, "no trials of " + " or ".join(missing)
    if needs == "others" and len(means) < 2:
        return text, NOT_RUN, "no other architecture"
    if finding["rule"] in DERIVED:
        label, fn = DERIVED[finding["rule"]]
        text += "; %s: %s" % (label, ", ".join("%s %.2f" % (ARCH_LABELS[a], fn(sel, a, m)) for a in named))
    verdict = holds(_case(finding, sel, means))
    if verdict is None:
        return text, NOT_RUN, "too few trials or goals for the rule"
    return (text,) + _verdict(verdict, finding.get("by_construction"))


def _verdict(holds, declared):
    """(verdict, why) from whether the rule holds and the protocol's declaration ({outcome, why} or None)."""
    if declared is None:
        return (REPRODUCED if holds else NOT_REPRODUCED), ""
    if holds != (declared["outcome"] == "holds"):
        return (
            REPRODUCED if holds else NOT_REPRODUCED
        ), "against the protocol's construction, to be looked into: " + declared["why"]
    return (BY_CONSTRUCTION if holds else NOT_REPRODUCED), "by construction of the protocol: " + declared["why"]


def tests(rows, min_trials):
    """Kruskal-Wallis over the architectures and Mann-Whitney U per pair, per part and measure."""
    from scipy import stats

    out = []
    for part in sorted({r["part"] for r in rows}):
        sel = [r for r in rows if r["part"] == part]
        archs = analysis.present_archs(sel)
        for m in ("time_s", "direction_changes"):
            groups = {a: np.array([r[m] for r in sel if r["arch"] == a], dtype=float) for a in archs}
            sizes = ", ".join("%s %d" % (ARCH_LABELS[a], len(g)) for a, g in groups.items())
            enough = all(len(g) >= min_trials for g in groups.values())
            if not enough or len(groups) < 2:
                out.append((part, MEASURES[m], "all", sizes, "", "too few trials (< %d per architecture)" % min_trials))
                continue
            pooled = np.concatenate(list(groups.values()))
            if np.all(pooled == pooled[0]):
                out.append((part, MEASURES[m], "Kruskal-Wallis", sizes, "", "all values equal"))
                continue
            res = stats.kruskal(*groups.values())
            out.append((part, MEASURES[m], "Kruskal-Wallis", sizes, "H=%.2f" % res.statistic, "%.3g" % res.pvalue))
            for a, b in combinations(archs, 2):
                res = stats.mannwhitneyu(groups[a], groups[b], alternative="two-sided")
                out.append(
                    (
                        part,
                        MEASURES[m],
                        "Mann-Whitney U, %s vs %s" % (ARCH_LABELS[a], ARCH_LABELS[b]),
                        "%d, %d" % (len(groups[a]), len(groups[b])),
                        "U=%.1f" % res.statistic,
                        "%.3g" % res.pvalue,
                    )
                )
    return out


def summary_table(rows):
    body = []
    for s in analysis.summary(rows):
        sel = [r for r in rows if (r["sim"], r["arch"], r["goal"]) == (s["sim"], s["arch"], s["goal"])]
        body.append(
            (
                s["sim"][4:],
                s["world"],
                ARCH_LABELS[s["arch"]],
                s["goal"],
                s["n"],
                s["successes"],
                "%.2f" % s["time_mean"],
                "%.2f" % s["time_std"],
                s["collisions"],
                s["colliding_trials"],
                "%.2f" % s["direction_changes"],
                "%.3f" % _mean([r["final_distance_m"] for r in sel]),
            )
        )
    return md_table(
        (
            "part",
            "world",
            "architecture",
            "goal",
            "n",
            "successes",
            "mean time [s]",
            "std [s]",
            "collisions",
            "colliding trials",
            "direction changes",
            "final distance [m]",
        ),
        body,
    )


# --- figures (matplotlib's object API, as hybrid_sa.campaigns) -------------------------------
def figure_direction_changes(rows, sim, path):
    """Fig. 3.21/3.24/3.27: mean direction changes (std bars) per architecture, one plot per goal."""
    goals = analysis.unique_in_order(r["goal"] for r in rows if r["sim"] == sim)
    fig, axes = figures.new_figure(1, max(1, len(goals)), width=3.0)
    for ax, goal in zip(axes[0], goals):
        sel = [r for r in rows if r["sim"] == sim and r["goal"] == goal]
        archs = analysis.present_archs(sel)
        values = [[r["direction_changes"] for r in sel if r["arch"] == a] for a in archs]
        x = np.arange(len(archs))
        ax.bar(
            x,
            [np.mean(v) for v in values],
            yerr=[np.std(v) for v in values],
            capsize=3,
            color=[ARCH_COLOURS[a] for a in archs],
        )
        ax.set_xticks(x)
        ax.set_xticklabels([ARCH_LABELS[a] for a in archs], fontsize=7)
        ax.set_title("%s %s: direction changes" % (sim, goal), fontsize=9)
        ax.set_ylabel("direction changes of v_in")
    fig.savefig(path, dpi=110)


def figure_scatter(rows, path):
    """Fig. 3.28: every trial's time against its direction changes, a least-squares line per architecture."""
    fig, axes = figures.new_figure(1, 1, width=5.0, height=3.8)
    ax = axes[0, 0]
    for a in analysis.present_archs(rows):
        t = np.array([r["time_s"] for r in rows if r["arch"] == a])
        d = np.array([r["direction_changes"] for r in rows if r["arch"] == a], dtype=float)
        ax.plot(t, d, "o", color=ARCH_COLOURS[a], ms=4, label=ARCH_LABELS[a])
        if len(t) >= 2 and np.ptp(t) > 0:
            slope, intercept = np.polyfit(t, d, 1)
            xs = np.array([t.min(), t.max()])
            ax.plot(xs, intercept + slope * xs, "-", color=ARCH_COLOURS[a], lw=1.5)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("direction changes")
    ax.legend(fontsize=7)
    ax.set_title("All trials with user control (least-squares line per architecture)", fontsize=9)
    fig.savefig(path, dpi=110)


def make_figures(rows, series, folder):
    """{caption: relative path} of every figure of the report."""
    fig_dir = os.path.join(folder, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    made = {}
    for part in sorted({r["part"] for r in rows}):
        sim = "part%d" % part
        paths, times, changes = FIGURES.get(part, ("", "", ""))
        planar = all(
            np.allclose(np.nan_to_num(series[r["trial_id"]].get("v_in_z", np.zeros(1))), 0)
            for r in rows
            if r["part"] == part and r["trial_id"] in series
        )
        jobs = [
            ("paths", figures.figure_trajectories, (rows, series, sim), "Fig. %s: gripper paths" % paths),
            ("times", figures.figure_times, (rows, sim), "Fig. %s: mean times and collisions" % times),
            ("direction_changes", figure_direction_changes, (rows, sim), "Fig. %s: direction changes" % changes),
        ]
        if not planar:
            jobs.append(
                ("z", figures.figure_z, (rows, series, sim), "beside Fig. %s: gripper height over time" % paths)
            )
        for kind, fn, args, caption in jobs:
            name = "%s_%s.png" % (sim, kind)
            fn(*args, os.path.join(fig_dir, name))
            made["part %d, %s" % (part, caption)] = os.path.join("figures", name)
    figure_scatter(rows, os.path.join(fig_dir, "all_time_vs_direction_changes.png"))
    made["all parts, Fig. 3.28: time against direction changes"] = os.path.join(
        "figures", "all_time_vs_direction_changes.png"
    )
    return made


# --- report ------------------------------------------------------------------------------------
FINDINGS_TEXT = (
    "Every finding of 3.6, for and against Hybrid, checked by its rule on the architectures' means "
    "(config/study.yaml says each rule). A finding on collisions is judged both ways: every contact "
    '(any link with an obstacle or a goal cube) and obstacles only. "%s": the rule holds and the '
    "protocol makes it inevitable (why; a finding the protocol makes impossible is not reproduced, why "
    'beside it); "%s": the part, goal or an architecture has no finished '
    'trial; "%s": the trials lack the measure (why).\n' % (BY_CONSTRUCTION, NOT_RUN, NOT_MEASURED)
)


def findings_table(findings, rows):
    """The table rows of the findings, each as judged (countings), with its verdict."""
    return [
        (f["part"], f["figure"], f["claim"], f.get("goal", "all"), MEASURES[f["measure"]]) + check_finding(f, rows)
        for finding in findings
        for f in countings(finding)
    ]


# What a simulated participant's verdicts rest on (hybrid_sa.inputs.sim_operator); printed wherever one's rows are.
SIMULATED_OPERATOR = (
    "The simulated operator knows every obstacle's true footprint (read from the world file) and keeps its "
    "clearance from it without error; only its view of the gripper is imperfect. Without assistance it therefore "
    "meets an obstacle only when that misjudgement or an overshoot exceeds its clearance, so a finding that No "
    "Assist does not collide, and hence that SC Only is the only one that collides, is partly built into the "
    "operator, not measured; only trials with people test it."
)


def render(title, rows, series, folder, cfg, intro):
    if not rows:
        text = "# %s\n\nNo finished trials yet.\n" % title
    else:
        figures = make_figures(rows, series, folder)
        parts = [
            "# %s\n" % title,
            intro,
            "",
            "## The thesis's findings of 3.6 and these trials\n",
            FINDINGS_TEXT,
            md_table(
                ("part", "figure", "thesis", "goal", "measure", "measured (mean per architecture)", "verdict", "why"),
                findings_table(cfg["findings"], rows),
            ),
            "",
            "## Per part, architecture and goal\n",
            summary_table(rows),
            "",
            "## Significance\n",
            "Kruskal-Wallis over the architectures of a part, then two-sided Mann-Whitney U per pair (unpaired "
            "trials), only with at least %d trials per architecture; uncorrected p-values.\n"
            % cfg["min_trials_for_tests"],
            md_table(("part", "measure", "test", "n", "statistic", "p"), tests(rows, cfg["min_trials_for_tests"])),
            "",
            "## Figures\n",
        ]
        parts += ["**%s**\n\n![%s](%s)\n" % (cap, cap, rel) for cap, rel in figures.items()]
        text = "\n".join(parts)
    path = os.path.join(folder, "report.md")
    with open(path, "w") as f:
        f.write(text)
    return path


def write_report(folder, cfg, meta, rows):
    """report.md (and figures/) of one participant's study folder (meta: its study.json, rows: study.study_rows)."""
    sources = sorted({r["source"].split(" seed")[0] for r in rows})
    intro = (
        "Participant %s (%s), study seed %d; %d finished trials from %s. Generated by `run_experiments study` "
        "from `trials.csv` and `series/`; the plan and its order are in `plan.csv`."
        % (
            meta["participant"],
            "simulated operator %s" % meta["operator"] if meta["operator"] else "a person",
            meta["seed"],
            len(rows),
            ", ".join(sources) or "nothing yet",
        )
    )
    if meta["operator"]:
        intro += "\n\n" + SIMULATED_OPERATOR
    return render(
        "Human study (thesis 3.6): %s" % meta["participant"],
        rows,
        analysis.load_all_series(folder, rows),
        folder,
        cfg,
        intro,
    )


def report_all(study_root, cfg, folders):
    """report.md over every participant's folder of study_root: folders [(folder, its study.study_rows)]."""
    rows, series = [], {}
    for folder, mine in folders:
        rows += mine
        series.update(analysis.load_all_series(folder, mine))
    people = sorted({r["participant"] for r in rows})
    intro = "%d participants (%s), %d finished trials; their rows together in `trials.csv`." % (
        len(people),
        ", ".join(people),
        len(rows),
    )
    if any(p.startswith(cfg["simulated_prefix"]) for p in people):
        intro += "\n\n" + SIMULATED_OPERATOR
    return render("Human study (thesis 3.6): all participants", rows, series, study_root, cfg, intro)

"""report.md of a suite: provenance, headline, the thesis's findings (config/experiments/
thesis_findings.yaml, via hybrid_sa.campaigns.findings) against the run, failure mechanisms, trade-off, tables
and figures; analyse() makes it all from trials.csv and series/."""

import math
import os
from collections import OrderedDict

import numpy as np

from hybrid_sa.campaigns import findings as thesis_findings
from hybrid_sa.campaigns.analysis import (
    load_all_series,
    present_archs,
    protocols,
    provenance_cell,
    row_provenances,
    significance,
    summary,
    trial_order_key,
    unique_in_order,
    with_collision_split,
)
from hybrid_sa.campaigns.figures import figure_failures, make_figures
from hybrid_sa.campaigns.findings import LABELS as ARCH_LABELS
from hybrid_sa.campaigns.mechanisms import VELOCITIES, mean_finite, mechanism_counts, mechanisms, planar_speed
from hybrid_sa.campaigns.results import RESULTS_DIR, ok_rows, read_results, read_timing_csv, read_trials_csv
from hybrid_sa.campaigns.suite import ARCH_ORDER, ablations, launch_extra, suite_path
from hybrid_sa.protocol import provenance as prov
from hybrid_sa.protocol.params import load_defaults, load_yaml

PROTOCOL_SUITES = ("thesis", "physical")  # the two protocols, side by side in every report


def md_table(header, body):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in body]
    return "\n".join(lines)


def headline_table(rows):
    """Per sim and architecture: trials, successes, mean time, collisions (the README's table); rows of
    several provenances add a column naming each group's."""
    mixed = len(row_provenances(rows)) > 1
    body = []
    for sim in sorted({r["sim"] for r in rows}):
        for arch in present_archs([r for r in rows if r["sim"] == sim]):
            g = [r for r in rows if r["sim"] == sim and r["arch"] == arch]
            body.append(
                (
                    sim,
                    ARCH_LABELS.get(arch, arch),
                    len(g),
                    sum(r["success"] for r in g),
                    "%.2f" % np.mean([r["time_s"] for r in g]),
                    sum(r["collisions"] for r in g),
                )
                + ((provenance_cell(g),) if mixed else ())
            )
    return md_table(
        ("sim", "architecture", "trials", "successes", "mean time [s]", "collisions")
        + (("provenance",) if mixed else ()),
        body,
    )


def _mixed_note(rows, what):
    """A line saying which provenances the rows of one table or figure mix (None for one)."""
    if len(row_provenances(rows)) < 2:
        return None
    return "*Mixed provenance: %s come from %s.*\n" % (what, provenance_cell(rows))


def provenance_section(rows, out_dir):
    """The report's header on provenance: the one record's summary, or a table of the mixed ones and why."""
    records_dir = os.path.join(out_dir, "provenance")
    records = prov.load_records(records_dir)
    ids = row_provenances(rows)

    def described(pid):
        rec = records.get(pid)
        return prov.summary(rec) if rec else "its record (provenance/%s.json) is missing" % pid

    if len(ids) == 1:
        [(pid, n)] = ids.items()
        return [
            "## Provenance\n",
            "All %d finished rows have provenance `%s` (`provenance/%s.json`): %s.\n" % (n, pid, pid, described(pid)),
        ]
    notes = prov.mixed_notes(records_dir)
    why = (
        "mixed explicitly with `--allow-mixed` (%s; `provenance/mixed.json`)" % ", ".join(n["time"] for n in notes)
        if notes
        else "mixed without `--allow-mixed` (was trials.csv edited by hand?)"
    )
    first = records.get(next(iter(ids)))
    body = []
    for pid, n in ids.items():
        changed = prov.differences(first, records[pid]) if first and pid in records else []
        body.append(
            ("`%s`" % pid, n, described(pid), "; ".join(changed[:8] + (["..."] if len(changed) > 8 else [])) or "-")
        )
    return [
        "## Provenance\n",
        "**Mixed provenance**: the %d finished rows come from %d states of code, configuration and software, "
        "%s. Every table and figure below says which it mixes.\n" % (len(rows), len(ids), why),
        md_table(("provenance", "rows", "code, configuration, versions", "differs from the first by"), body),
        "",
    ]


def timing_summary(timings):
    """One line: trials, mean wall per trial (launch wall shared by its trials), start-up and ticking."""

    def mean(values):
        values = [v for v in values if v is not None]
        return np.mean(values) if values else math.nan

    per_trial = mean([t["launch_wall_s"] / t["trials_in_launch"] for t in timings if "launch_wall_s" in t])
    ticks, ticking = mean([t.get("ticks") for t in timings]), mean([t.get("ticking_wall_s") for t in timings])
    launches = {(t.get("port"), t.get("launch_wall_s"), t.get("port_retries")) for t in timings}
    return (
        "%d trials: %.1f s wall per trial on average, of which %.1f s from the supervisor's start (or the "
        "reset) to the first tick and %.1f s ticking (%.0f ticks/s, %.1fx real time at 60 Hz); %d launch "
        "retries for a port another process took"
        % (
            len(timings),
            per_trial,
            mean([t.get("startup_wall_s") for t in timings]),
            ticking,
            ticks / ticking,
            ticks / ticking / 60.0,
            sum(r or 0 for _, _, r in launches),
        )
    )


def _collisions_text(g):
    """'N coll.' and, where every trial has the breakdown, '(obstacles n, by the gripper m)'."""
    text = "%d coll." % sum(r["collisions"] for r in g)
    if g and all(r.get("obstacle_collisions") is not None for r in g):
        text += " (obst. %d, gripper %d)" % (
            sum(r["obstacle_collisions"] for r in g),
            sum(r["gripper_obstacle_collisions"] for r in g),
        )
    return text


def _cell(g):
    if not g:
        return "not run"
    return "%d/%d, %.2f s, %s" % (
        sum(r["success"] for r in g),
        len(g),
        np.mean([r["time_s"] for r in g]),
        _collisions_text(g),
    )


def protocols_table(out_root, stated, suites=PROTOCOL_SUITES):
    """Per sim and architecture: what the thesis states, then successes/trials, mean time, collisions of
    each protocol suite found under out_root (ablations left out)."""
    found = OrderedDict()
    for name in suites:
        rows = ok_rows(read_trials_csv(os.path.join(out_root, name, "trials.csv")))
        found[name] = with_collision_split(
            [r for r in rows if r["sim"] not in ablations(_suite_or_empty(name))], os.path.join(out_root, name)
        )
    keys = sorted(
        {(r["sim"], r["arch"]) for rows in found.values() for r in rows},
        key=lambda k: (k[0], ARCH_ORDER.index(k[1]) if k[1] in ARCH_ORDER else 9),
    )
    body = [
        (sim, ARCH_LABELS.get(arch, arch), (stated.get(sim) or {}).get(arch, "—"))
        + tuple(_cell([r for r in rows if r["sim"] == sim and r["arch"] == arch]) for rows in found.values())
        for sim, arch in keys
    ]
    return md_table(("sim", "architecture", "thesis (ch. 3)") + tuple("`%s`" % n for n in found), body)


def _suite_or_empty(name):
    try:
        return load_yaml(suite_path(name))
    except OSError:
        return {}


def with_ca_input(rows, suite):
    """Rows with ca_input: v_sc in direct (Fig. 3.2) and where the experiment's launch_args say so, else v_in."""
    fed = {exp["sim"]: dict(launch_extra(suite, exp)).get("ca_input") for exp in suite.get("experiments", [])}
    return [dict(r, ca_input="v_sc" if r["arch"] == "direct" or fed.get(r["sim"]) == "v_sc" else "v_in") for r in rows]


def findings_rows(data, rows, tests, series, found, protocol):
    """hybrid_sa.campaigns.findings.compare's rows with "not reproduced" in bold."""
    return [
        row[:3] + ("**%s**" % row[3] if row[3] == thesis_findings.NOT_REPRODUCED else row[3],) + row[4:]
        for row in thesis_findings.compare(data, rows, tests, series, found, protocol)
    ]


def mechanism_section(rows, found):
    """Per sim: each architecture's failures by mechanism, then one line per failed trial with its numbers."""

    def num(x, fmt="%.2f"):
        return fmt % x if np.isfinite(x) else "—"

    parts = []
    for sim in unique_in_order(r["sim"] for r in sorted(rows, key=trial_order_key)):
        g = [r for r in rows if r["sim"] == sim]
        lines = [
            "- %s (CA fed %s): %d of %d failed: %s; %s"
            % (
                ARCH_LABELS.get(a, a),
                ", ".join(sorted({r["ca_input"] for r in g if r["arch"] == a})) if a in ("direct", "hybrid") else "—",
                sum(not r["success"] for r in g if r["arch"] == a),
                sum(r["arch"] == a for r in g),
                mechanism_counts([r for r in g if r["arch"] == a], found),
                _collisions_text([r for r in g if r["arch"] == a]).replace("coll.", "collisions"),
            )
            for a in present_archs(g)
        ]
        failed = [r for r in sorted(g, key=trial_order_key) if r["trial_id"] in found]
        parts += ["### %s\n" % sim] + lines + [""]
        if failed:
            parts += [
                md_table(
                    (
                        "trial",
                        "mechanism",
                        "end: xy error [m]",
                        "end: z error [m]",
                        "closest in xy [m] at t [s], z error then [m]",
                        "mean w_ca",
                        "w_ca > 0.9",
                        "CA stops",
                        "mean alpha [rad]",
                    )
                    + tuple("|%s| [m/s]" % v for v in VELOCITIES),
                    [
                        (
                            r["trial_id"],
                            f["mechanism"],
                            num(f["xy_error_m"], "%.3f"),
                            num(f["z_error_m"], "%+.3f"),
                            "%.3f at %.1f, %+.3f" % (f["closest_xy_m"], f["closest_t_s"], f["closest_z_error_m"]),
                            num(f["w_ca_mean"]),
                            num(f["w_ca_high"]),
                            num(f["ca_stop_share"]),
                            num(f["alpha_mean"]),
                        )
                        + tuple(num(f[v + "_speed"], "%.3f") for v in VELOCITIES)
                        for r in failed
                        for f in [found[r["trial_id"]]]
                    ],
                ),
                "",
            ]
    return parts


def tradeoff_section(rows, found, suite, series):
    """For each ablation sim: its base sim's architectures and the ablation, what the CA followed, outcome."""
    parts = []
    for ablation, base in ablations(suite).items():
        body = []
        for sim in (base, ablation):
            for arch in ("direct", "hybrid"):
                g = [r for r in rows if r["sim"] == sim and r["arch"] == arch]
                if not g:
                    continue
                series_ca = [
                    mean_finite(planar_speed(series[r["trial_id"]], "v_ca")) for r in g if r["trial_id"] in series
                ]
                body.append(
                    (
                        sim,
                        ARCH_LABELS.get(arch, arch),
                        g[0]["ca_input"],
                        "%d/%d" % (sum(r["success"] for r in g), len(g)),
                        "%.2f" % np.mean([r["time_s"] for r in g]),
                        mechanism_counts(g, found),
                        "%.3f" % mean_finite(series_ca) if series_ca else "—",
                    )
                )
        parts += [
            "### %s: the CA fed v_in or v_sc\n" % base,
            md_table(
                (
                    "sim",
                    "architecture",
                    "CA fed",
                    "successes",
                    "mean time [s]",
                    "failures by mechanism",
                    "mean planar |v_ca| [m/s]",
                ),
                body,
            ),
            "",
        ]
    return parts


def write_report(
    suite_name,
    all_rows,
    out_dir,
    figures,
    tests,
    timings=None,
    suite=None,
    series=None,
    found=None,
    timings_of="this run",
):
    """report.md: provenance, headline, protocols and thesis side by side, findings, failure mechanisms, the
    CA-input trade-off, the values the thesis does not give, per-group table, tests, figures, failed trials."""
    suite = suite or {}
    series = series or {}
    found = found or {}
    abl = ablations(suite)
    every = with_collision_split(with_ca_input(ok_rows(all_rows), suite), out_dir)
    rows = [r for r in every if r["sim"] not in abl]
    errors = [r for r in all_rows if r.get("status") != "ok"]
    mixed = len(row_provenances(rows)) > 1
    data = thesis_findings.load_findings()
    protocol = ", ".join("%s:=%s" % kv for kv in launch_extra(suite, {})) or "sim.launch's defaults"
    parts = [
        "# Suite `%s`: chapter 3's experiments, measured against the thesis\n" % suite_name,
        "%d trials finished, %d failed to run. Generated by `run_experiments` from `trials.csv` and "
        "`series/`. Protocol: %s.%s\n"
        % (
            len(every),
            len(errors),
            protocol,
            " Ablations (reported in their own section, not in the statistics): %s."
            % ", ".join("%s of %s" % kv for kv in abl.items())
            if abl
            else "",
        ),
    ]
    parts += provenance_section(rows, out_dir) + [
        "## Headline\n",
        headline_table(rows),
        "",
        "## The thesis and both protocols side by side\n",
        "Each cell: successes/trials, mean time, collisions; `thesis` runs the thesis's protocol (ghost obstacles, "
        "planar CA, gripper just above the table), `physical` today's physics (docs/architecture.md \"Two "
        'protocols"); a suite not yet run shows "not run".\n',
        protocols_table(os.path.dirname(out_dir), data.get("headline", {})),
        "",
        "## The thesis's findings and this run\n",
        _mixed_note(rows, "the measured values"),
        "Each verdict by its measure's rule (hybrid_sa.campaigns.findings; a failure count within %d of the thesis's): "
        "*reproduced*, *not reproduced*, or *holds by construction of the protocol* where this suite's "
        "launch_args make the outcome inevitable whatever the trials do (thesis_findings.yaml "
        "`by_construction`; the why gives the reason); collisions are judged by one stated rule, the why "
        "gives what the others give. *Why* is read from the data: the failures' mechanisms (next section) "
        "and the time-outs.\n" % data.get("failure_tolerance", 2),
        md_table(
            ("finding", "thesis (ch. 3)", "measured", "verdict", "why (from the data and the protocol)"),
            findings_rows(data, rows, tests, series, found, protocols(suite)),
        ),
        "",
        "## Failure mechanisms, read from the series\n",
        "Each failed trial is classed by where it ended (hybrid_sa.campaigns.mechanisms: `wrong goal`; `z short`: at the "
        "goal in the plane, not in 3D; `overshot`: it was there in the plane, or ended past the goals' row; `stopped in front` / `moving in front` of the obstacles; `between "
        "obstacles`; `past, too slow`) with what the nodes did: w_ca (hybrid), the share of ticks the CA "
        "stopped a moving input, the mean intervention angle, and the planar speeds of v_in, v_sc, v_ca and "
        "v_out (figures `*_failures.png`: those over time).\n",
    ]
    parts += mechanism_section(every, found)
    if abl:
        parts += [
            "## Trade-off: the CA fed v_in or v_sc\n",
            "In Hybrid the CA follows v_in (Fig. 2.3), in SC to CA v_sc (Fig. 3.2); the ablation feeds the "
            "hybrid's CA v_sc. The CA rescales its answer to its input's planar speed (|v_in| = the user's "
            "speed, |v_sc| faster where the SC assists).\n",
        ]
        parts += tradeoff_section(every, found, suite, series)
    parts += [
        "## Values the thesis does not give\n",
        "Ours as the configuration holds them now, whether each was tuned and on what, and where it comes "
        "from (config/experiments/thesis_findings.yaml).\n",
        md_table(("value", "ours", "tuned", "source"), thesis_findings.unstated_table(data)),
        "",
        "## Per world, architecture and goal\n",
        md_table(
            (
                "sim",
                "world",
                "architecture",
                "goal",
                "n",
                "successes",
                "time-outs",
                "mean time [s]",
                "std [s]",
                "collisions",
                "colliding trials",
                "direction changes",
            )
            + (("provenance",) if mixed else ()),
            [
                (
                    s["sim"],
                    s["world"],
                    ARCH_LABELS.get(s["arch"], s["arch"]),
                    s["goal"],
                    s["n"],
                    s["successes"],
                    s["timeouts"],
                    "%.2f" % s["time_mean"],
                    "%.2f" % s["time_std"],
                    s["collisions"],
                    s["colliding_trials"],
                    "%.2f" % s["direction_changes"],
                )
                + ((s["provenance"],) if mixed else ())
                for s in summary(rows)
            ],
        ),
        "",
        "## Significance of normalised times\n",
        "Times min-max normalised per (sim, world, goal) over the architectures (Fig. 3.18); "
        "%s.\n" % (tests[0]["test"] if tests else "Wilcoxon signed-rank"),
        _mixed_note(rows, "the normalised and paired times"),
        md_table(
            ("pair", "n", "mean a", "mean b", "W", "p"),
            [
                (
                    "%s vs %s" % (ARCH_LABELS.get(t["a"], t["a"]), ARCH_LABELS.get(t["b"], t["b"])),
                    t["n"],
                    "%.3f" % t["mean_a"],
                    "%.3f" % t["mean_b"],
                    "%.1f" % t["statistic"],
                    "%.3g" % t["p"],
                )
                for t in tests
            ],
        ),
        "",
        "## Figures\n",
    ]
    sims = {r["sim"] for r in rows}
    for cap, rel in figures.items():
        sim = cap.split(":")[0]  # "sim1: paths"; the normalised times show every sim
        shown = [r for r in rows if r["sim"] == sim] if sim in sims else rows
        parts.append("**%s**\n\n%s![%s](%s)\n" % (cap, _mixed_note(shown, "its rows") or "", cap, rel))
    if errors:
        parts += [
            "## Trials that failed to run\n",
            md_table(("trial", "reason"), [(r["trial_id"], r["reason"]) for r in errors]),
            "",
        ]
    if timings:
        parts += ["## Timing of %s\n" % timings_of, timing_summary(timings) + "\n"]
    with open(os.path.join(out_dir, "report.md"), "w") as f:
        f.write("\n".join(p for p in parts if p is not None))


def analyse(suite_name, out_root=RESULTS_DIR, timings=None, suite=None):
    """Figures and report.md from results/<suite>/trials.csv and series/ (the suite's YAML, by name
    unless given, tells its ablations and launch_args); the timing of this run's trials, or without them
    (--analyse-only) of every trial in the folder's timing.csv."""
    out_dir = os.path.join(out_root, suite_name)
    timings_of = "this run"
    timing_file = os.path.join(out_dir, "timing.csv")
    if timings is None and os.path.exists(timing_file):
        timings, timings_of = read_timing_csv(timing_file), "the trials (timing.csv: every run into this folder)"
    all_rows = read_results(out_dir)
    suite = suite if suite is not None else _suite_or_empty(suite_name)
    every = with_ca_input(ok_rows(all_rows), suite)
    if not every:
        return None
    rows = [r for r in every if r["sim"] not in ablations(suite)]
    tests = significance(rows)
    series = load_all_series(out_dir, every)
    trial = load_defaults("trial_supervisor")
    found = mechanisms(every, series, trial["pick_offset"], trial["success_radius"])
    figures = make_figures(rows, series, out_dir, tests)
    for sim in unique_in_order(r["sim"] for r in sorted(every, key=trial_order_key)):
        name = "%s_failures.png" % sim
        if figure_failures(every, series, found, sim, os.path.join(out_dir, "figures", name)):
            figures["%s: failed trials, speeds and w_ca over time" % sim] = os.path.join("figures", name)
    write_report(suite_name, all_rows, out_dir, figures, tests, timings, suite, series, found, timings_of)
    return os.path.join(out_dir, "report.md")

"""Chapter 3's findings against a suite's trials, and the values the thesis does not give (ROS-free).

Both come from config/experiments/thesis_findings.yaml (data, not code): each finding names a
measure of MEASURES and its arguments; each measure returns what the run measured, whether that
reproduces the thesis (its rule in its docstring) and, where it does not, why, read from the data
(the failure mechanisms of hybrid_sa.campaigns.mechanisms, the time-outs behind a mean).

The verdict is one of VERDICTS. A finding's `by_construction` (reason, and `when`: the sim.launch
arguments under which it applies) declares that the protocol makes its outcome inevitable whatever
the trials do; compare() learns the protocol of each sim from the suite's launch_args (`protocol`:
{sim: {argument: value}}, experiments.analysis.protocols) and, where every sim the finding judges
runs under `when`, gives "holds by construction of the protocol" instead of "reproduced" (or "not
reproduced" with the reason, when the protocol forces the opposite of the thesis). With `part`, only
that part of the finding is forced: the verdict stays the measure's, the why names the part.
Node parameters a sweep sets directly are not seen: there the measured verdict stands.
"""

import numpy as np

from hybrid_sa.campaigns.mechanisms import mechanism_counts
from hybrid_sa.protocol.params import config_path, load_yaml

LABELS = {
    "none": "No Assist",
    "sc": "SC Only",
    "direct": "SC to CA",
    "hybrid": "Hybrid",
    "hybrid_goal": "Hybrid goal-aware",
}
SAME_PATH_TOLERANCE = 1e-3  # [m] two trials' paths are "the same" when no tick is farther apart
REPRODUCED, NOT_REPRODUCED, BY_CONSTRUCTION, NOT_RUN = (
    "reproduced",
    "not reproduced",
    "holds by construction of the protocol",
    "not run",
)
VERDICTS = (REPRODUCED, NOT_REPRODUCED, BY_CONSTRUCTION, NOT_RUN)
# Collision counts of a row (experiments.analysis.with_collision_split), the thesis's marking first
COLLISION_RULES = (
    ("gripper_obstacle_collisions", "gripper-obstacle contacts"),
    ("obstacle_collisions", "contacts with obstacles (any link)"),
    ("collisions", "every contact"),
)


def load_findings(path=None):
    return load_yaml(path or config_path("experiments", "thesis_findings.yaml"))


def compared_pairs(findings=None):
    """The architecture pairs whose normalised times the thesis compares (Fig. 3.18): its p_value findings', in order."""
    return tuple(tuple(f["pair"]) for f in (findings or load_findings())["findings"] if f["measure"] == "p_value")


def select_rows(rows, sims=None, arch=None, world=None, sim=None):
    sims = set(sims or ([sim] if sim else []))
    return [
        r
        for r in rows
        if (not sims or r["sim"] in sims)
        and (arch is None or r["arch"] == arch)
        and (world is None or r["world"] == world)
    ]


def _label(arch):
    return LABELS.get(arch, arch)


def _sc_alone(rows, key):
    """({arch: (collisions, colliding trials, trials)}, verdict) of only_sc_collides counted by row key `key`."""
    counts = {
        a: (sum(r[key] for r in g), sum(r[key] > 0 for r in g), len(g))
        for a in ("sc", "direct", "hybrid")
        for g in [select_rows(rows, arch=a)]
        if g
    }
    if "sc" not in counts:
        return counts, NOT_RUN
    alone = counts["sc"][1] > 0 and not any(counts[a][1] for a in ("direct", "hybrid") if a in counts)
    return counts, REPRODUCED if alone else NOT_REPRODUCED


def only_sc_collides(ctx, sims):
    """Reproduced when SC Only collided in some trial and neither SC to CA nor Hybrid in any, counted
    by the gripper's contacts with obstacles: the thesis marks collisions on the gripper's path, the
    obstacle drawn "with the collision distance around it" (Fig. 3.5, 3.7). The why gives what the
    rule gives counting contacts of any link with obstacles, and every contact (arm links, gripper on
    a cube: "colliding with the object", 3.4); rows without the breakdown are judged by every contact."""
    rows = select_rows(ctx["rows"], sims=sims)
    (key, name), *others = [(k, n) for k, n in COLLISION_RULES if all(r.get(k) is not None for r in rows)]
    counts, judged = _sc_alone(rows, key)
    if judged == NOT_RUN:
        return NOT_RUN, NOT_RUN, ""
    measured = "%s: %s" % (
        name,
        "; ".join("%s %d in %d of %d trials" % (_label(a), n, c, t) for a, (n, c, t) in counts.items()),
    )
    why = ["by %s: %s%s" % (name, judged, "" if judged == REPRODUCED else " (%s)" % _colliders(counts))]
    for k, other in others:
        c, v = _sc_alone(rows, k)
        why.append("%s: %s (%s)" % (other, v, _colliders(c)))
    return measured, judged == REPRODUCED, "; ".join(why)


def _colliders(counts):
    """'SC Only 16, SC to CA 0, Hybrid 0': collisions per architecture."""
    return ", ".join("%s %d" % (_label(a), n) for a, (n, _, _) in counts.items())


def time_order(ctx, order, close=None, within_s=None):
    """Reproduced when the architectures' mean times over every sim rank as `order`, fastest first, and
    the second of `close` is at most `within_s` slower than the first: "SC Only fastest, Hybrid close to
    it, SC to CA slowest" (3.4-3.5: "similar times", "similar performance to SC Only"), Hybrid within
    3 s of SC Only, the time the simulated user takes to cross the CA's inflation zone around an
    obstacle in and out (2 x 0.15 m at 0.1 m/s; its basis in thesis_findings.yaml)."""
    means = {
        a: np.mean([r["time_s"] for r in select_rows(ctx["rows"], arch=a)])
        for a in order
        if select_rows(ctx["rows"], arch=a)
    }
    text = ", ".join("%s %.2f s" % (_label(a), means[a]) for a in order if a in means)
    if len(means) < len(order):
        return text or NOT_RUN, NOT_RUN, ""
    ranked = sorted(means, key=means.get)
    gap = means[close[1]] - means[close[0]] if close else 0.0
    near = not close or gap <= within_s
    why = [] if ranked == list(order) else ["measured order %s" % " < ".join(_label(a) for a in ranked)]
    if not near:
        why.append(
            "%s is %.2f s slower than %s, not within %.1f s" % (_label(close[1]), gap, _label(close[0]), within_s)
        )
    if why:
        why.append(
            "time-outs (20 s each): %s"
            % ", ".join(
                "%s %d of %d"
                % (
                    _label(a),
                    sum(r["reason"] == "timeout" for r in select_rows(ctx["rows"], arch=a)),
                    len(select_rows(ctx["rows"], arch=a)),
                )
                for a in order
            )
        )
    return text, not why, "; ".join(why)


def timeouts(ctx, sim, arch, at_least, world=None):
    """Reproduced when at least `at_least` of the trials ran into the time limit."""
    g = select_rows(ctx["rows"], sim=sim, arch=arch, world=world)
    if not g:
        return NOT_RUN, NOT_RUN, ""
    n = sum(r["reason"] == "timeout" for r in g)
    ok = n >= at_least
    return (
        "time-outs: %d of %d" % (n, len(g)),
        ok,
        "" if ok else "failures: %s" % mechanism_counts(g, ctx["mechanisms"]),
    )


def failures(ctx, sim, arch, count, world=None, tolerance=None):
    """Reproduced when the number of failed trials is within failure_tolerance (or the finding's own
    `tolerance`: a study running part of the trials scales both, hybrid_sa.campaigns.sensitivity) of the thesis's count."""
    g = select_rows(ctx["rows"], sim=sim, arch=arch, world=world)
    if not g:
        return NOT_RUN, NOT_RUN, ""
    n = sum(not r["success"] for r in g)
    ok = abs(n - count) <= (ctx["tolerance"] if tolerance is None else tolerance) + 1e-9
    return (
        "%d of %d" % (n, len(g)),
        ok,
        ("failures: %s" % mechanism_counts(g, ctx["mechanisms"])) if n else "every trial succeeded",
    )


def same_paths(ctx, sims, arch):
    """Reproduced when every trial of `arch` has the same path (within 1 mm) in each of the sims."""
    groups = [{(r["goal"], r["error_index"]): r for r in select_rows(ctx["rows"], sim=s, arch=arch)} for s in sims]
    keys = sorted(set.intersection(*(set(g) for g in groups))) if groups else []
    gaps, parted = [], []
    for k in keys:
        paths = [ctx["series"].get(g[k]["trial_id"]) for g in groups]
        if any(p is None or "x" not in p for p in paths):
            continue
        n = min(len(p["x"]) for p in paths)
        xyz = [np.column_stack([p["x"][:n], p["y"][:n], p["z"][:n]]) for p in paths]
        apart = np.max([np.linalg.norm(a - xyz[0], axis=1) for a in xyz[1:]], axis=0)
        gaps.append(float(apart.max()))
        if gaps[-1] > SAME_PATH_TOLERANCE:
            parted.append(float(paths[0]["t"][np.argmax(apart > SAME_PATH_TOLERANCE)]))
    if not gaps:
        return NOT_RUN, NOT_RUN, ""
    cols = ", ".join(
        "%s %d" % (s, sum(r["collisions"] for r in select_rows(ctx["rows"], sim=s, arch=arch))) for s in sims
    )
    ok = not parted
    return (
        "%d pairs, paths at most %.1f mm apart (collisions %s)" % (len(gaps), 1e3 * max(gaps), cols),
        ok,
        ""
        if ok
        else "%d pairs part, the first at t = %.2f s: the obstacles acted on %s"
        % (len(parted), min(parted), _label(arch)),
    )


def p_value(ctx, pair, significant, slower=None):
    """Reproduced when p < 0.05 is as `significant` says (Wilcoxon on normalised times) and, where given,
    `slower` has the higher normalised mean (Fig. 3.18: SC to CA the slowest)."""
    t = ctx["tests"].get(tuple(pair))
    if not t or not t["n"]:
        return NOT_RUN, NOT_RUN, ""
    means = dict(zip(pair, (t["mean_a"], t["mean_b"])))
    wrong_way = slower is not None and means[slower] <= min(means.values())
    ok = (t["p"] < 0.05) == bool(significant) and not wrong_way
    return (
        "p = %.3g (n = %d; means %.2f vs %.2f)" % (t["p"], t["n"], t["mean_a"], t["mean_b"]),
        ok,
        ""
        if ok
        else "normalised means %.2f vs %.2f%s"
        % (t["mean_a"], t["mean_b"], "; %s is the faster" % _label(slower) if wrong_way else ""),
    )


MEASURES = {f.__name__: f for f in (only_sc_collides, time_order, timeouts, failures, same_paths, p_value)}


def _judged_sims(args, rows):
    """The sims a finding's arguments name (sim, sims), else every sim of the rows."""
    return set(args.get("sims") or ([args["sim"]] if "sim" in args else [r["sim"] for r in rows]))


def _launch_value(v):
    return str(v).lower() if isinstance(v, bool) else str(v)


def forced(built, sims, protocol):
    """True when every judged sim runs with each sim.launch argument of built["when"] as given."""
    return bool(sims) and all(
        sim in protocol and all(protocol[sim].get(k) == _launch_value(v) for k, v in built["when"].items())
        for sim in sims
    )


def verdict(ok, why, built=None):
    """(verdict, why): the measure's result, turned by a by_construction that applies (built)."""
    if ok == NOT_RUN:
        return NOT_RUN, why
    if built is None:
        return (REPRODUCED if ok else NOT_REPRODUCED), why
    said = (
        "%s holds by construction of the protocol: %s" % (built["part"], built["reason"])
        if "part" in built
        else "by construction of the protocol: %s" % built["reason"]
    )
    why = "; ".join(w for w in (said, why) if w)
    if "part" in built:
        return (REPRODUCED if ok else NOT_REPRODUCED), why
    return (BY_CONSTRUCTION if ok else NOT_REPRODUCED), why


def compare(findings, rows, tests, series, mechanisms, protocol=None):
    """(finding, thesis, measured, verdict, why) per finding of the data file; protocol: {sim: {sim.launch
    argument: value}} of the run, which decides where a finding's by_construction applies (none: nowhere)."""
    ctx = {
        "rows": rows,
        "tests": {(t["a"], t["b"]): t for t in tests},
        "series": series,
        "mechanisms": mechanisms,
        "tolerance": findings.get("failure_tolerance", 2),
    }
    out = []
    for f in findings["findings"]:
        args = {k: v for k, v in f.items() if k not in ("finding", "thesis", "measure", "by_construction")}
        measured, ok, why = MEASURES[f["measure"]](ctx, **args)
        built = f.get("by_construction")
        applies = built if built and forced(built, _judged_sims(args, rows), protocol or {}) else None
        out.append((f["finding"], f["thesis"], measured) + verdict(ok, why, applies))
    return out


def config_value(spec):
    """'file.yaml key.sub, key2' under config/ -> 'key.sub = v; key2 = w' (values as they are now)."""
    path, _, keys = spec.partition(" ")
    data = load_yaml(config_path(*path.split("/")))
    parts = []
    for key in (k.strip() for k in keys.split(",")):
        value = data
        for part in key.split("."):
            value = value[part]
        parts.append("%s = %s" % (key.rsplit(".", 1)[-1], value))
    return "; ".join(parts)


def unstated_table(findings):
    """(value, ours, tuned, source) rows: every value the thesis does not give, ours read from config/ now,
    whether it was tuned and on what."""
    return [
        (
            u["name"],
            ("`%s`: " % u["config"].split(" ")[0] + config_value(u["config"])) if "config" in u else str(u["value"]),
            u["tuned"],
            u["source"],
        )
        for u in findings["unstated"]
    ]

"""Chapter 3's findings against a suite's trials, and the values the thesis does not give (ROS-free).

Both come from config/experiments/thesis_findings.yaml (data, not code): each finding names a
measure of MEASURES and its arguments; each measure returns what the run measured, whether that
reproduces the thesis (its rule in its docstring) and, where it does not, why, read from the data
(the failure mechanisms of hybrid_sa.mechanisms, the time-outs behind a mean).
"""
import numpy as np

from hybrid_sa.mechanisms import mechanism_counts
from hybrid_sa.params import config_path, load_yaml

LABELS = {"none": "No Assist", "sc": "SC Only", "direct": "SC to CA", "hybrid": "Hybrid"}
SAME_PATH_TOLERANCE = 1e-3   # [m] two trials' paths are "the same" when no tick is farther apart


def load_findings(path=None):
    return load_yaml(path or config_path("experiments", "thesis_findings.yaml"))


def compared_pairs(findings=None):
    """The architecture pairs whose normalised times the thesis compares (Fig. 3.18): its p_value findings', in order."""
    return tuple(tuple(f["pair"]) for f in (findings or load_findings())["findings"] if f["measure"] == "p_value")


def _select(rows, sims=None, arch=None, world=None, sim=None):
    sims = set(sims or ([sim] if sim else []))
    return [r for r in rows if (not sims or r["sim"] in sims) and (arch is None or r["arch"] == arch)
            and (world is None or r["world"] == world)]


def _label(arch):
    return LABELS.get(arch, arch)


def only_sc_collides(ctx, sims):
    """Reproduced when SC Only's gripper collided with an obstacle in some trial and neither SC to CA's
    nor Hybrid's in any: the thesis marks collisions on the gripper's path, the obstacle drawn "with
    the collision distance around it" (Fig. 3.5, 3.7); the arm's overlaps and a low gripper touching a
    cube (its "colliding with the object") are reported apart. Counts all collisions where the rows
    lack the split."""
    rows = _select(ctx["rows"], sims=sims)
    key = ("gripper_obstacle_collisions" if rows and all(r.get("gripper_obstacle_collisions") is not None for r in rows)
           else "collisions")
    parts, colliding = [], {}
    for arch in ("sc", "direct", "hybrid"):
        g = _select(rows, arch=arch)
        if g:
            colliding[arch] = sum(r[key] > 0 for r in g)
            parts.append("%s: %d %s in %d of %d trials" % (
                _label(arch), sum(r[key] for r in g), "gripper-obstacle collisions" if key != "collisions" else "collisions",
                colliding[arch], len(g)))
    if "sc" not in colliding:
        return "; ".join(parts) or "not run", "not run", ""
    others = [a for a in ("direct", "hybrid") if colliding.get(a)]
    ok = colliding["sc"] > 0 and not others
    why = "" if ok else ("SC Only never collided" if not colliding["sc"] else
                         "%s collided too" % " and ".join(_label(a) for a in others))
    return "; ".join(parts), ok, why


def time_order(ctx, order):
    """Reproduced when the architectures' mean times (over every sim) rank as `order`, fastest first."""
    means = {a: np.mean([r["time_s"] for r in _select(ctx["rows"], arch=a)]) for a in order
             if _select(ctx["rows"], arch=a)}
    text = ", ".join("%s %.2f s" % (_label(a), means[a]) for a in order if a in means)
    if len(means) < len(order):
        return text or "not run", "not run", ""
    ranked = sorted(means, key=means.get)
    ok = ranked == list(order)
    why = "" if ok else "measured order %s; time-outs (20 s each) dominate the means: %s" % (
        " < ".join(_label(a) for a in ranked),
        ", ".join("%s %d of %d" % (_label(a), sum(r["reason"] == "timeout" for r in _select(ctx["rows"], arch=a)),
                                   len(_select(ctx["rows"], arch=a))) for a in order))
    return text, ok, why


def timeouts(ctx, sim, arch, at_least, world=None):
    """Reproduced when at least `at_least` of the trials ran into the time limit."""
    g = _select(ctx["rows"], sim=sim, arch=arch, world=world)
    if not g:
        return "not run", "not run", ""
    n = sum(r["reason"] == "timeout" for r in g)
    ok = n >= at_least
    return ("time-outs: %d of %d" % (n, len(g)), ok,
            "" if ok else "failures: %s" % mechanism_counts(g, ctx["mechanisms"]))


def failures(ctx, sim, arch, count, world=None):
    """Reproduced when the number of failed trials is within failure_tolerance of the thesis's count."""
    g = _select(ctx["rows"], sim=sim, arch=arch, world=world)
    if not g:
        return "not run", "not run", ""
    n = sum(not r["success"] for r in g)
    ok = abs(n - count) <= ctx["tolerance"]
    return ("%d of %d" % (n, len(g)), ok,
            ("failures: %s" % mechanism_counts(g, ctx["mechanisms"])) if n else "every trial succeeded")


def same_paths(ctx, sims, arch):
    """Reproduced when every trial of `arch` has the same path (within 1 mm) in each of the sims."""
    groups = [{(r["goal"], r["error_index"]): r for r in _select(ctx["rows"], sim=s, arch=arch)} for s in sims]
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
        return "not run", "not run", ""
    cols = ", ".join("%s %d" % (s, sum(r["collisions"] for r in _select(ctx["rows"], sim=s, arch=arch))) for s in sims)
    ok = not parted
    return ("%d pairs, paths at most %.1f mm apart (collisions %s)" % (len(gaps), 1e3 * max(gaps), cols), ok,
            "" if ok else "%d pairs part, the first at t = %.2f s: the obstacles acted on %s"
            % (len(parted), min(parted), _label(arch)))


def p_value(ctx, pair, significant):
    """Reproduced when p < 0.05 is as `significant` says (Wilcoxon on normalised times)."""
    t = ctx["tests"].get(tuple(pair))
    if not t or not t["n"]:
        return "not run", "not run", ""
    ok = (t["p"] < 0.05) == bool(significant)
    return ("p = %.3g (n = %d; means %.2f vs %.2f)" % (t["p"], t["n"], t["mean_a"], t["mean_b"]), ok,
            "" if ok else "normalised means %.2f vs %.2f" % (t["mean_a"], t["mean_b"]))


MEASURES = {f.__name__: f for f in (only_sc_collides, time_order, timeouts, failures, same_paths, p_value)}


def compare(findings, rows, tests, series, mechanisms):
    """(finding, thesis, measured, reproduced, why) per finding of the data file."""
    ctx = {"rows": rows, "tests": {(t["a"], t["b"]): t for t in tests}, "series": series,
           "mechanisms": mechanisms, "tolerance": findings.get("failure_tolerance", 2)}
    out = []
    for f in findings["findings"]:
        args = {k: v for k, v in f.items() if k not in ("finding", "thesis", "measure")}
        measured, ok, why = MEASURES[f["measure"]](ctx, **args)
        out.append((f["finding"], f["thesis"], measured, {True: "yes", False: "**no**"}.get(ok, ok), why))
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
    """(value, ours, source) rows: every value the thesis does not give, ours read from config/ now."""
    return [(u["name"], ("`%s`: " % u["config"].split(" ")[0] + config_value(u["config"])) if "config" in u
             else str(u["value"]), u["source"]) for u in findings["unstated"]]

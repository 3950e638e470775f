"""hybrid_sa.campaigns.findings: each measure's verdict on small hand-made rows whose verdict is known (reproduced,
not reproduced, holds by construction of the protocol, not run), the closeness of "Hybrid close to it",
collisions counted by each rule, and the data file's by_construction against the two suites' protocols."""

import numpy as np
import pytest

from hybrid_sa.campaigns import analysis
from hybrid_sa.campaigns import findings as fd
from hybrid_sa.campaigns import suite as suites

THESIS = {"obstacles": "ghost", "ca_planar": "true", "start_z": "0.04"}  # suite thesis's launch_args
PLANAR_LAST = {"when": {"ca_planar": True, "start_z": 0.04}, "reason": "nothing raises z"}


def row(sim, arch, k=0, time_s=6.0, success=True, world="w", **extra):
    """A finished trial; k: its error index (pairs trials across architectures)."""
    return dict(
        {
            "sim": sim,
            "world": world,
            "arch": arch,
            "goal": "box0",
            "error_index": k,
            "time_s": time_s,
            "success": int(success),
            "reason": "success" if success else "timeout",
            "collisions": 0,
            "trial_id": "%s-%s-%s-%d" % (sim, world, arch, k),
        },
        **extra,
    )


def judge(finding, rows, protocol=None, tests=(), series=None, tolerance=2):
    """compare() of one finding: (measured, verdict, why)."""
    data = {"findings": [finding], "failure_tolerance": tolerance}
    ((_, _, measured, verdict, why),) = fd.compare(data, rows, list(tests), series or {}, {}, protocol)
    return measured, verdict, why


def failed(sim, arch, n, of=10, **extra):
    return [row(sim, arch, k, time_s=20.0 if k < n else 8.0, success=k >= n, **extra) for k in range(of)]


# --- failures and time-outs ---------------------------------------------------------------------------
def test_failures_within_the_tolerance_reproduce_and_beyond_it_do_not():
    finding = {"finding": "f", "thesis": "9 of 10", "measure": "failures", "sim": "sim3", "arch": "direct", "count": 9}
    assert judge(finding, failed("sim3", "direct", 7))[:2] == ("7 of 10", fd.REPRODUCED)  # 2 away
    assert judge(finding, failed("sim3", "direct", 6))[:2] == ("6 of 10", fd.NOT_REPRODUCED)  # 3 away
    assert judge(finding, failed("sim4", "direct", 9)) == (fd.NOT_RUN, fd.NOT_RUN, "")  # no sim3 rows


def test_timeouts_count_only_the_time_limit():
    finding = {"finding": "f", "thesis": "t", "measure": "timeouts", "sim": "sim1", "arch": "direct", "at_least": 10}
    rows = failed("sim1", "direct", 10, of=20)
    assert judge(finding, rows)[:2] == ("time-outs: 10 of 20", fd.REPRODUCED)
    rows[0] = dict(rows[0], reason="stalled")
    assert judge(finding, rows)[:2] == ("time-outs: 9 of 20", fd.NOT_REPRODUCED)


# --- by construction of the protocol --------------------------------------------------------------------
def test_a_forced_outcome_holds_by_construction_only_under_its_protocol():
    finding = {
        "finding": "f",
        "thesis": "9 of 10",
        "measure": "failures",
        "sim": "sim3",
        "arch": "direct",
        "count": 9,
        "by_construction": PLANAR_LAST,
    }
    rows = failed("sim3", "direct", 10)
    measured, verdict, why = judge(finding, rows, {"sim3": THESIS})
    assert (measured, verdict) == ("10 of 10", fd.BY_CONSTRUCTION)
    assert why.startswith("by construction of the protocol: nothing raises z; failures: ")
    assert judge(finding, rows, {"sim3": {}})[1] == fd.REPRODUCED  # physical: z passed through
    assert judge(finding, rows, {"sim3": dict(THESIS, start_z="0.12")})[1] == fd.REPRODUCED
    assert judge(finding, rows, {"sim1": THESIS})[1] == fd.REPRODUCED  # sim3's protocol unknown
    assert judge(finding, rows)[1] == fd.REPRODUCED  # no protocol at all
    assert judge(finding, [], {"sim3": THESIS})[1] == fd.NOT_RUN


def test_a_protocol_that_forces_the_opposite_gives_not_reproduced_with_the_reason():
    finding = {
        "finding": "f",
        "thesis": "3 time-outs",
        "measure": "failures",
        "sim": "sim2",
        "arch": "direct",
        "count": 3,
        "by_construction": PLANAR_LAST,
    }
    measured, verdict, why = judge(finding, failed("sim2", "direct", 10), {"sim2": THESIS})
    assert (measured, verdict) == ("10 of 10", fd.NOT_REPRODUCED)
    assert why.startswith("by construction of the protocol: nothing raises z")


def test_every_judged_sim_must_run_the_protocol():
    finding = {
        "finding": "f",
        "thesis": "t",
        "measure": "only_sc_collides",
        "sims": ["sim1", "sim2"],
        "by_construction": {"when": {"obstacles": "ghost"}, "reason": "r"},
    }
    rows = [row("sim1", "sc", collisions=1), row("sim1", "direct"), row("sim2", "hybrid")]
    assert judge(finding, rows, {"sim1": THESIS, "sim2": THESIS})[1] == fd.BY_CONSTRUCTION
    assert judge(finding, rows, {"sim1": THESIS, "sim2": {}})[1] == fd.REPRODUCED


def test_a_forced_part_keeps_the_measured_verdict_and_names_the_part():
    finding = {
        "finding": "f",
        "thesis": "t",
        "measure": "time_order",
        "order": ["sc", "hybrid", "direct"],
        "close": ["sc", "hybrid"],
        "within_s": 3.0,
        "by_construction": dict(PLANAR_LAST, part="SC to CA slowest"),
    }
    rows = [row("sim1", "sc", time_s=6.0), row("sim1", "hybrid", time_s=7.0), row("sim1", "direct", time_s=20.0)]
    measured, verdict, why = judge(finding, rows, {"sim1": THESIS})
    assert (measured, verdict) == ("SC Only 6.00 s, Hybrid 7.00 s, SC to CA 20.00 s", fd.REPRODUCED)
    assert why == "SC to CA slowest holds by construction of the protocol: nothing raises z"
    slow = [dict(r, time_s=12.0) if r["arch"] == "hybrid" else r for r in rows]
    assert judge(finding, slow, {"sim1": THESIS})[1] == fd.NOT_REPRODUCED


# --- "SC Only fastest, Hybrid close to it, SC to CA slowest" ---------------------------------------------
ORDER = {
    "finding": "f",
    "thesis": "t",
    "measure": "time_order",
    "order": ["sc", "hybrid", "direct"],
    "close": ["sc", "hybrid"],
    "within_s": 3.0,
}


def times(sc, hybrid, direct):
    return [row("sim1", "sc", time_s=sc), row("sim1", "hybrid", time_s=hybrid), row("sim1", "direct", time_s=direct)]


def test_the_order_needs_hybrid_within_the_tolerance_of_sc_only():
    assert judge(ORDER, times(6.9, 8.0, 20.0))[1] == fd.REPRODUCED
    assert judge(ORDER, times(6.0, 9.0, 20.0))[1] == fd.REPRODUCED  # exactly 3 s: close
    measured, verdict, why = judge(ORDER, times(6.9, 12.9, 20.0))  # the order, not close
    assert verdict == fd.NOT_REPRODUCED
    assert why.startswith("Hybrid is 6.00 s slower than SC Only, not within 3.0 s; time-outs (20 s each): ")
    assert judge(ORDER, times(6.0, 9.01, 20.0))[1] == fd.NOT_REPRODUCED
    measured, verdict, why = judge(ORDER, times(7.0, 6.5, 20.0))  # close, but Hybrid fastest
    assert verdict == fd.NOT_REPRODUCED and why.startswith("measured order Hybrid < SC Only < SC to CA")
    assert judge(ORDER, times(6.0, 7.0, 6.5))[1] == fd.NOT_REPRODUCED  # SC to CA not slowest
    assert judge(ORDER, times(6.0, 7.0, 20.0)[:2])[1] == fd.NOT_RUN


# --- collisions, each rule ------------------------------------------------------------------------------
COLLIDES = {"finding": "f", "thesis": "the only one", "measure": "only_sc_collides", "sims": ["sim1"]}


def contacts(arch, gripper, obstacles, every):
    return row("sim1", arch, gripper_obstacle_collisions=gripper, obstacle_collisions=obstacles, collisions=every)


def test_collisions_are_judged_by_the_grippers_contacts_and_shown_by_the_other_rules():
    rows = [contacts("sc", 2, 3, 4), contacts("direct", 0, 12, 35), contacts("hybrid", 0, 12, 25)]
    measured, verdict, why = judge(COLLIDES, rows)
    assert verdict == fd.REPRODUCED
    assert measured == (
        "gripper-obstacle contacts: SC Only 2 in 1 of 1 trials; SC to CA 0 in 0 of 1 trials; Hybrid 0 in 0 of 1 trials"
    )
    assert why == (
        "by gripper-obstacle contacts: reproduced; contacts with obstacles (any link): not reproduced "
        "(SC Only 3, SC to CA 12, Hybrid 12); every contact: not reproduced (SC Only 4, SC to CA 35, Hybrid 25)"
    )


def test_a_gripper_contact_of_another_architecture_breaks_it_and_all_rules_agree_then():
    rows = [contacts("sc", 2, 2, 2), contacts("direct", 1, 1, 1), contacts("hybrid", 0, 0, 0)]
    measured, verdict, why = judge(COLLIDES, rows)
    assert verdict == fd.NOT_REPRODUCED
    assert why.startswith("by gripper-obstacle contacts: not reproduced (SC Only 2, SC to CA 1, Hybrid 0); ")
    assert judge(COLLIDES, [contacts("sc", 0, 0, 3), contacts("hybrid", 0, 0, 0)])[1] == fd.NOT_REPRODUCED


def test_rows_without_the_breakdown_are_judged_by_every_contact():
    rows = [row("sim1", "sc", collisions=2), row("sim1", "direct"), row("sim1", "hybrid")]
    assert judge(COLLIDES, rows) == (
        "every contact: SC Only 2 in 1 of 1 trials; SC to CA 0 in 0 of 1 trials; Hybrid 0 in 0 of 1 trials",
        fd.REPRODUCED,
        "by every contact: reproduced",
    )
    assert judge(COLLIDES, [row("sim1", "hybrid")]) == (fd.NOT_RUN, fd.NOT_RUN, "")  # no SC Only


# --- same paths, p values ---------------------------------------------------------------------------------
SAME = {
    "finding": "f",
    "thesis": "t",
    "measure": "same_paths",
    "sims": ["sim3", "sim4"],
    "arch": "sc",
    "by_construction": {"when": {"obstacles": "ghost"}, "reason": "nothing acts on the obstacles"},
}


def paths(offset):
    t = np.linspace(0.0, 6.0, 50)
    rows = [row(s, "sc") for s in ("sim3", "sim4")]
    series = {
        r["trial_id"]: {
            "t": t,
            "x": 0.4 + 0.05 * t + (offset * (t > 3) if r["sim"] == "sim4" else 0),
            "y": 0 * t,
            "z": 0 * t + 0.12,
        }
        for r in rows
    }
    return rows, series


def test_same_paths_hold_by_construction_with_ghost_obstacles_and_are_measured_with_blocking_ones():
    rows, series = paths(0.0)
    ghost = {"sim3": THESIS, "sim4": THESIS}
    assert judge(SAME, rows, ghost, series=series)[1] == fd.BY_CONSTRUCTION
    assert judge(SAME, rows, {"sim3": {}, "sim4": {}}, series=series)[1] == fd.REPRODUCED
    rows, series = paths(0.01)
    assert judge(SAME, rows, {"sim3": {}, "sim4": {}}, series=series)[1] == fd.NOT_REPRODUCED
    measured, verdict, why = judge(SAME, rows, ghost, series=series)  # the data contradicts the protocol
    assert verdict == fd.NOT_REPRODUCED and why.startswith("by construction of the protocol: nothing acts")
    assert judge(SAME, rows, ghost)[1] == fd.NOT_RUN  # no series


def test_p_value_against_the_thesiss_significance():
    finding = {
        "finding": "f",
        "thesis": "p < 0.05",
        "measure": "p_value",
        "pair": ["sc", "direct"],
        "significant": True,
    }
    test = {"a": "sc", "b": "direct", "n": 40, "p": 0.01, "mean_a": 0.2, "mean_b": 1.0}
    assert judge(finding, [], tests=[test])[1] == fd.REPRODUCED
    assert judge(finding, [], tests=[dict(test, p=0.3)])[1] == fd.NOT_REPRODUCED
    assert judge(finding, [], tests=[dict(test, n=0)])[1] == fd.NOT_RUN
    assert judge(dict(finding, significant=False), [], tests=[dict(test, p=0.3)])[1] == fd.REPRODUCED
    slower = dict(finding, slower="direct")  # significant, but which way
    assert judge(slower, [], tests=[test])[1] == fd.REPRODUCED
    measured, verdict, why = judge(slower, [], tests=[dict(test, mean_a=0.75, mean_b=0.2)])
    assert verdict == fd.NOT_REPRODUCED and why == "normalised means 0.75 vs 0.20; SC to CA is the faster"


# --- the data file against the two suites -------------------------------------------------------------------
def test_the_thesis_protocol_forces_sc_to_cas_failures_and_the_physical_one_forces_nothing():
    data = fd.load_findings()
    thesis = analysis.protocols(suites.load_suite("thesis"))
    physical = analysis.protocols(suites.load_suite("physical"))
    built = {f["finding"]: f for f in data["findings"] if "by_construction" in f}

    def sims(f):
        return f.get("sims") or ([f["sim"]] if "sim" in f else ["sim1", "sim2", "sim3", "sim4"])

    forced = {name for name, f in built.items() if fd.forced(f["by_construction"], sims(f), thesis)}
    assert forced == set(built) and {"sim3 failures, SC to CA", "sim4 failures, SC to CA"} <= forced
    assert not any(fd.forced(f["by_construction"], sims(f), physical) for f in built.values())
    # every SC to CA trial of sim3/sim4 timing out under the thesis protocol: yes, by construction
    rows = failed("sim3", "direct", 10) + failed("sim4", "direct", 10)
    verdicts = {f: v for f, _, _, v, _ in fd.compare(data, rows, [], {}, {}, thesis)}
    assert verdicts["sim3 failures, SC to CA"] == verdicts["sim4 failures, SC to CA"] == fd.BY_CONSTRUCTION
    assert verdicts["sim3 failures, Hybrid"] == fd.NOT_RUN


def test_every_value_the_thesis_does_not_give_says_whether_it_was_tuned():
    table = fd.unstated_table(fd.load_findings())
    assert all(tuned.split(":")[0] in ("yes", "no") for _, _, tuned, _ in table)
    tuned = [name for name, _, t, _ in table if t.startswith("yes")]
    assert tuned == ["CA weights c_scale, u_scale (eq. 2.28)"]


@pytest.mark.parametrize(
    "ok, built, expected",
    [
        (True, None, fd.REPRODUCED),
        (False, None, fd.NOT_REPRODUCED),
        (fd.NOT_RUN, PLANAR_LAST, fd.NOT_RUN),
        (True, PLANAR_LAST, fd.BY_CONSTRUCTION),
        (False, PLANAR_LAST, fd.NOT_REPRODUCED),
        (True, dict(PLANAR_LAST, part="p"), fd.REPRODUCED),
    ],
)
def test_verdict_is_one_of_the_four(ok, built, expected):
    assert fd.verdict(ok, "", built)[0] == expected and expected in fd.VERDICTS

"""check_finding (hybrid_sa.campaigns.study_report) rule by rule on small rows with known verdicts, and every finding of
config/study.yaml judged on a fixture study whose verdicts are worked out by hand (ROS-free)."""

import pytest

from hybrid_sa.campaigns import study
from hybrid_sa.campaigns import study_report as sr
from hybrid_sa.protocol import param_schema

REPRODUCED, NOT_REPRODUCED, BY_CONSTRUCTION = sr.REPRODUCED, sr.NOT_REPRODUCED, sr.BY_CONSTRUCTION
NOT_RUN, NOT_MEASURED = sr.NOT_RUN, sr.NOT_MEASURED


def row(part, arch, goal="box0", t=10.0, dc=5, obstacle=0, gripper=0, cube=0, success=1):
    """A study row as study_rows gives it: collisions = every contact = obstacle + cube contacts."""
    return {
        "part": part,
        "arch": arch,
        "goal": goal,
        "time_s": t,
        "direction_changes": dc,
        "success": success,
        "collisions": obstacle + cube,
        "obstacle_collisions": obstacle,
        "gripper_obstacle_collisions": gripper,
        "cube_collisions": cube,
    }


def finding(rule, arch, measure="time_s", part=1, **kw):
    return dict(part=part, figure="x", claim="c", measure=measure, rule=rule, arch=arch, **kw)


def verdict(f, rows):
    return sr.check_finding(f, rows)[1]


THREE = [row(1, "none", t=20), row(1, "direct", t=12), row(1, "hybrid", t=15)]


@pytest.mark.parametrize(
    "rule, arch, expected",
    [
        ("lowest", "direct", REPRODUCED),
        ("lowest", "hybrid", NOT_REPRODUCED),
        ("highest", "none", REPRODUCED),
        ("highest", "direct", NOT_REPRODUCED),
    ],
)
def test_lowest_and_highest(rule, arch, expected):
    assert verdict(finding(rule, arch), THREE) == expected


def test_a_tie_is_neither_lowest_nor_highest_nor_lower():
    tie = [row(1, "none", t=12), row(1, "direct", t=12), row(1, "hybrid", t=15)]
    assert verdict(finding("lowest", "direct"), tie) == NOT_REPRODUCED
    assert verdict(finding("lowest", "none"), tie) == NOT_REPRODUCED
    assert verdict(finding("highest", "hybrid"), tie) == REPRODUCED
    assert verdict(finding("lower_than", "direct", other="none"), tie) == NOT_REPRODUCED


def test_the_means_decide_not_single_trials():
    rows = [row(1, "direct", t=5), row(1, "direct", t=25), row(1, "hybrid", t=14), row(1, "hybrid", t=14)]
    text, v, _ = sr.check_finding(finding("lower_than", "hybrid", other="direct"), rows)
    assert v == REPRODUCED and text == "SC to CA 15.00, Hybrid 14.00"


@pytest.mark.parametrize(
    "collisions, expected",
    [
        ({"sc": 2, "direct": 0, "hybrid": 0}, REPRODUCED),
        ({"sc": 2, "direct": 1, "hybrid": 0}, NOT_REPRODUCED),
        ({"sc": 0, "direct": 0, "hybrid": 0}, NOT_REPRODUCED),
    ],
)
def test_only_nonzero(collisions, expected):
    rows = [row(1, a, obstacle=n) for a, n in collisions.items()]
    assert verdict(finding("only_nonzero", "sc", "collisions"), rows) == expected


def test_zero_and_nonzero():
    rows = [row(2, "none", obstacle=1), row(2, "none"), row(2, "hybrid")]
    assert verdict(finding("zero", "hybrid", "collisions", part=2), rows) == REPRODUCED
    assert verdict(finding("zero", "none", "collisions", part=2), rows) == NOT_REPRODUCED
    assert verdict(finding("nonzero", "none", "collisions", part=2), rows) == REPRODUCED
    assert verdict(finding("nonzero", "hybrid", "collisions", part=2), rows) == NOT_REPRODUCED


def test_every_and_most_zero_count_trials_and_all_means_every_architecture():
    rows = [
        row(1, "hybrid", success=1),
        row(1, "hybrid", success=1),
        row(1, "none", success=0),
        row(1, "direct", success=0),
        row(1, "direct", success=1),
    ]
    assert verdict(finding("every", "hybrid", "success"), rows) == REPRODUCED
    assert verdict(finding("every", "direct", "success"), rows) == NOT_REPRODUCED
    assert verdict(finding("most_zero", "all", "success"), rows) == NOT_REPRODUCED  # 2 of 5 failed
    assert verdict(finding("most_zero", "all", "success"), rows + [row(1, "sc", success=0)]) == NOT_REPRODUCED  # 3 of 6
    assert verdict(finding("most_zero", "all", "success"), rows + [row(1, "sc", success=0)] * 2) == REPRODUCED  # 4 of 7
    assert verdict(finding("most_zero", "none", "success"), rows) == REPRODUCED


@pytest.mark.parametrize(
    "times, tolerance, expected",
    [
        ((10.0, 12.0), 0.2, REPRODUCED),  # 2 <= 0.2 * 12
        ((10.0, 12.5), 0.2, REPRODUCED),  # 2.5 = 0.2 * 12.5: the boundary is close
        ((10.0, 12.6), 0.2, NOT_REPRODUCED),  # 2.6 > 0.2 * 12.6
        ((12.6, 10.0), 0.2, NOT_REPRODUCED),  # symmetric
        ((0.0, 0.0), 0.2, REPRODUCED),  # equal
        ((10.0, 12.0), 0.1, NOT_REPRODUCED),
    ],
)
def test_close(times, tolerance, expected):
    rows = [row(1, "direct", t=times[0]), row(1, "hybrid", t=times[1])]
    assert verdict(finding("close", "direct", other="hybrid", tolerance=tolerance), rows) == expected


def test_goal_spread_below():
    rows = [
        row(3, "hybrid", "box0", t=19),
        row(3, "hybrid", "box1", t=18),
        row(3, "direct", "box0", t=30),
        row(3, "direct", "box1", t=10),
    ]
    assert sr.check_finding(finding("goal_spread_below", "hybrid", other="direct", part=3), rows)[:2] == (
        "SC to CA 20.00, Hybrid 18.50; spread between goals: Hybrid 1.00, SC to CA 20.00",
        REPRODUCED,
    )
    assert verdict(finding("goal_spread_below", "direct", other="hybrid", part=3), rows) == NOT_REPRODUCED
    one_goal = [r for r in rows if r["goal"] == "box0" or r["arch"] == "direct"]
    assert sr.check_finding(finding("goal_spread_below", "hybrid", other="direct", part=3), one_goal)[1:] == (
        NOT_RUN,
        "too few trials or goals for the rule",
    )


def test_intercept_below():
    hybrid = [row(1, "hybrid", t=t, dc=1 + 0.5 * t) for t in (4.0, 8.0, 12.0)]  # dc = 1 + t/2
    direct = [row(1, "direct", t=t, dc=3 + 0.2 * t) for t in (5.0, 10.0)]  # dc = 3 + t/5
    text, v, _ = sr.check_finding(
        finding("intercept_below", "hybrid", "direction_changes", other="direct"), hybrid + direct
    )
    assert v == REPRODUCED and text.endswith("; intercept: Hybrid 1.00, SC to CA 3.00")
    assert (
        verdict(finding("intercept_below", "direct", "direction_changes", other="hybrid"), hybrid + direct)
        == NOT_REPRODUCED
    )
    same_time = [row(1, "direct", t=5.0, dc=4), row(1, "direct", t=5.0, dc=6)]  # no line through them
    assert (
        verdict(finding("intercept_below", "hybrid", "direction_changes", other="direct"), hybrid + same_time)
        == NOT_RUN
    )


def test_a_goal_restricts_the_trials_and_a_part_selects_its_own():
    rows = [
        row(3, "none", "box0", t=20),
        row(3, "none", "box1", t=20),
        row(3, "hybrid", "box0", t=19),
        row(3, "hybrid", "box1", t=18),
        row(3, "direct", "box0", t=30),
        row(3, "direct", "box1", t=10),
        row(1, "direct", "box1", t=50),
    ]
    assert verdict(finding("lowest", "direct", part=3, goal="box1"), rows) == REPRODUCED
    assert verdict(finding("highest", "direct", part=3, goal="box0"), rows) == REPRODUCED
    assert verdict(finding("lowest", "direct", part=3), rows) == NOT_REPRODUCED  # both goals: 20 vs 18.5
    assert verdict(finding("highest", "direct", part="all", goal="box1"), rows) == REPRODUCED  # part 1's 50 counts
    assert sr.check_finding(finding("lowest", "direct", part=3, goal="box2"), rows) == ("no trials", NOT_RUN, "")


def test_a_missing_architecture_or_part_is_not_run_and_says_which():
    assert sr.check_finding(finding("lowest", "sc"), THREE)[1:] == (NOT_RUN, "no trials of SC Only")
    assert sr.check_finding(finding("lower_than", "hybrid", other="sc"), THREE)[1:] == (NOT_RUN, "no trials of SC Only")
    assert sr.check_finding(finding("lowest", "hybrid"), [row(1, "hybrid")])[1:] == (NOT_RUN, "no other architecture")
    assert sr.check_finding(finding("zero", "hybrid", "collisions"), [row(1, "hybrid")])[1] == REPRODUCED  # needs none
    assert sr.check_finding(finding("lowest", "direct", part=2), THREE) == ("no trials", NOT_RUN, "")


def test_a_missing_measure_is_not_measured_never_judged():
    unsplit = [dict(r, obstacle_collisions=None, cube_collisions=None, gripper_obstacle_collisions=None) for r in THREE]
    assert sr.check_finding(finding("zero", "hybrid", "cube_collisions"), unsplit) == (
        "no collisions with the goal cubes",
        NOT_MEASURED,
        "3 of 3 trials lack it",
    )
    assert verdict(finding("zero", "hybrid", "collisions"), unsplit) == REPRODUCED  # every contact is in every row
    note = "not a column of trials.csv"
    assert sr.check_finding(
        finding("lower_than", "hybrid", "path_direction_changes", other="direct", note=note), THREE
    ) == ("no direction changes of the gripper's path", NOT_MEASURED, note)
    partly = THREE[:2] + unsplit[2:]
    assert sr.check_finding(finding("zero", "hybrid", "obstacle_collisions"), partly)[1:] == (
        NOT_MEASURED,
        "1 of 3 trials lack it",
    )


def test_by_construction_names_the_protocol_and_data_against_it_are_flagged():
    holds, fails = ({"outcome": o, "why": "the CA is last"} for o in ("holds", "fails"))
    clean = [row(1, "direct"), row(1, "hybrid")]
    hit = [row(1, "direct", obstacle=1, gripper=1), row(1, "hybrid")]
    f = finding("zero", "direct", "gripper_obstacle_collisions", by_construction=holds)
    assert sr.check_finding(f, clean)[1:] == (BY_CONSTRUCTION, "by construction of the protocol: the CA is last")
    assert sr.check_finding(f, hit)[1:] == (
        NOT_REPRODUCED,
        "against the protocol's construction, to be looked into: the CA is last",
    )
    g = finding("nonzero", "direct", "gripper_obstacle_collisions", by_construction=fails)
    assert sr.check_finding(g, clean)[1:] == (NOT_REPRODUCED, "by construction of the protocol: the CA is last")
    assert sr.check_finding(g, hit)[1] == REPRODUCED


def test_a_collision_finding_is_judged_on_every_contact_and_on_obstacles_only():
    assert [f["measure"] for f in sr.countings(finding("zero", "hybrid", "collisions"))] == list(sr.COUNTINGS)
    assert [f["measure"] for f in sr.countings(finding("zero", "hybrid", "obstacle_collisions"))] == [
        "obstacle_collisions",
        "collisions",
    ]
    judged = sr.countings(
        finding("zero", "direct", "gripper_obstacle_collisions", by_construction={"outcome": "holds", "why": "w"})
    )
    assert [f["measure"] for f in judged] == ["gripper_obstacle_collisions", "collisions", "obstacle_collisions"]
    assert "by_construction" in judged[0] and not any("by_construction" in f for f in judged[1:])
    assert sr.countings(finding("zero", "direct", "cube_collisions")) == [finding("zero", "direct", "cube_collisions")]
    assert len(sr.countings(finding("lowest", "direct"))) == 1


def test_the_schema_knows_exactly_the_report_s_rules_and_measures():
    assert set(param_schema.STUDY_RULES) == set(sr.RULES)
    assert set(param_schema.STUDY_MEASURES) == set(sr.MEASURES)


def test_every_finding_of_study_yaml_is_complete():
    for f in study.load_study_config()["findings"]:
        needs = sr.RULES[f["rule"]][0]
        assert ("other" in f) == (needs == "other"), f
        assert ("tolerance" in f) == (f["rule"] == "close"), f
        assert f["part"] == "all" or f.get("goal", "box0") in study.load_study_config()["parts"][f["part"]]["goals"], f


# --- every finding of config/study.yaml on a fixture study --------------------------------------
# One trial per part, architecture and goal; (time, direction changes, obstacle contacts, of them the gripper's,
# goal-cube contacts, success). Chosen so the thesis's findings hold, except where said in EXCEPT.
FIXTURE = {
    1: {
        "none": {"box0": (20, 10, 0, 0, 0, 1), "box1": (20, 10, 0, 0, 0, 0)},
        "sc": {"box0": (10, 8, 2, 2, 0, 0), "box1": (10, 8, 0, 0, 0, 0)},
        "direct": {"box0": (16, 6, 0, 0, 0, 0), "box1": (16, 6, 0, 0, 0, 0)},
        "hybrid": {"box0": (17, 4, 0, 0, 0, 0), "box1": (17, 4, 0, 0, 0, 0)},
    },
    2: {
        "none": {"box0": (20, 12, 1, 1, 0, 1), "box1": (20, 12, 0, 0, 0, 1)},
        "direct": {"box0": (18, 6, 0, 0, 2, 1), "box1": (18, 6, 0, 0, 1, 1)},
        "hybrid": {"box0": (12, 4, 0, 0, 0, 1), "box1": (12, 4, 0, 0, 0, 1)},
    },
    3: {
        "none": {"box0": (20, 10, 0, 0, 0, 1), "box1": (20, 10, 0, 0, 0, 1)},
        "direct": {"box0": (30, 5, 2, 0, 0, 1), "box1": (10, 5, 0, 0, 0, 1)},  # the arm, not the gripper, hits
        "hybrid": {"box0": (19, 8, 0, 0, 0, 1), "box1": (18, 8, 0, 0, 0, 1)},
    },
}
EXCEPT = {  # (claim, measure): verdict, with why it is not "reproduced"
    ("SC to CA: the obstacle is correctly avoided", "gripper_obstacle_collisions"): BY_CONSTRUCTION,
    ("SC to CA avoids the obstacle", "gripper_obstacle_collisions"): BY_CONSTRUCTION,
    ("SC to CA avoids the obstacle", "collisions"): NOT_REPRODUCED,  # its 3 goal contacts count
    ("SC to CA had two collisions with the obstacle", "gripper_obstacle_collisions"): NOT_REPRODUCED,  # the arm's
    ("SC to CA's path jumps between directions; Hybrid's is smoother", "path_direction_changes"): NOT_MEASURED,
    ("SC to CA has the same timings as SC Only", "time_s"): NOT_REPRODUCED,  # 18 s against 10 s
    ("Hybrid has the same timings as SC Only", "time_s"): NOT_REPRODUCED,  # 15.8 s against 10 s
}


def fixture_rows():
    return [
        row(p, a, g, t, dc, obstacle, gripper, cube, success)
        for p, archs in FIXTURE.items()
        for a, goals in archs.items()
        for g, (t, dc, obstacle, gripper, cube, success) in goals.items()
    ]


def test_every_finding_of_study_yaml_gets_its_known_verdict_on_the_fixture():
    judged = {
        (f["claim"], f["measure"]): sr.check_finding(f, fixture_rows())
        for finding in study.load_study_config()["findings"]
        for f in sr.countings(finding)
    }
    assert set(EXCEPT) <= set(judged)
    wrong = {k: v for k, v in judged.items() if v[1] != EXCEPT.get(k, REPRODUCED)}
    assert not wrong, wrong
    assert judged[("Hybrid's regression line has the (slightly) lower intercept", "direction_changes")][1] == REPRODUCED
    # hybrid: dc = -1.88 + 0.456 t; SC to CA: dc = 6.00 - 0.019 t (numpy.polyfit of the fixture's points)
    assert judged[("SC to CA had two collisions with the obstacle", "gripper_obstacle_collisions")][2].startswith(
        "by construction of the protocol: SC to CA sends the CA's command only"
    )


def test_the_findings_against_hybrid_are_in_study_yaml():
    keys = {
        (f["part"], f.get("goal"), f["measure"], f["rule"], f["arch"], f.get("other"))
        for f in study.load_study_config()["findings"]
    }
    assert (1, None, "time_s", "lower_than", "direct", "hybrid") in keys  # SC to CA slightly faster
    assert (2, None, "cube_collisions", "highest", "direct", None) in keys  # SC to CA's collisions with the goal
    assert (3, "box1", "time_s", "lowest", "direct", None) in keys  # SC to CA the fastest for box1
    assert (3, None, "direction_changes", "lowest", "direct", None) in keys


def test_the_fixture_turns_against_hybrid_where_the_thesis_does_not():
    rows = [dict(r, time_s=r["time_s"] - 8) if r["arch"] == "direct" and r["part"] == 2 else r for r in fixture_rows()]
    f = {x["claim"]: x for x in study.load_study_config()["findings"] if x["part"] == 2}["Hybrid is the fastest"]
    assert sr.check_finding(f, rows)[:2] == ("No Assist 20.00, SC to CA 10.00, Hybrid 12.00", NOT_REPRODUCED)


def test_the_report_table_shows_verdict_and_why():
    findings = [
        finding("zero", "direct", "gripper_obstacle_collisions", by_construction={"outcome": "holds", "why": "w"})
    ]
    table = sr.findings_table(findings, [row(1, "direct"), row(1, "hybrid")])
    assert [r[4:] for r in table] == [
        (
            "the gripper's collisions with obstacles",
            "SC to CA 0.00, Hybrid 0.00",
            BY_CONSTRUCTION,
            "by construction of the protocol: w",
        ),
        ("collisions, every contact", "SC to CA 0.00, Hybrid 0.00", REPRODUCED, ""),
        ("collisions, obstacles only", "SC to CA 0.00, Hybrid 0.00", REPRODUCED, ""),
    ]

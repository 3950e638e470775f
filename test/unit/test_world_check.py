"""World checks before a trial (issue 30): every shipped world passes, each unfit variant is refused
naming its field, passages narrower than the CA's footprint are warned about, names come from a
path's stem."""

import numpy as np
import pytest
from world_variants import REFUSED, variant

from hybrid_sa.campaigns.suite import Trial
from hybrid_sa.protocol.params import node_defaults
from hybrid_sa.protocol.trial import trial_specs
from hybrid_sa.protocol.world import available_worlds, world_stem
from hybrid_sa.sim import world_check as wc


@pytest.mark.parametrize("name", available_worlds())
def test_every_shipped_world_is_fit_and_shows_its_tags(name):
    report = wc.inspect_file(name)
    assert report.errors == []
    assert all(seen for seen, _ in report.tags.values()) and set(report.tags) == {"box0", "box1"}
    assert all(report.reachable.values())
    assert report.image.shape == (480, 640, 3)
    assert (report.image == (0, 255, 0)).all(axis=2).any()  # the tags outlined


SAYS = {
    "goal_far": "lies outside robot.workspace",
    "on_goal": "post overlaps goals[0] (box0) by 70 mm",
    "at_start": "ring overlaps the robot at its start",
    "camera_down": "0.00 deg from vertical",
    "hidden": "the tag of box0 is hidden from the camera by screen",
    "nan": "expected a finite (x, y, z)",
    "negative": "expected positive sizes",
}


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_an_unfit_world_is_refused_naming_its_field_and_why(name, tmp_path):
    path = variant(name, str(tmp_path))
    with pytest.raises(ValueError) as refused:
        wc.refuse_unfit([["arch:=sc", "world:=" + path]])
    assert "world %s: %s: " % (path, REFUSED[name][2]) in str(refused.value)
    assert SAYS[name] in str(refused.value)


def test_a_goal_out_of_reach_is_named_unreachable(tmp_path):
    report = wc.inspect_file(variant("goal_far", str(tmp_path)))
    assert report.reachable["goals[0] (box0)"] is False and report.tags["box0"] == (False, None)
    assert "out of the arm's reach" in " ".join(e for _, e in report.errors)


def test_camera_inside_an_obstacle_unknown_tag_and_overlapping_goals_are_refused(tmp_path):
    def pillar(w):
        w["obstacles"].append({"name": "pillar", "shape": "box", "position": [1.45, 0.0, 0.5], "size": [0.1, 0.1, 1.0]})

    def tag9(w):
        w["goals"][1]["tag_id"] = 9

    def twins(w):
        w["goals"][1]["position"] = [0.95, 0.22, 0.035]

    def unreachable_park(w):
        w["robot"]["park"] = [0.40, 0.0, 1.90]

    found = {
        n: wc.inspect_file(variant(n, str(tmp_path), f)).errors
        for n, f in (("pillar", pillar), ("tag9", tag9), ("twins", twins), ("park", unreachable_park))
    }
    assert found["pillar"][0][0] == "obstacles[2]" and "within camera.near" in found["pillar"][0][1]
    assert found["tag9"] == [
        (
            "goals[1].tag_id",
            "tag 9 named box1 is not in config/goal_detector.yaml standalone_tags "
            "(the goal detector looks for: 0 box0, 1 box1)",
        )
    ]
    assert found["twins"][0][0] == "goals[1]" and "overlaps goals[0] (box0) by 40 mm" in found["twins"][0][1]
    assert [f for f, _ in found["park"]] == ["robot.park"]


def test_start_z_moves_the_start_checked():
    assert wc.inspect_file("sim3", start_z=0.04).errors == []
    assert [f for f, _ in wc.inspect_file("sim3", start_z=0.02).errors] == ["robot.gripper_start"]


def test_a_passage_narrower_than_the_ca_footprint_is_a_warning_with_its_width(tmp_path):
    def narrow(w):
        w["obstacles"][0]["position"][1], w["obstacles"][1]["position"][1] = 0.31, -0.31

    report = wc.inspect_file(variant("narrow", str(tmp_path), narrow))
    assert report.errors == []
    assert report.passages[0][:1] == (pytest.approx(0.12),)
    assert len(report.warnings) == 1 and "0.120 m passage" in report.warnings[0]
    assert wc.inspect_file("sim3").warnings == []


def test_footprint_clearance_boxes_cylinders_yaw():
    box = {"shape": "box", "position": [0.0, 0.0, 0.1], "size": [0.2, 0.2, 0.2]}
    moved = dict(box, position=[0.5, 0.0, 0.1])
    assert wc.clearance(wc.footprint(box), wc.footprint(moved)) == pytest.approx(0.3)
    turned = dict(moved, yaw=np.pi / 4)  # a corner now points at the first box
    assert wc.clearance(wc.footprint(box), wc.footprint(turned)) == pytest.approx(0.4 - 0.1 * np.sqrt(2))
    round_ = {"shape": "cylinder", "position": [0.0, 0.5, 0.1], "radius": 0.1, "height": 0.2}
    assert wc.clearance(wc.footprint(box), wc.footprint(round_)) == pytest.approx(0.3, abs=2e-3)
    assert wc.clearance(wc.footprint(box), wc.footprint(dict(box, position=[0.1, 0.0, 0.1]))) == 0.0


def test_a_world_path_names_trials_by_its_stem():
    assert world_stem("/home/u/my worlds/x.yaml") == "x" and world_stem("sim3") == "sim3"
    trial = Trial("sim3", "/home/u/worlds/x.yaml", "hybrid", "sim_tick", "box0", 0, "not_attracted")
    assert trial.trial_id == "sim3-x-hybrid-box0-e+0"
    p = node_defaults(
        "trial_supervisor",
        trials="",
        trial_name="",
        world="/home/u/worlds/x.yaml",
        arch="hybrid",
        input="sim_tick",
        goal="box1",
        error_index=-1,
    )
    assert trial_specs(p) == [("x_hybrid_sim_tick_box1_-1", "box1", -1)]

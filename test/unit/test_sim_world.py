"""World YAML loading: every shipped world is valid and consistent; malformed ones name their field."""

import copy

import numpy as np
import pytest
import yaml

from hybrid_sa.protocol.params import load_yaml
from hybrid_sa.protocol.world import available_worlds, check_world, goal_target, load_world, world_path

CHAPTER3 = ["sim1_central", "sim1_side", "sim3", "sim4", "myo1", "myo2", "myo3"]
GRIPPER_RADIUS = 0.065


def test_every_chapter3_world_is_there_and_loads():
    assert set(CHAPTER3) <= set(available_worlds())
    for name in CHAPTER3:
        world = load_world(name)
        assert world["name"] == name
        assert [g["id"] for g in world["goals"]] == ["box0", "box1"]
        box0, box1 = world["goals"]
        assert box0["position"][1] > 0 > box1["position"][1]  # box0 left, box1 right


@pytest.mark.parametrize("name", CHAPTER3)
def test_world_geometry_is_consistent(name):
    world = load_world(name)
    lo, hi = world["robot"]["workspace"]["min"], world["robot"]["workspace"]["max"]
    start = world["robot"]["gripper_start"]
    assert np.all(lo <= start) and np.all(start <= hi)
    table_top = world["table"]["center"][2] + world["table"]["size"][2] / 2.0
    assert table_top == pytest.approx(0.0)
    for goal in world["goals"]:
        assert goal["position"][2] == pytest.approx(goal["size"] / 2.0)  # resting on the table
        assert np.all(lo[:2] <= goal["position"][:2]) and np.all(goal["position"][:2] <= hi[:2])
    for o in world["obstacles"]:
        height = o["size"][2] if o["shape"] == "box" else o["height"]
        assert o["position"][2] == pytest.approx(height / 2.0)
        assert height > start[2] + 0.12  # taller than the gripper (palm top 0.12 above its centre)
        # no obstacle touches the gripper's start or a cube
        for point, clearance in [(start, GRIPPER_RADIUS)] + [(g["position"], g["size"] / 2) for g in world["goals"]]:
            assert _planar_distance(o, point[:2]) > clearance


def test_sim3_and_sim4_passages_follow_one_clearance_rule():
    """Thesis Fig. 3.13: both "just big enough"; one width for the central passage and the side ones."""
    passages = _free_intervals("sim3") + _free_intervals("sim4")
    assert len(passages) == 3 and len({round(b - a, 3) for a, b in passages}) == 1


def _free_intervals(name):
    """(y_min, y_max) of the free stretches of the obstacles' line x, at 5 mm steps (ends rounded to 5 cm)."""
    world = load_world(name)
    ys = np.round(np.arange(-0.60, 0.60001, 0.005), 4)
    x = world["obstacles"][0]["position"][0]
    free = [all(_planar_distance(o, (x, y)) > 0 for o in world["obstacles"]) for y in ys]
    edges = np.flatnonzero(np.diff(np.r_[0, free, 0]))
    return [(round(ys[a] - 0.005, 2), round(ys[b - 1] + 0.005, 2)) for a, b in zip(edges[::2], edges[1::2])]


@pytest.mark.parametrize(
    "name, gaps",
    [("sim3", [(-0.10, 0.10)]), ("sim4", [(0.15, 0.35), (-0.35, -0.15)]), ("myo3", [(0.13, 0.37), (-0.37, -0.13)])],
)
def test_passages_are_just_wider_than_the_gripper(name, gaps):
    """Along x = the wall, the free y intervals are exactly the documented passages (diameter + 7..11 cm)."""
    world = load_world(name)
    ys = np.round(np.arange(-0.60, 0.60001, 0.005), 4)
    x = world["obstacles"][0]["position"][0]
    free = np.array([all(_planar_distance(o, (x, y)) > 0 for o in world["obstacles"]) for y in ys])
    expected = np.zeros_like(free)
    for a, b in gaps:
        assert 2 * GRIPPER_RADIUS + 0.06 < b - a < 2 * GRIPPER_RADIUS + 0.12
        expected |= (ys > a) & (ys < b)
    np.testing.assert_array_equal(free, expected)


def test_goal_target_is_above_the_top_face():
    goal = load_world("sim1_central")["goals"][0]
    np.testing.assert_allclose(goal_target(goal, 0.05), goal["position"] + [0, 0, goal["size"] / 2 + 0.05])


def _raw():
    return load_yaml(world_path("sim1_central"))


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda w: w["goals"][1].pop("size"), "goals[1].size: missing"),
        (lambda w: w["goals"][0].update(position=[1, 2]), "goals[0].position"),
        (lambda w: w["goals"][1].update(id="box0"), "duplicate goal ids"),
        (lambda w: w["goals"][0].update(tag_id="zero"), "goals[0].tag_id"),
        (lambda w: w["obstacles"][0].update(shape="sphere"), "obstacles[0].shape"),
        (lambda w: w["obstacles"][0].update(radius=-0.1), "obstacles[0].radius"),
        (lambda w: w["obstacles"][0].update(name="box1"), "body names must be unique"),
        (lambda w: w["robot"].pop("park"), "robot.park: missing"),
        (lambda w: w["robot"]["workspace"].update(min=[2, 0, 0]), "robot.workspace"),
        (lambda w: w["robot"].update(gripper_start=[0.4, float("nan"), 0.1]), "robot.gripper_start"),
        (lambda w: w["table"].update(size=[1, 0, 1]), "table.size"),
        (lambda w: w.pop("camera"), "camera: missing"),
        (lambda w: w["camera"].update(near=5.0), "camera.near"),
        (lambda w: w["camera"].update(width=0), "camera.width"),
        (lambda w: w.update(goals=[]), "goals"),
    ],
)
def test_malformed_world_names_the_field(edit, field):
    world = copy.deepcopy(_raw())
    edit(world)
    with pytest.raises(ValueError, match="world bad: .*" + field.replace("[", r"\[").replace("]", r"\]")):
        check_world(world, "bad")


def test_malformed_file_and_missing_world(tmp_path):
    path = tmp_path / "broken.yaml"
    raw = _raw()
    del raw["goals"][0]["tag_id"]
    path.write_text(yaml.safe_dump(raw))
    with pytest.raises(ValueError, match=r"goals\[0\]\.tag_id: missing"):
        load_world(str(path))
    with pytest.raises(ValueError, match="no file"):
        load_world("no_such_world")


def _planar_distance(o, point):
    """Distance in the table plane from point to an obstacle's footprint (<= 0 inside)."""
    d = np.asarray(point, float) - o["position"][:2]
    if o["shape"] == "box":
        half = np.asarray(o["size"][:2]) / 2.0
        outside = np.maximum(np.abs(d) - half, 0.0)
        return float(np.linalg.norm(outside)) if np.any(outside > 0) else float(np.max(np.abs(d) - half))
    return float(np.linalg.norm(d) - o["radius"])

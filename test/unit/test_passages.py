"""Mirror and passage worlds (hybrid_sa.campaigns.passages): seeded, within the passage rule, open to the CA, as shipped."""

import numpy as np
import pytest

from hybrid_sa.campaigns import passages
from hybrid_sa.control.goal_aware import goal_distance_fields
from hybrid_sa.inputs.sim_input import max_error
from hybrid_sa.protocol.params import config_path, load_defaults
from hybrid_sa.protocol.world import check_world, load_world

CA = load_defaults("ca")
SHIPPED = ["gen%02d" % k for k in range(passages.COUNT)]


def shipped_text(name):
    with open(config_path("worlds", name + ".yaml")) as f:
        return f.read()


def test_the_shipped_worlds_are_the_generators_output_for_its_seed():
    generated = passages.passage_worlds(passages.SEED, passages.COUNT)
    for world in generated:
        assert shipped_text(world["name"]).endswith(passages.world_yaml(world, ""))
    for name in passages.MIRRORED:
        mirror = passages.mirror_world(load_world(name), name + "_mirror")
        assert shipped_text(name + "_mirror").endswith(passages.world_yaml(mirror, ""))


def test_the_same_seed_gives_the_same_worlds_and_another_seed_others():
    a, b, c = (passages.passage_worlds(s, 3) for s in (5, 5, 6))
    assert [passages.world_yaml(w, "") for w in a] == [passages.world_yaml(w, "") for w in b]
    assert [passages.world_yaml(w, "") for w in a] != [passages.world_yaml(w, "") for w in c]


@pytest.mark.parametrize("name", SHIPPED)
def test_a_passage_world_keeps_the_passage_rule(name):
    world = load_world(name)
    gaps = world["gaps"]
    assert 1 <= len(gaps) <= 2
    assert all(passages.MIN_GAP - 1e-9 <= hi - lo <= passages.MAX_GAP + 1e-9 for lo, hi in gaps)
    assert passages.MIN_GAP == pytest.approx(0.20)  # gripper 0.11 + margin 0.09 = CA footprint + 3 cm a side
    walls = world["obstacles"]
    covered = sum(o["size"][1] for o in walls) + sum(hi - lo for lo, hi in gaps)
    assert covered == pytest.approx(2 * passages.Y_LIMIT, abs=2e-3)  # wall + gaps span the workspace
    assert all(o["size"][1] >= passages.MIN_PIECE - 1e-3 for o in walls)
    back = max(o["position"][0] + o["size"][0] / 2 for o in walls)
    start = world["robot"]["gripper_start"]
    g = {x["id"]: x["position"] for x in world["goals"]}
    assert g["box0"][1] > g["box1"][1], "box0 on the left"
    assert min(p[0] for p in g.values()) > back + 0.1
    assert max_error(start, g["box0"], g["box1"]) >= passages.MIN_BOUND - 1e-9


@pytest.mark.parametrize("name", SHIPPED + ["sim3", "sim4", "sim3_mirror", "sim4_mirror"])
def test_both_goals_can_be_reached_by_the_cas_footprint_from_the_start(name):
    world = load_world(name)
    cm = passages.world_costmap(world, 0.01, CA["inscribed_radius"], CA["inflation_radius"], CA["cost_scaling_factor"])
    fields = goal_distance_fields(cm, [g["position"][:2] for g in world["goals"]])
    start = np.floor((world["robot"]["gripper_start"][:2] - cm.origin) / cm.resolution).astype(int)
    d = fields[:, start[1], start[0]]
    assert np.all(np.isfinite(d))
    straight = [np.hypot(*(g["position"][:2] - world["robot"]["gripper_start"][:2])) for g in world["goals"]]
    assert np.all(d >= np.array(straight) - 0.02)


def test_a_mirror_reflects_every_body_and_twice_is_the_world():
    sim4 = load_world("sim4")
    mirror = load_world("sim4_mirror")
    for a, b in zip(sim4["goals"] + sim4["obstacles"], mirror["goals"] + mirror["obstacles"]):
        assert a.get("id", a.get("name")) == b.get("id", b.get("name"))
        np.testing.assert_allclose(b["position"], a["position"] * [1, -1, 1])
    assert mirror["goals"][0]["id"] == "box0" and mirror["goals"][0]["position"][1] < 0
    twice = check_world(passages.mirror_world(mirror, "sim4"), "sim4")
    assert passages.world_yaml(twice, "") == passages.world_yaml(sim4, "")

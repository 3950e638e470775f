"""The worlds with scheduled obstacles (issue 33: config/worlds/dyn_*.yaml) as their headers describe them, in
the simulator's own PyBullet: each passes the world check; the slider is off the gripper's straight path when
the first cloud is taken and on it within the arrival window of a gripper at 0.1-0.2 m/s, inside the workspace
and clear of walls and cubes throughout; the appearing prism is absent before 1.0 s and present (in the
camera's view too) after, the removed one the other way round."""

import itertools

import numpy as np
import pytest

from hybrid_sa.protocol.params import load_defaults, node_defaults
from hybrid_sa.protocol.world import load_world
from hybrid_sa.sim import world_check as wc
from hybrid_sa.sim.simulation import ABSENT, Simulation

SLIDERS = {"dyn_slide05": 0.05, "dyn_slide10": 0.10, "dyn_slide20": 0.20}
EVENTS = {"dyn_appear": "appear", "dyn_removed": "remove"}
# the straight path of the headers: start -> sim3's gap -> box0
PATH = np.array([[0.40, 0.0], [0.68, 0.0], [0.95, 0.25]])
WINDOW = (2.2, 4.4)  # [s] when a gripper at 0.2 / 0.1 m/s reaches the slider's line x 0.80 on PATH
CROSSING = (0.111, 3.0)  # PATH's y at x 0.80, and when the 0.10 and 0.20 m/s sliders' centres are there
CA_RADIUS = float(load_defaults("ca")["inscribed_radius"])


POINTS = np.concatenate([np.linspace(a, b, int(np.linalg.norm(b - a) / 1e-3) + 2) for a, b in itertools.pairwise(PATH)])


def path_distance(polygon):
    """[m] from a convex footprint (counter-clockwise) to PATH, sampled every mm; 0 on it."""
    a, b = polygon, np.roll(polygon, -1, axis=0)
    d = b - a
    rel = POINTS[:, None] - a[None]
    if np.any(np.all(d[None, :, 0] * rel[..., 1] - d[None, :, 1] * rel[..., 0] >= 0, axis=1)):
        return 0.0
    s = np.clip(np.einsum("nmk,mk->nm", rel, d) / np.sum(d * d, axis=1), 0.0, 1.0)
    return float(np.linalg.norm(rel - s[..., None] * d[None], axis=2).min())


@pytest.fixture(scope="module")
def sim():
    # ghost obstacles: the arm stands still at its start, nothing may push it; visuals only where a test renders
    s = Simulation("dyn_appear", node_defaults("ur_control", obstacles="ghost", start_z=0.0))
    yield s
    s.close()


@pytest.mark.parametrize("name", sorted(SLIDERS) + sorted(EVENTS))
def test_each_dynamic_world_loads_and_passes_the_world_check(name):
    report = wc.inspect_file(name)
    assert report.errors == [] and all(report.reachable.values())
    assert all(seen for seen, _ in report.tags.values()) and set(report.tags) == {"box0", "box1"}
    # the one narrow passage is meant: the slider 4 cm behind the wall (no room for the gripper between)
    assert all("slider" in w for w in report.warnings) and (name in SLIDERS) == bool(report.warnings)


def footprint_at(world, name, position):
    o = dict(next(o for o in world["obstacles"] if o["name"] == name), position=position)
    return wc.footprint(o)


@pytest.mark.parametrize("name", sorted(SLIDERS))
def test_the_slider_crosses_the_path_in_the_arrival_window_and_stays_on_the_table(sim, name):
    world = load_world(name)
    sim.load(world, visuals=False)
    ws = world["robot"]["workspace"]
    others = [wc.footprint(o) for o in world["obstacles"] if o["name"] != "slider"] + [
        wc.footprint(dict(g, shape="box", size=[g["size"]] * 3)) for g in world["goals"]
    ]
    times, ys, on_path = [], [], []
    for _ in range(round(9.0 / sim.dt) + 1):
        t, position = sim.elapsed, sim.scene.pose("slider")[0]
        polygon = footprint_at(world, "slider", position)
        assert np.all(polygon >= ws["min"][:2]) and np.all(polygon <= ws["max"][:2]), (t, position)
        assert min(wc.clearance(polygon, other) for other in others) > 0.03, (t, position)  # walls 4 cm away
        assert position[0] == pytest.approx(0.80) and position[2] == pytest.approx(0.125)
        times.append(t)
        ys.append(position[1])
        on_path.append(path_distance(polygon) == 0.0)
        sim.tick(np.zeros(3))
    times, ys, on_path = np.array(times), np.array(ys), np.array(on_path)
    assert ys.min() >= -0.16 - 1e-9 and ys.max() <= 0.38 + 1e-9
    # where the first cloud sees it: off the path by twice the CA's radius, so the static map's copy is harmless
    assert path_distance(footprint_at(world, "slider", [0.80, ys[0], 0.125])) >= 2 * CA_RADIUS - 0.005
    assert on_path[(times >= WINDOW[0]) & (times <= WINDOW[1])].any()
    first = times[np.argmax(ys >= CROSSING[0])]
    if SLIDERS[name] >= 0.10:  # fast enough to be at the crossing at 3.0 s from where it waits
        assert first == pytest.approx(CROSSING[1], abs=2 * sim.dt)
    else:  # 0.05 m/s sets off at once; it blocks the path's CA band from 1.9 s
        assert first == pytest.approx(5.42, abs=2 * sim.dt)
        band = [path_distance(footprint_at(world, "slider", [0.80, y, 0.125])) < CA_RADIUS for y in ys]
        assert np.all(np.array(band)[(times >= WINDOW[0]) & (times <= WINDOW[1])])


def prism_seen(sim):
    """Whether the camera's frame shows the prism (the segmentation mask has its body)."""
    _, seg = wc.render_segmented(sim.client, sim.camera)
    return bool((seg == sim.scene.bodies["prism0"]).any())


@pytest.mark.parametrize("name", sorted(EVENTS))
def test_the_prism_appears_or_goes_at_one_second(sim, name):
    world = load_world(name)
    sim.load(world)  # with visuals: the camera's frames are rendered here
    at = next(o for o in world["obstacles"] if o["name"] == "prism0")
    assert at[EVENTS[name]] == 1.0 and path_distance(wc.footprint(at)) == 0.0  # on the straight path to box0
    assert np.allclose(
        at["position"][:2], PATH[0] + 0.40 * (np.r_[0.95, 0.25] - PATH[0]) / np.hypot(0.55, 0.25), atol=1e-3
    )
    seen, present = {}, []
    for _ in range(round(1.5 / sim.dt) + 1):
        t, position = sim.elapsed, sim.scene.pose("prism0")[0]
        there = np.allclose(position, at["position"])
        assert there or np.allclose(position, ABSENT), (t, position)
        present.append((t, there))
        if abs(t - 0.5) < sim.dt / 2 or abs(t - 1.5) < sim.dt / 2:
            seen[round(t, 1)] = prism_seen(sim)
        sim.tick(np.zeros(3))
    before = name == "dyn_removed"
    assert all(there == before for t, there in present if t < 1.0 - sim.dt / 2)
    assert all(there != before for t, there in present if t > 1.0 + sim.dt / 2)
    assert seen == {0.5: before, 1.5: not before}


def test_the_draft_suite_runs_each_architecture_in_each_world_on_both_maps():
    from hybrid_sa.campaigns.suite import load_suite

    trials = load_suite("dynamic")["trials"]
    assert len(trials) == 40 and len({t.trial_id for t in trials}) == 40
    assert {t.world for t in trials} == set(SLIDERS) | set(EVENTS)
    assert {(t.goal, t.error_index, t.input) for t in trials} == {("box0", 0, "sim_periodic")}
    for sim, map_ in (("dyn_static", "static"), ("dyn_live", "live")):
        mine = [t for t in trials if t.sim == sim]
        assert {t.launch_extra for t in mine} == {(("map", map_),)}
        assert sorted((t.world, t.arch) for t in mine) == sorted(
            (w, a) for w in set(SLIDERS) | set(EVENTS) for a in ("sc", "direct", "hybrid", "hybrid_goal")
        )

"""SafeVelocitySampler (eq. 2.25-2.28): sampling, safety of the chosen trajectory, rescaling, stop."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hybrid_sa.control.avoidance import SafeVelocitySampler
from hybrid_sa.control.costmap import Costmap2D
from hybrid_sa.protocol.params import load_defaults

CA = load_defaults("ca")
SAMPLER_KEYS = ("v_min", "v_max", "samples", "t_max", "t_samples", "c_scale", "u_scale", "escape_inscribed")


def configured_sampler(**overrides):
    return SafeVelocitySampler(**{**{k: CA[k] for k in SAMPLER_KEYS}, **overrides})


def sim1_map(resolution=0.01):
    """2 m x 2 m at 1 cm from (0, −1), sim1's central obstacle (radius 0.06 at (0.72, 0)), inflated as configured."""
    n = int(round(2.0 / resolution))
    cm = Costmap2D(np.zeros((n, n), np.uint8), resolution, (0.0, -1.0))
    cm.costs[np.linalg.norm(cm.cell_centers() - (0.72, 0.0), axis=-1) <= 0.06] = 254
    return cm.inflate(CA["inscribed_radius"], CA["inflation_radius"], CA["cost_scaling_factor"])


def angle_deg(a, b):
    return np.degrees(np.arccos(np.clip(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)), -1, 1)))


def test_samples_follow_eq_2_25_with_offset_and_times_eq_2_27():
    s = SafeVelocitySampler(v_min=(-0.2, -0.1), v_max=(0.2, 0.3), samples=(5, 3), t_max=1.0, t_samples=4)
    np.testing.assert_allclose(np.unique(s.grid[:, 0]), [-0.2, -0.1, 0.0, 0.1, 0.2], atol=1e-12)
    np.testing.assert_allclose(np.unique(s.grid[:, 1]), [-0.1, 0.1, 0.3], atol=1e-12)
    assert len(s.grid) == 15
    np.testing.assert_allclose(s.times, [0.0, 0.25, 0.5, 0.75])  # j·t_step, t_step = t_max / t_samples


def test_free_space_returns_the_input():
    free = Costmap2D(np.zeros((200, 200), np.uint8), 0.01, (-1.0, -1.0))
    s = configured_sampler()
    for v_in in [(0.1, 0.0), (0.07, 0.03), (-0.013, 0.151), (0.0, -0.2)]:
        np.testing.assert_allclose(s.safe_velocity(free, (0.0, 0.0), v_in), v_in, atol=1e-12)


def test_command_straight_at_the_obstacle_is_turned_aside_with_the_same_norm():
    cm, s = sim1_map(), configured_sampler()
    v_in = np.array([0.1, 0.0])
    for x in [(0.55, 0.0), (0.57, 0.02), (0.52, -0.01)]:
        evaluation = s.evaluate(cm, x, v_in)
        assert not evaluation.safe[-1], "the user's own trajectory runs into the obstacle"
        v = evaluation.velocity
        np.testing.assert_allclose(np.linalg.norm(v), 0.1, rtol=1e-9)
        assert 20.0 < angle_deg(v, v_in) < 90.0, "turned aside, still making progress"


def test_closed_loop_goes_around_and_never_into_the_inscribed_zone():
    cm, s = sim1_map(), configured_sampler()
    x, v_in = np.array([0.45, 0.0]), np.array([0.1, 0.0])
    for _ in range(480):  # 8 s at 60 Hz
        x = x + s.safe_velocity(cm, x, v_in) / 60.0
        assert np.linalg.norm(x - (0.72, 0.0)) - 0.06 > 0.06, "gripper (radius 0.055) near the obstacle"
    assert x[0] > 1.0, "got past the obstacle"


def test_passing_clear_of_the_obstacle_is_left_alone():
    cm, s = sim1_map(), configured_sampler()
    np.testing.assert_allclose(s.safe_velocity(cm, (0.45, 0.17), (0.1, 0.0)), (0.1, 0.0), atol=1e-12)


def test_nothing_survivable_gives_zero():
    cm = Costmap2D(np.zeros((100, 100), np.uint8), 0.01, (0.0, 0.0))
    ring = np.abs(np.linalg.norm(cm.cell_centers() - (0.5, 0.5), axis=-1) - 0.05) < 0.01
    cm.costs[ring] = 254
    s = configured_sampler()
    np.testing.assert_array_equal(s.safe_velocity(cm, (0.5, 0.5), (0.1, 0.0)), [0.0, 0.0])  # walled in
    np.testing.assert_array_equal(s.safe_velocity(cm, (0.55, 0.5), (0.1, 0.0)), [0.0, 0.0])  # on lethal
    np.testing.assert_array_equal(s.safe_velocity(cm, (-0.5, 0.5), (0.1, 0.0)), [0.0, 0.0])  # off the map
    unknown = Costmap2D(np.full((100, 100), 255, np.uint8), 0.01, (0.0, 0.0))
    np.testing.assert_array_equal(s.safe_velocity(unknown, (0.5, 0.5), (0.1, 0.0)), [0.0, 0.0])


def test_zero_input_gives_zero():
    free = Costmap2D(np.zeros((50, 50), np.uint8), 0.01, (0.0, 0.0))
    np.testing.assert_array_equal(configured_sampler().safe_velocity(free, (0.25, 0.25), (0.0, 0.0)), [0.0, 0.0])


def test_stop_winner_gives_zero():
    # graded cost everywhere but the gripper's cell, no weight on u_dist: standing still is cheapest
    cm = Costmap2D(np.full((50, 50), 100, np.uint8), 0.01, (0.0, 0.0))
    cm.costs[25, 25] = 0
    s = SafeVelocitySampler(u_scale=0.0)
    evaluation = s.evaluate(cm, (0.255, 0.255), (0.1, 0.0))
    np.testing.assert_array_equal(evaluation.velocities[evaluation.best], [0.0, 0.0])
    np.testing.assert_array_equal(evaluation.velocity, [0.0, 0.0])


def test_a_slow_sample_is_not_sped_up_into_an_obstacle():
    # the only grid sample (0.05, 0) reaches 4.75 cm: safe; rescaled to |v_in| = 0.2 it would reach 19 cm
    cm = Costmap2D(np.zeros((40, 40), np.uint8), 0.01, (0.0, 0.0))
    cm.costs[:, 10:] = 253
    s = SafeVelocitySampler(v_min=(0.05, 0.0), v_max=(0.05, 0.0), samples=(1, 1), u_scale=0.0)
    evaluation = s.evaluate(cm, (0.0, 0.2), (0.2, 0.0))
    assert np.all(cm.cost_at(evaluation.points[0]) < 253)
    np.testing.assert_array_equal(evaluation.velocity, [0.0, 0.0])


def test_escape_from_an_inscribed_cell():
    cm = sim1_map()
    x = (0.72 - 0.06 - 0.03, 0.0)  # 3 cm from the obstacle: inside the 7 cm inscribed zone
    assert cm.cost_at([x])[0] == 253
    np.testing.assert_array_equal(configured_sampler(escape_inscribed=False).safe_velocity(cm, x, (0.1, 0.0)), [0, 0])
    evaluation = configured_sampler(escape_inscribed=True).evaluate(cm, x, (0.1, 0.0))
    v = evaluation.velocity
    np.testing.assert_allclose(np.linalg.norm(v), 0.1, rtol=1e-9)
    assert v[0] < 0.0, "moves away from the obstacle"
    costs = cm.cost_at(evaluation.executed[evaluation.best])
    assert costs.max() <= 253 and costs[-1] < 253


@st.composite
def scenes(draw):
    """A random map (1-2 cm cells, lethal discs and boxes, unknown patches, inflated), position and v_in."""
    resolution = draw(st.sampled_from([0.01, 0.015, 0.02]))
    rows, cols = draw(st.integers(10, 100)), draw(st.integers(10, 100))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    cm = Costmap2D(np.zeros((rows, cols), np.uint8), resolution, rng.uniform(-1, 1, 2))
    centers = cm.cell_centers()
    for _ in range(draw(st.integers(0, 8))):
        c = rng.uniform(cm.origin, cm.origin + (cols * resolution, rows * resolution))
        if rng.random() < 0.5:
            cm.costs[np.linalg.norm(centers - c, axis=-1) <= rng.uniform(0.005, 0.08)] = 254
        else:
            cm.costs[np.all(np.abs(centers - c) <= rng.uniform(0.005, 0.08, 2), axis=-1)] = 254
    if rng.random() < 0.3:
        cm.costs[np.linalg.norm(centers - centers[rng.integers(rows), rng.integers(cols)], axis=-1) < 0.05] = 255
    inscribed = rng.uniform(0.0, 0.05)
    cm = cm.inflate(inscribed, inscribed + rng.uniform(0.0, 0.1), rng.uniform(1.0, 30.0))
    position = cm.origin + rng.uniform(-0.05, 1.05, 2) * (cols * resolution, rows * resolution)
    v_in = rng.uniform(-0.2, 0.2, 2) * (rng.random() < 0.95)
    return cm, position, v_in, draw(st.booleans())


@settings(max_examples=1000, deadline=None)
@given(scenes())
def test_property_the_chosen_trajectory_never_touches_a_cell_of_cost_253_or_more(scene):
    cm, position, v_in, escape = scene
    s = SafeVelocitySampler(escape_inscribed=escape)
    evaluation = s.evaluate(cm, position, v_in)
    v = evaluation.velocity
    start = cm.cost_at([position])[0]
    if evaluation.best < 0 or np.linalg.norm(v) == 0.0:
        np.testing.assert_array_equal(v, [0.0, 0.0])
        return
    np.testing.assert_allclose(np.linalg.norm(v), np.linalg.norm(v_in), rtol=1e-9)
    executed = position + s.times[:, None] * v  # what the robot does with the command
    np.testing.assert_allclose(executed, evaluation.executed[evaluation.best], atol=1e-12)
    for trajectory in (executed, evaluation.points[evaluation.best]):
        costs = cm.cost_at(trajectory)
        if start < 253:
            assert costs.max() < 253
        else:  # only an escape from an inscribed cell: never lethal/unknown/off-map, out by the end
            assert escape and start == 253 and costs.max() == 253 and costs[-1] < 253

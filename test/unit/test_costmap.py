"""Costmap2D against costmap_2d's definitions (static layer, inflation layer, publisher), with the
expected values computed by hand from those formulas, not from the implementation."""

import math

import numpy as np
import pytest

from hybrid_sa.control.costmap import Costmap2D, cell_distance, occupancy_from_costs
from hybrid_sa.protocol.params import load_defaults

# One lethal cell at the centre of a 9x9 map, resolution 0.25 m, inscribed 0.25 m, inflation 1.0 m
# (4 cells), cost_scaling_factor 2: cost = 254 at d = 0, 253 for d·res <= 0.25, else
# int(252·exp(-2·(d·res − 0.25))) while d <= 4 cells, e.g. d = √2: 252·e^-0.2071 = 204.8 -> 204,
# d = 2: 252·e^-0.5 = 152.8 -> 152, d = 3: 252·e^-1 = 92.7 -> 92, d = 4: 252·e^-1.5 = 56.2 -> 56,
# d = √17 > 4 cells: not inflated.
SINGLE_OBSTACLE_INFLATED = np.array(
    [
        [0, 0, 0, 0, 56, 0, 0, 0, 0],
        [0, 0, 68, 85, 92, 85, 68, 0, 0],
        [0, 68, 101, 135, 152, 135, 101, 68, 0],
        [0, 85, 135, 204, 253, 204, 135, 85, 0],
        [56, 92, 152, 253, 254, 253, 152, 92, 56],
        [0, 85, 135, 204, 253, 204, 135, 85, 0],
        [0, 68, 101, 135, 152, 135, 101, 68, 0],
        [0, 0, 68, 85, 92, 85, 68, 0, 0],
        [0, 0, 0, 0, 56, 0, 0, 0, 0],
    ],
    dtype=np.uint8,
)


def single_obstacle_map(value=254):
    costs = np.zeros((9, 9), np.uint8)
    costs[4, 4] = value
    return Costmap2D(costs, 0.25, (0.0, 0.0))


def reference_inflation(costs, resolution, inscribed, inflation, k):
    """costmap_2d's InflationLayer written out cell by cell (nearest lethal cell, max with the old cost,
    unknown cells only take costs >= 253)."""
    rows, cols = costs.shape
    lethal = [(r, c) for r in range(rows) for c in range(cols) if costs[r, c] == 254]
    cell_radius = math.ceil(inflation / resolution)  # Costmap2D::cellDistance
    out = costs.copy()
    for r in range(rows):
        for c in range(cols):
            if not lethal:
                continue
            d = min(math.hypot(r - lr, c - lc) for lr, lc in lethal)
            if d > cell_radius:
                continue
            if d == 0:
                cost = 254
            elif d * resolution <= inscribed:
                cost = 253
            else:
                cost = int(252 * math.exp(-k * (d * resolution - inscribed)))
            old = int(costs[r, c])
            out[r, c] = (cost if cost >= 253 else old) if old == 255 else max(old, cost)
    return out


def test_static_layer_interpretation():
    grid = [[-1, 0, 50], [99, 100, 127]]
    cm = Costmap2D.from_occupancy(grid, 0.1, (0.0, 0.0))
    # -1 -> 255; v < 100 -> int(v / 100 · 254): 50 -> 127, 99 -> 251; v >= 100 -> 254
    assert cm.costs.tolist() == [[255, 0, 127], [251, 254, 254]]
    free_unknown = Costmap2D.from_occupancy(grid, 0.1, (0.0, 0.0), track_unknown=False)
    assert free_unknown.costs[0, 0] == 0
    low = Costmap2D.from_occupancy([[64, 65, 30]], 0.1, (0.0, 0.0), lethal_threshold=65)
    assert low.costs.tolist() == [[250, 254, 117]]  # 64/65·254 = 250.1, 30/65·254 = 117.2


def test_occupancy_layout_row_is_y():
    # an OccupancyGrid's data, width 3, height 2, row-major from the origin: data[row·width + col]
    data = np.array([0, 0, 100, 0, 0, 0], dtype=np.int8).reshape(2, 3)
    cm = Costmap2D.from_occupancy(data, 0.5, (1.0, 2.0))
    # cell (col 2, row 0) spans x in [2.0, 2.5), y in [2.0, 2.5)
    assert cm.cost_at([[2.25, 2.25]])[0] == 254
    assert cm.cost_at([[1.25, 2.75]])[0] == 0


def test_inflation_single_obstacle_cell_for_cell():
    inflated = single_obstacle_map().inflate(0.25, 1.0, 2.0)
    np.testing.assert_array_equal(inflated.costs, SINGLE_OBSTACLE_INFLATED)


def test_inflation_returns_a_new_map():
    cm = single_obstacle_map()
    cm.inflate(0.25, 1.0, 2.0)
    assert cm.costs.sum() == 254


def test_inflation_radius_rounds_up_to_whole_cells():
    # Costmap2D::cellDistance: 0.6 m / 0.25 m = 2.4 -> 3 cells: d = 2 (152), d = √5 (135) and d = 3
    # (0.75 m, beyond 0.6 m: 92) are inflated, d = √10 > 3 cells is not
    inflated = single_obstacle_map().inflate(0.25, 0.6, 2.0).costs
    assert inflated[4, 6] == 152
    assert inflated[5, 6] == 135
    assert inflated[4, 7] == 92
    assert inflated[5, 7] == 0
    # 0.2 m / 0.25 m = 0.8 -> 1 cell: the 4 neighbours (0.25 m > inscribed 0.1 m) get
    # int(252·exp(-2·0.15)) = 186, the diagonals (√2 cells) nothing
    one = single_obstacle_map().inflate(0.1, 0.2, 2.0).costs
    assert one[3:6, 3:6].tolist() == [[0, 186, 0], [186, 254, 186], [0, 186, 0]]
    assert one.sum() == 254 + 4 * 186


def test_cell_distance_rounds_up_but_not_floating_point_noise():
    # Costmap2D::cellDistance = max(0, ceil(d / res)): a real fraction of a cell rounds up
    assert cell_distance(4.1, 1.0) == 5
    assert cell_distance(10.5, 1.0) == 11
    assert cell_distance(0.1501, 0.01) == 16  # 0.1 mm beyond 15 cells
    assert cell_distance(0.0, 0.01) == 0
    assert cell_distance(-1.0, 0.5) == 0
    # quotients a rounding error off a whole number: 0.07 / 0.01 = 7.000000000000001,
    # 0.6 / 0.2 = 2.9999999999999996, 0.15 m at the float32 resolution of an OccupancyGrid = 15.0000003
    assert cell_distance(0.07, 0.01) == 7
    assert cell_distance(0.6, 0.2) == 3
    assert cell_distance(0.15, float(np.float32(0.01))) == 15
    assert cell_distance(3.0, float(np.float32(0.1))) == 30


def test_shipped_configuration_inflates_exactly_15_cells_at_either_float_width():
    ca, resolution = load_defaults("ca"), load_defaults("octomap")["resolution"]
    assert (ca["inflation_radius"], resolution) == (0.15, 0.01)  # the case this test is about
    costs = np.zeros((41, 41), np.uint8)
    costs[20, 20] = 254
    rows, cols = np.indices(costs.shape)
    within = (rows - 20) ** 2 + (cols - 20) ** 2 <= 15**2
    params = ca["inscribed_radius"], ca["inflation_radius"], ca["cost_scaling_factor"]
    expected = reference_inflation(costs, resolution, *params)
    for res in (resolution, float(np.float32(resolution))):  # as in config, as an OccupancyGrid carries it
        inflated = Costmap2D(costs, res, (0.0, 0.0)).inflate(*params).costs
        # out to 15 cells (the graded cost there is 252·e^-0.8 = 113), nothing beyond
        assert inflated[20, 35] == 113 and inflated[21, 35] == 0 and inflated[20, 36] == 0
        np.testing.assert_array_equal(inflated > 0, within)
        np.testing.assert_array_equal(inflated, expected)


def test_inflation_keeps_higher_costs_and_unknown():
    cm = single_obstacle_map()
    cm.costs[4, 5] = 255  # unknown at d = 1: takes the inscribed cost
    cm.costs[4, 6] = 255  # unknown at d = 2: the graded 152 does not replace unknown
    cm.costs[4, 7] = 200  # static cost above the inflation's 92 at d = 3: kept
    cm.costs[4, 1] = 10  # below the inflation's 92: raised
    inflated = cm.inflate(0.25, 1.0, 2.0).costs
    assert inflated[4, 5] == 253
    assert inflated[4, 6] == 255
    assert inflated[4, 7] == 200
    assert inflated[4, 1] == 92


def test_inflation_matches_cellwise_reference_on_random_maps():
    rng = np.random.default_rng(5)
    for _ in range(20):
        costs = rng.choice([0, 0, 0, 0, 0, 0, 30, 254, 255], size=(12, 15)).astype(np.uint8)
        cm = Costmap2D(costs, 0.125, (-1.0, 0.5))
        expected = reference_inflation(costs, 0.125, 0.2, 0.6, 3.0)
        np.testing.assert_array_equal(cm.inflate(0.2, 0.6, 3.0).costs, expected)


def test_inflation_without_obstacles_or_radius_changes_nothing():
    free = Costmap2D(np.full((5, 5), 7, np.uint8), 0.25, (0.0, 0.0))
    np.testing.assert_array_equal(free.inflate(0.25, 1.0, 2.0).costs, free.costs)
    none = single_obstacle_map().inflate(0.1, 0.0, 2.0)  # 0 cells: costmap_2d skips the inflation
    assert none.costs.sum() == 254


def test_clear_square_frees_cells_whose_centres_are_inside():
    cm = Costmap2D(np.full((4, 4), 254, np.uint8), 0.5, (0.0, 0.0))  # centres at 0.25, 0.75, 1.25, 1.75
    cm.clear_square((1.0, 1.0), 1.0)  # [0.5, 1.5]²: centres 0.75 and 1.25 on both axes
    expected = np.full((4, 4), 254, np.uint8)
    expected[1:3, 1:3] = 0
    np.testing.assert_array_equal(cm.costs, expected)
    cm.clear_square((0.25, 1.75), 0.5)  # edges included: exactly the corner cell (row 3, col 0)
    assert cm.costs[3, 0] == 0 and cm.costs[3, 1] == 254 and cm.costs[2, 0] == 254


def test_clearing_before_inflation_removes_the_obstacle_entirely():
    cm = single_obstacle_map()
    cm.clear_square((1.125, 1.125), 0.25)  # the obstacle cell's centre
    assert cm.inflate(0.25, 1.0, 2.0).costs.sum() == 0


def test_cost_at_inside_outside_and_non_finite():
    cm = Costmap2D(np.arange(6, dtype=np.uint8).reshape(2, 3), 0.5, (-1.0, 1.0))
    points = np.array(
        [
            [-1.0, 1.0],  # the origin: cell (0, 0)
            [0.49, 1.99],  # last cell (row 1, col 2)
            [-0.51, 1.49],  # row 0, col 0
            [0.5, 1.2],  # x at the far edge: outside
            [-1.01, 1.2],  # left of the map
            [0.0, 0.99],  # below
            [0.0, 2.0],  # y at the far edge
            [np.nan, 1.2],
            [0.0, np.inf],
        ]
    )
    assert cm.cost_at(points).tolist() == [0, 5, 0, 255, 255, 255, 255, 255, 255]
    batch = cm.cost_at(np.zeros((4, 7, 2)))  # any leading shape, one lookup
    assert batch.shape == (4, 7) and batch.dtype == np.uint8


def test_publisher_value_mapping():
    costs = np.array([0, 1, 2, 127, 252, 253, 254, 255], dtype=np.uint8)
    # 1 + 97·(c − 1) // 251: 127 -> 1 + 12222 // 251 = 49, 252 -> 98
    assert occupancy_from_costs(costs).tolist() == [0, 1, 1, 49, 98, 99, 100, -1]
    cm = Costmap2D(costs.reshape(2, 4), 0.1, (0.0, 0.0))
    assert cm.to_occupancy().dtype == np.int8 and cm.to_occupancy().shape == (2, 4)


def test_invalid_maps_are_refused():
    with pytest.raises(ValueError):
        Costmap2D(np.zeros((0, 3)), 0.1, (0.0, 0.0))
    with pytest.raises(ValueError):
        Costmap2D(np.zeros((2, 3)), 0.0, (0.0, 0.0))
    with pytest.raises(ValueError):
        Costmap2D(np.zeros((2, 3)), float("nan"), (0.0, 0.0))

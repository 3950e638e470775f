"""costmap_2d's own inflation tests, ported to Costmap2D, and checks of where we differ from costmap_2d.

Source: ros-planning/navigation (noetic-devel, commit 9ad64419), costmap_2d/test/inflation_tests.cpp,
run by costmap_2d/test/inflation_tests.launch on the map costmap_2d/test/TenByTen.yaml (+ .pgm).
Each C++ TEST is one test here, its map set-up and every assertion kept; the code is ours, written
from reading theirs. Each test also runs on `costmap2d_wavefront` below (costmap_2d's InflationLayer
written out cell by cell, test-only), which shows that the port asks what costmap_2d itself passes.

How the C++ set-up maps onto Costmap2D.inflate(inscribed_radius, inflation_radius, cost_scaling_factor):
- inscribed_radius: costmap_2d takes it from the footprint (LayeredCostmap::setFootprint ->
  calculateMinAndMaxDistances: the least distance from the robot centre to the polygon's vertices and
  edges). setRadii(layers, length, width, r) sets the rectangle (±width, ±length), whose inscribed
  radius is min(length, width). The circumscribed radius (in the tests' comments) does not enter the
  inflation costs, so it has no counterpart here.
- inflation_radius: setRadii's r (parameter inflation/inflation_radius), in cells by
  Costmap2D::cellDistance, ceil(r / resolution).
- cost_scaling_factor: 1, from inflation_tests.launch (the InflationLayer's default is 10).
- Map: resizeMap(w, h, 1, 0, 0) or TenByTen.yaml: resolution 1 m, origin (0, 0); getCost(mx, my) is
  costs[my, mx]. LayeredCostmap("frame", false, false) tracks no unknown: the master starts free.
- Layers, in costmap_2d's order. The static layer (TenByTen through map_server's trinary conversion,
  then StaticLayer::interpretValue with its defaults: -1 -> 255, >= 100 -> 254, 0 free, trinary or
  not) overwrites the master. The obstacle layer marks each observation's cell lethal: its clearing
  rays free only its own cells and come before all marking (static observations persist), its
  footprint clearing never applies (the footprint around the robot at (0, 0) leaves the map, so
  setConvexPolygonCost refuses it), and CostmapLayer::updateWithMax lets its free cells replace the
  master's unknown ones. Then inflation.
- updateMap after further observations: costmap_2d recomputes a window around what changed; as the
  tests only add obstacles, that is the whole map built anew, which is what `layered_costmap` does.

The static layer has no tests of its own upstream (costmap_2d/test/static_tests.cpp is commented out
as a whole); obstacle_tests.cpp draws the TenByTen master map, which `test_ten_by_ten_...` checks, and
the last tests compare our static layer with StaticLayer::interpretValue value by value.
"""

import math

import numpy as np
import pytest
from scipy.ndimage import distance_transform_edt

from hybrid_sa.control.costmap import FREE_SPACE, INSCRIBED, LETHAL, NO_INFORMATION, Costmap2D, interpret_occupancy
from hybrid_sa.protocol.params import load_defaults

COST_SCALING_FACTOR = 1.0  # inflation_tests.launch: <param name="inflation/cost_scaling_factor" value="1" />

# costmap_2d/test/TenByTen.pgm, 10 x 10 grey pixels, top image row first.
TEN_BY_TEN_PGM = np.array(
    [
        [255, 255, 255, 255, 255, 255, 255, 255, 255, 255],
        [255, 255, 255, 255, 255, 255, 255, 255, 255, 255],
        [255, 255, 255, 255, 255, 255, 255, 26, 26, 26],
        [255, 255, 255, 255, 51, 255, 255, 26, 26, 26],
        [255, 255, 255, 255, 51, 255, 255, 26, 26, 26],
        [179, 179, 255, 255, 255, 255, 255, 255, 255, 255],
        [255, 255, 255, 255, 255, 255, 255, 255, 255, 255],
        [255, 255, 255, 26, 26, 26, 255, 255, 255, 255],
        [255, 255, 255, 255, 255, 255, 255, 0, 0, 0],
        [255, 255, 255, 255, 255, 255, 255, 0, 0, 0],
    ],
    dtype=np.uint8,
)


def map_server_trinary(pixels, occupied_thresh=0.65, free_thresh=0.196):
    """map_server's image_loader, trinary mode, negate 0 (TenByTen.yaml's thresholds): occupancy
    (255 - p) / 255 above occupied_thresh -> 100, below free_thresh -> 0, else -1; the image's top row
    is the map's last (y = height - 1)."""
    occ = (255 - pixels.astype(float)) / 255.0
    return np.where(occ > occupied_thresh, 100, np.where(occ < free_thresh, 0, -1)).astype(np.int8)[::-1]


def layered_costmap(observations, static=None, size=(10, 10)):
    """The master map before inflation (module docstring): static layer, then the obstacle layer's
    lethal observation cells at (x, y) [m], its free cells replacing unknown ones."""
    if static is None:
        costs = np.full(size, FREE_SPACE, np.uint8)
    else:
        costs = Costmap2D.from_occupancy(map_server_trinary(static), 1.0, (0.0, 0.0)).costs
    costs[costs == NO_INFORMATION] = FREE_SPACE
    for x, y in observations:
        costs[int(math.floor(y)), int(math.floor(x))] = LETHAL  # worldToMap at 1 m from (0, 0)
    return Costmap2D(costs, 1.0, (0.0, 0.0))


def compute_cost(distance, inscribed_radius, cost_scaling_factor=COST_SCALING_FACTOR, resolution=1.0):
    """costmap_2d InflationLayer::computeCost, for one distance in cells."""
    if distance == 0:
        return LETHAL
    if distance * resolution <= inscribed_radius:
        return INSCRIBED
    return int((INSCRIBED - 1) * math.exp(-cost_scaling_factor * (distance * resolution - inscribed_radius)))


def neighbours(x, y, shape):
    """The 4-neighbours inside the map, in costmap_2d's order: x - 1, y - 1, x + 1, y + 1."""
    rows, cols = shape
    for nx, ny in ((x - 1, y), (x, y - 1), (x + 1, y), (x, y + 1)):
        if 0 <= nx < cols and 0 <= ny < rows:
            yield nx, ny


def binned(bins):
    """(key, cell) of a growing std::map<double, std::vector<cell>> as costmap_2d iterates it: keys in
    increasing order, cells appended to the current bin still visited in that pass, a bin created
    below the current key never."""
    key = -math.inf
    while any(k > key for k in bins):
        key = min(k for k in bins if k > key)
        i = 0
        while i < len(bins[key]):
            yield key, bins[key][i]
            i += 1


def cell_hypot(dx, dy):
    """cached_distances_[dx][dy]; sqrt of the exact integer, so equal distances make equal keys."""
    return math.sqrt(dx * dx + dy * dy)


def costmap2d_wavefront(costmap, inscribed_radius, inflation_radius, cost_scaling_factor):
    """Test-only: costmap_2d's InflationLayer::updateCosts over the whole map (inflate_unknown false).
    Returns (costs, source distance per cell in cells, inf where the wavefront never came)."""
    res, shape = costmap.resolution, costmap.shape
    radius = max(0, math.ceil(inflation_radius / res))  # Costmap2D::cellDistance as written
    costs = costmap.costs.tolist()  # plain lists: this loop runs cell by cell
    reached = {}  # (x, y) -> distance to its source; seen_ is "in reached"
    lethal = [(x, y, x, y) for y, row in enumerate(costs) for x, c in enumerate(row) if c == LETHAL]
    bins = {0.0: lethal if radius > 0 else []}  # row-major, as its loop over j, i
    for _, (x, y, sx, sy) in binned(bins):
        if (x, y) in reached:
            continue
        reached[x, y] = cell_hypot(x - sx, y - sy)
        cost = compute_cost(reached[x, y], inscribed_radius, cost_scaling_factor, res)
        old = costs[y][x]
        costs[y][x] = cost if old == NO_INFORMATION and cost >= INSCRIBED else max(old, cost)
        for nx, ny in neighbours(x, y, shape):  # enqueue
            distance = cell_hypot(nx - sx, ny - sy)
            if (nx, ny) not in reached and distance <= radius:
                bins.setdefault(distance, []).append((nx, ny, sx, sy))
    source_distance = np.full(shape, np.inf)
    for (x, y), distance in reached.items():
        source_distance[y, x] = distance
    return np.array(costs, np.uint8), source_distance


def ours(costmap, *params):
    return costmap.inflate(*params).costs


def theirs(costmap, *params):
    return costmap2d_wavefront(costmap, *params)[0]


INFLATERS = pytest.mark.parametrize("inflate", [ours, theirs], ids=["Costmap2D", "costmap2d_wavefront"])


def inflated(inflate, length, width, inflation_radius, observations, static=None, size=(10, 10)):
    """setRadii(layers, length, width, inflation_radius), the layers, updateMap: the master's costs."""
    return inflate(
        layered_costmap(observations, static, size), min(length, width), inflation_radius, COST_SCALING_FACTOR
    )


def count(costs, value):
    """countValues(costmap, value)."""
    return int(np.count_nonzero(costs == value))


def validate_point_inflation(costs, mx, my, inflation_radius, inscribed_radius):
    """validatePointInflation: from the one source (mx, my) over 4-neighbours by distance, out to one
    ring beyond inflation_radius, every cell reached costs at least computeCost(its distance)."""
    seen = np.zeros(costs.shape, bool)
    bins = {0.0: [(mx, my)]}
    for key, (x, y) in binned(bins):
        if seen[y, x]:
            continue
        seen[y, x] = True
        dist = cell_hypot(x - mx, y - my)
        assert costs[y, x] >= compute_cost(dist, inscribed_radius), (x, y, dist)
        if dist > inflation_radius:
            continue
        if dist == key:
            dist += 0.001  # as the C++: a cell's neighbours go to the next bin
        bins.setdefault(dist, []).extend(neighbours(x, y, costs.shape))


@INFLATERS
def test_adjacent_to_obstacle_can_still_move(inflate):
    """inflation_tests.cpp, TEST(costmap, testAdjacentToObstacleCanStillMove)."""
    costs = inflated(inflate, 2.1, 2.3, 4.1, [(0, 0)])
    assert costs[0, 0] == LETHAL
    assert costs[0, 1] == INSCRIBED
    assert costs[0, 2] == INSCRIBED
    assert costs[0, 3] < INSCRIBED
    assert costs[1, 2] < INSCRIBED
    assert costs[1, 1] == INSCRIBED


@INFLATERS
def test_inflation_should_not_create_unknowns(inflate):
    """inflation_tests.cpp, TEST(costmap, testInflationShouldNotCreateUnknowns)."""
    costs = inflated(inflate, 2.1, 2.3, 4.1, [(0, 0)])
    assert count(costs, NO_INFORMATION) == 0


@INFLATERS
def test_cost_function_correctness(inflate):
    """inflation_tests.cpp, TEST(costmap, testCostFunctionCorrectness): 100 x 100, inscribed 5, inflation 10.5."""
    costs = inflated(inflate, 5.0, 6.25, 10.5, [(50, 50)], size=(100, 100))
    for i in range(0, math.ceil(5.0) + 1):
        for _ in range(2):  # the C++ asserts each cell twice
            assert costs[50, 50 + i] >= INSCRIBED  # to the right
            assert costs[50, 50 - i] >= INSCRIBED  # to the left
            assert costs[50 + i, 50] >= INSCRIBED  # down
            assert costs[50 - i, 50] >= INSCRIBED  # up
    for i in range(math.ceil(5.0) + 1, math.ceil(10.5) + 1):  # the normalised cost attenuates
        assert costs[50, 50 + i] == compute_cost(i / 1.0, 5.0)


@INFLATERS
def test_inflation_order_correctness(inflate):
    """inflation_tests.cpp, TEST(costmap, testInflationOrderCorrectness): two diagonal obstacles, each
    cell around each at least the cost of its distance to that one."""
    costs = inflated(inflate, 2.1, 2.3, 4.1, [(4, 4), (5, 5)])
    validate_point_inflation(costs, 4, 4, 4.1, 2.1)
    validate_point_inflation(costs, 5, 5, 4.1, 2.1)


@INFLATERS
def test_inflation(inflate):
    """inflation_tests.cpp, TEST(costmap, testInflation): TenByTen, inscribed 1, inflation 1, obstacles added one by one."""
    observations = []

    def update(*observation):
        observations.extend(observation)
        return inflated(inflate, 1, 1, 1, observations, static=TEN_BY_TEN_PGM)

    costs = update()
    assert count(costs, LETHAL) == 20
    assert count(costs, INSCRIBED) == 28
    costs = update((0, 0))  # z 0.4
    assert count(costs, LETHAL) + count(costs, INSCRIBED) == 51
    costs = update((2, 0))
    assert count(costs, LETHAL) + count(costs, INSCRIBED) == 54
    costs = update((1, 9))
    assert costs[9, 1] == LETHAL
    assert costs[9, 0] == INSCRIBED
    assert costs[9, 2] == INSCRIBED
    costs = update((0, 9))  # over-writes its inflated status
    assert costs[9, 0] == LETHAL


@INFLATERS
def test_inflation2(inflate):
    """inflation_tests.cpp, TEST(costmap, testInflation2): an L of obstacles at once, no inflated cell made lethal."""
    costs = inflated(inflate, 1, 1, 1, [(1, 1), (2, 1), (2, 2)], static=TEN_BY_TEN_PGM)
    assert costs[3, 2] == INSCRIBED
    assert costs[3, 3] == INSCRIBED


@INFLATERS
def test_inflation3(inflate):
    """inflation_tests.cpp, TEST(costmap, testInflation3): empty 10 x 10, inscribed 1, inflation 3, obstacle at (5, 5)."""
    empty = layered_costmap([]).costs  # before any updateMap
    assert count(empty, LETHAL) == 0
    assert count(empty, INSCRIBED) == 0
    costs = inflated(inflate, 1, 1.75, 3, [(5, 5)])
    assert np.count_nonzero(costs != FREE_SPACE) == 29
    assert count(costs, LETHAL) == 1
    assert count(costs, INSCRIBED) == 4
    # update again: the inflated map inflated once more, no change
    again = inflate(Costmap2D(costs, 1.0, (0.0, 0.0)), 1, 3, COST_SCALING_FACTOR)
    assert np.count_nonzero(again != FREE_SPACE) == 29
    assert count(again, LETHAL) == 1
    assert count(again, INSCRIBED) == 4


def test_ten_by_ten_master_map_is_the_one_drawn_in_obstacle_tests():
    """costmap_2d/test/obstacle_tests.cpp's drawing of TenByTen in the master ("upper left is 0,0"):
    checks the map set-up above (map_server's y flip and thresholds, the static layer, the obstacle
    layer freeing the two unknown pixels)."""
    lethal_rows = {0: [7, 8, 9], 1: [7, 8, 9], 2: [3, 4, 5], 5: [4, 7, 8, 9], 6: [4, 7, 8, 9], 7: [7, 8, 9]}
    drawn = np.zeros((10, 10), np.uint8)
    for y, xs in lethal_rows.items():
        drawn[y, xs] = LETHAL
    np.testing.assert_array_equal(layered_costmap([], static=TEN_BY_TEN_PGM).costs, drawn)
    static = Costmap2D.from_occupancy(map_server_trinary(TEN_BY_TEN_PGM), 1.0, (0.0, 0.0)).costs
    assert static[4, :2].tolist() == [NO_INFORMATION] * 2  # the 179 pixels, unknown in the static layer


# --- Where we differ from costmap_2d on purpose (hybrid_sa.control.costmap module docstring) ---

CA = load_defaults("ca")
# resolution, (inscribed_radius, inflation_radius, cost_scaling_factor)
SETTINGS = pytest.mark.parametrize(
    "resolution, params",
    [
        (1.0, (2.1, 4.1, COST_SCALING_FACTOR)),  # the ported tests' (testInflationOrderCorrectness)
        (0.01, (CA["inscribed_radius"], CA["inflation_radius"], CA["cost_scaling_factor"])),  # config/ca.yaml
    ],
    ids=["inflation_tests", "config_ca"],
)


def random_maps(count, resolution, shape=(30, 30), seed=22):
    """Random static maps: mostly free, a few lethal, unknown and graded cells."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        costs = rng.choice(
            [FREE_SPACE, LETHAL, NO_INFORMATION, 40, 120], size=shape, p=[0.9, 0.04, 0.02, 0.02, 0.02]
        ).astype(np.uint8)
        yield Costmap2D(costs, resolution, (0.0, 0.0))


@SETTINGS
def test_nearest_lethal_cell_is_never_cheaper_than_costmap2d_wavefront(resolution, params):
    """Ours costs the distance to the truly nearest lethal cell; costmap_2d's wavefront sometimes keeps a
    farther source. On random maps: on known cells ours is never lower, and differs only where the
    wavefront's source is farther than the nearest lethal cell or the wavefront never came; unknown
    cells stay unknown or become inscribed/lethal in both, in ours wherever in costmap_2d."""
    differing = 0
    for costmap in random_maps(300, resolution):
        mine = ours(costmap, *params)
        wave, source_distance = costmap2d_wavefront(costmap, *params)
        nearest = distance_transform_edt(costmap.costs != LETHAL)
        known = costmap.costs != NO_INFORMATION
        assert np.all(mine[known] >= wave[known])
        differ = known & (mine != wave)
        assert np.all(source_distance[differ] > nearest[differ] + 1e-9)
        differing += int(differ.sum())
        for costs in (mine, wave):
            assert np.all((costs[~known] == NO_INFORMATION) | (costs[~known] >= INSCRIBED))
        assert np.all(mine[~known & (wave != NO_INFORMATION)] >= INSCRIBED)
    assert differing > 0  # the maps do hold the case


def interpret_value(value, lethal_threshold, track_unknown_space, trinary_costmap, unknown_cost_value=-1):
    """costmap_2d StaticLayer::interpretValue for one OccupancyGrid value (an unsigned char there)."""
    value, unknown = value & 0xFF, unknown_cost_value & 0xFF
    if value == unknown:
        return NO_INFORMATION if track_unknown_space else FREE_SPACE
    if value >= lethal_threshold:
        return LETHAL
    if trinary_costmap:
        return FREE_SPACE
    return int(float(value) / lethal_threshold * LETHAL)


ALL_INT8 = np.arange(-128, 128, dtype=np.int8)


@pytest.mark.parametrize("lethal_threshold", [0, 1, 50, 65, 99, 100])
@pytest.mark.parametrize("track_unknown", [True, False])
def test_static_layer_is_interpret_value_with_trinary_costmap_false(lethal_threshold, track_unknown):
    """Every int8 value (-1 unknown, 0..100, and the invalid rest) as StaticLayer::interpretValue with
    unknown_cost_value -1 and trinary_costmap false (our decision: lower values are scaled)."""
    expected = [interpret_value(int(v), lethal_threshold, track_unknown, False) for v in ALL_INT8]
    assert interpret_occupancy(ALL_INT8, lethal_threshold, track_unknown).tolist() == expected


@pytest.mark.parametrize("track_unknown", [True, False])
def test_static_layer_equals_costmap2d_default_trinary_on_octomap_values(track_unknown):
    """costmap_2d's default trinary_costmap true makes values below the threshold free; OctoMap's
    projected map holds only -1, 0 and 100, on which ours is the same. Elsewhere exactly the values
    strictly between 0 and the threshold differ."""
    octomap_values = np.array([-1, 0, 100], np.int8)
    assert interpret_occupancy(octomap_values, 100, track_unknown).tolist() == [
        interpret_value(int(v), 100, track_unknown, True) for v in octomap_values
    ]
    trinary = np.array([interpret_value(int(v), 100, track_unknown, True) for v in ALL_INT8])
    differ = interpret_occupancy(ALL_INT8, 100, track_unknown) != trinary
    np.testing.assert_array_equal(differ, (ALL_INT8 > 0) & (ALL_INT8 < 100))


def test_lethal_threshold_outside_costmap2d_range_is_refused():
    """costmap_2d clamps lethal_cost_threshold to 0..100; a value outside is a configuration error here."""
    for threshold in (-1, 101, 255):
        with pytest.raises(ValueError, match="lethal_threshold"):
            interpret_occupancy(ALL_INT8, threshold)

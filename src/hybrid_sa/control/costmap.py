"""2D costmap of the collision avoidance (thesis 2.3.1) with costmap_2d's values and semantics.

Costs are uint8 as in costmap_2d: 0 free, 1..252 graded, 253 inscribed, 254 lethal, 255 unknown.
Arrays are indexed [row = y, col = x]; `origin` is the (x, y) of cell [0, 0]'s outer corner, so the
cell of point p is floor((p - origin) / resolution) and cell centres lie at origin + (i + 0.5)·res.

costmap_2d's own inflation tests (ros-planning/navigation, costmap_2d/test/inflation_tests.cpp) run
against this module in test/unit/test_costmap2d_port.py. Where we differ from costmap_2d (noetic),
on purpose, each checked there:
- Nearest obstacle. The cost of a cell is that of its distance to the truly nearest lethal cell
  (an exact Euclidean distance transform). costmap_2d's InflationLayer propagates a wavefront over
  4-neighbours in which each cell inherits the source of the cell that reached it first, so near two
  or more obstacles a cell can keep a farther source and get a lower cost (or none, when that source
  is beyond the radius). That is rare: on 300 random 30 x 30 maps, 96 cells at a 4.1-cell radius
  and 5 at config/ca.yaml's radii, at most 19 cost units lower. We keep the exact distance: on a
  known cell it is never below costmap_2d's cost (conservative for a collision check), it is what
  the inflation formula describes, a function of where the obstacles are and not of the path a queue
  took, and it is one vectorised call. Nothing here wants costmap_2d's lower values, so there is no
  option to reproduce them.
- Radius to cells. costmap_2d's Costmap2D::cellDistance is ceil(radius / resolution); we round
  the quotient up the same way but first snap a quotient within a relative 1e-6 of a whole number
  onto it (cell_distance), because an OccupancyGrid's float32 resolution turns 0.15 m at 0.01 m into
  15.0000003, which a bare ceil makes 16 cells.
- Static layer. Ours is StaticLayer::interpretValue with trinary_costmap false (a decision: values
  below the lethal threshold are scaled); costmap_2d's default, trinary_costmap true, maps them to
  free. OctoMap's projected map holds only -1, 0 and 100, on which both agree. unknown_cost_value is
  costmap_2d's default -1, and a lethal_threshold outside costmap_2d's clamp range 0..100 is refused
  rather than clamped. inflate_unknown is costmap_2d's default false.
"""

import math

import numpy as np
from scipy.ndimage import distance_transform_edt

FREE_SPACE = 0
INSCRIBED = 253
LETHAL = 254
NO_INFORMATION = 255
# relative slack of cell_distance: float32 resolutions (an OccupancyGrid's) are off by up to 6e-8
CELL_DISTANCE_TOLERANCE = 1e-6


def interpret_occupancy(grid, lethal_threshold=100, track_unknown=True):
    """costmap_2d StaticLayer::interpretValue (trinary_costmap false) on int8 occupancy values
    (-1 unknown, 0..100); lethal_threshold in costmap_2d's range 0..100."""
    if not 0 <= lethal_threshold <= 100:
        raise ValueError("lethal_threshold must lie in 0..100 (costmap_2d's range), got %r" % (lethal_threshold,))
    value = np.asarray(grid).astype(np.int8).view(np.uint8)  # the C++ unsigned char cast: -1 -> 255
    unknown = value == NO_INFORMATION
    # truncation, as C++; with threshold 0 every known value is lethal and the quotient is unused
    scaled = (value.astype(float) / max(lethal_threshold, 1) * LETHAL).astype(np.uint8)
    costs = np.where(value >= lethal_threshold, LETHAL, scaled).astype(np.uint8)
    costs[unknown] = NO_INFORMATION if track_unknown else FREE_SPACE
    return costs


def cell_distance(world_dist, resolution):
    """costmap_2d Costmap2D::cellDistance, ceil(world_dist / resolution) and at least 0, with a quotient
    within CELL_DISTANCE_TOLERANCE (relative) of a whole number taken as that number: 0.15 m at the
    float32 resolution 0.0099999998 is 15 cells, not 16 (module docstring)."""
    cells = world_dist / resolution
    return max(0, math.ceil(cells - CELL_DISTANCE_TOLERANCE * max(1.0, abs(cells))))


def inflation_cost(distance, resolution, inscribed_radius, cost_scaling_factor):
    """costmap_2d InflationLayer::computeCost for distances in cells (thesis 2.3.1, inflation layer)."""
    distance = np.asarray(distance, dtype=float)
    metres = distance * resolution
    factor = np.exp(-cost_scaling_factor * (metres - inscribed_radius))
    cost = ((INSCRIBED - 1) * np.minimum(factor, 1.0)).astype(np.uint8)
    cost = np.where(metres <= inscribed_radius, INSCRIBED, cost)
    return np.where(distance == 0, LETHAL, cost).astype(np.uint8)


def occupancy_from_costs(costs):
    """costmap_2d's Costmap2DPublisher value mapping: 0 -> 0, 1..252 -> 1..98, 253 -> 99, 254 -> 100, 255 -> -1."""
    table = np.empty(256, dtype=np.int8)
    table[0] = 0
    table[1:253] = 1 + (97 * (np.arange(1, 253) - 1)) // 251
    table[INSCRIBED], table[LETHAL], table[NO_INFORMATION] = 99, 100, -1
    return table[np.asarray(costs, dtype=np.uint8)]


class Costmap2D:
    """A costmap_2d-style grid: static-layer interpretation, goal clearing, inflation, batched lookups."""

    def __init__(self, costs, resolution, origin):
        self.costs = np.array(costs, dtype=np.uint8)
        if self.costs.ndim != 2 or self.costs.size == 0:
            raise ValueError("costs must be a non-empty 2D array, got shape %s" % (self.costs.shape,))
        if not (np.isfinite(resolution) and resolution > 0):
            raise ValueError("resolution must be positive, got %r" % (resolution,))
        self.resolution = float(resolution)
        self.origin = np.asarray(origin, dtype=float).reshape(2)

    @classmethod
    def from_occupancy(cls, grid, resolution, origin, lethal_threshold=100, track_unknown=True):
        """From an OccupancyGrid's data as a [row = y, col = x] array, as costmap_2d's static layer."""
        return cls(interpret_occupancy(grid, lethal_threshold, track_unknown), resolution, origin)

    @property
    def shape(self):
        """(rows, cols) = (cells along y, cells along x)."""
        return self.costs.shape

    def cell_centers(self):
        """(rows, cols, 2) array of every cell's centre (x, y)."""
        rows, cols = self.shape
        xs = self.origin[0] + (np.arange(cols) + 0.5) * self.resolution
        ys = self.origin[1] + (np.arange(rows) + 0.5) * self.resolution
        return np.stack(np.meshgrid(xs, ys), axis=-1)

    def clear_square(self, center_xy, side):
        """In place: every cell whose centre lies in the axis-aligned square (edges included) becomes free."""
        centers = self.cell_centers()
        inside = np.all(np.abs(centers - np.asarray(center_xy, dtype=float)) <= side / 2.0, axis=-1)
        self.costs[inside] = FREE_SPACE

    def inflate(self, inscribed_radius, inflation_radius, cost_scaling_factor):
        """New map inflated as costmap_2d's InflationLayer out to cell_distance(inflation_radius) cells, with
        the Euclidean cell distance to the truly nearest lethal cell (module docstring)."""
        out = self.costs.copy()
        cell_inflation_radius = cell_distance(inflation_radius, self.resolution)
        lethal = self.costs == LETHAL
        if cell_inflation_radius == 0 or not lethal.any():
            return Costmap2D(out, self.resolution, self.origin)
        distance = distance_transform_edt(~lethal)
        reach = distance <= cell_inflation_radius
        cost = inflation_cost(distance[reach], self.resolution, inscribed_radius, cost_scaling_factor)
        old = out[reach]
        # unknown cells take only inscribed/lethal costs (costmap_2d with inflate_unknown false)
        unknown = old == NO_INFORMATION
        out[reach] = np.where(unknown, np.where(cost >= INSCRIBED, cost, old), np.maximum(old, cost))
        return Costmap2D(out, self.resolution, self.origin)

    def cost_at(self, points_xy):
        """Costs of the cells containing (..., 2) points in one lookup; off the map (or non-finite) -> 255."""
        points = np.asarray(points_xy, dtype=float)
        return self.cost_at_xy(points[..., 0], points[..., 1])

    def cost_at_xy(self, xs, ys):
        """cost_at for coordinates given as two arrays of one shape (contiguous batches are faster)."""
        fx = (np.asarray(xs, dtype=float) - self.origin[0]) / self.resolution
        fy = (np.asarray(ys, dtype=float) - self.origin[1]) / self.resolution
        rows, cols = self.shape
        inside = (fx >= 0) & (fx < cols) & (fy >= 0) & (fy < rows)  # NaN compares False: outside
        with np.errstate(invalid="ignore"):  # off-map and NaN cells are replaced below
            flat = fy.astype(np.intp) * cols + fx.astype(np.intp)  # truncation == floor when inside
        out = self.costs.ravel().take(flat, mode="clip")
        out[~inside] = NO_INFORMATION
        return out

    def to_occupancy(self):
        """The costs as OccupancyGrid values (costmap_2d's publisher mapping), [row = y, col = x]."""
        return occupancy_from_costs(self.costs)

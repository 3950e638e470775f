"""rviz helpers without ROS: belief colours and sizes, arrows, the gripper trail."""
import math

import numpy as np

from hybrid_sa.visualization import (HIGH_COLOR, LOW_COLOR, Trail, arrow_points, belief_color, belief_scale,
                                     pixel_std, render_area)


def test_belief_colour_and_size_grow_with_probability():
    np.testing.assert_allclose(belief_color(0.0), LOW_COLOR)
    np.testing.assert_allclose(belief_color(1.0), HIGH_COLOR)
    np.testing.assert_allclose(belief_color(0.5), (LOW_COLOR + HIGH_COLOR) / 2)
    np.testing.assert_allclose(belief_color(7.0), HIGH_COLOR)  # clipped
    assert np.allclose(belief_color(math.nan), belief_color(math.nan)[0])  # grey: no belief yet
    assert belief_scale(0.0, 0.06) == 0.06 and math.isclose(belief_scale(1.0, 0.06), 0.09)
    assert belief_scale(math.nan, 0.06) == 0.06


def test_arrow_ends_where_the_velocity_leads():
    start, end = arrow_points((0.4, 0.0, 0.2), (0.15, -0.15, 0.0), 1.0)
    np.testing.assert_allclose(start, (0.4, 0.0, 0.2))
    np.testing.assert_allclose(end, (0.55, -0.15, 0.2))


def test_trail_thins_caps_and_restarts():
    trail = Trail(min_step=0.01, max_points=3, jump=0.2)
    assert trail.add(0.0, (0, 0, 0))
    assert not trail.add(0.1, (0.005, 0, 0))   # too close
    assert trail.add(0.2, (0.02, 0, 0))
    assert trail.add(0.3, (0.04, 0, 0))
    assert trail.add(0.4, (0.06, 0, 0))
    assert len(trail.points) == 3 and trail.points[0][0] == 0.02   # oldest dropped
    assert not trail.add(0.5, (math.nan, 0, 0))
    assert trail.add(0.1, (0.06, 0, 0))        # time went back
    assert len(trail.points) == 1
    assert trail.add(0.2, (0.5, 0, 0))         # jumped: a reset
    assert len(trail.points) == 1 and trail.points[0][0] == 0.5


def test_blank_images_have_no_pixel_variance():
    blank = np.full((800, 1280, 3), 48, dtype=np.uint8)
    assert pixel_std(render_area(blank)) == 0.0
    blank[400:420, 700:720] = 255
    assert render_area(blank).shape == (600, 742, 3) and pixel_std(render_area(blank)) > 5.0

"""rviz helpers without ROS: belief colours and sizes, arrows, the gripper trail, the status board."""

import math

import numpy as np

from hybrid_sa.visualization import (
    HIGH_COLOR,
    LOW_COLOR,
    StatusBoard,
    Trail,
    arrow_points,
    belief_color,
    belief_scale,
    pixel_std,
    render_area,
)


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
    assert not trail.add(0.1, (0.005, 0, 0))  # too close
    assert trail.add(0.2, (0.02, 0, 0))
    assert trail.add(0.3, (0.04, 0, 0))
    assert trail.add(0.4, (0.06, 0, 0))
    assert len(trail.points) == 3 and trail.points[0][0] == 0.02  # oldest dropped
    assert not trail.add(0.5, (math.nan, 0, 0))
    assert trail.add(0.1, (0.06, 0, 0))  # time went back
    assert len(trail.points) == 1
    assert trail.add(0.2, (0.5, 0, 0))  # jumped: a reset
    assert len(trail.points) == 1 and trail.points[0][0] == 0.5


def test_blank_images_have_no_pixel_variance():
    blank = np.full((800, 1280, 3), 48, dtype=np.uint8)
    assert pixel_std(render_area(blank)) == 0.0
    blank[400:420, 700:720] = 255
    assert render_area(blank).shape == (600, 742, 3) and pixel_std(render_area(blank)) > 5.0


def test_the_status_board_shows_the_codes_not_ok_and_an_ended_one_for_its_hold():
    board = StatusBoard(hold=2.0)
    board.update("ca", 0, "OK", "", 1.0)
    board.update("blend", 2, "INPUT_LATE", "no sc/cmd_vel in time", 1.0)
    board.update("ca", 10, "NO_SAFE_TRAJECTORY", "", 1.5)
    assert board.lines(1.5) == ["ca: NO_SAFE_TRAJECTORY", "blend: INPUT_LATE"]  # in STATUS_NODES' order
    board.update("ca", 0, "OK", "", 2.0)
    assert board.lines(3.9) == ["ca: NO_SAFE_TRAJECTORY (ended)", "blend: INPUT_LATE"]
    assert board.lines(4.0) == ["blend: INPUT_LATE"]
    board.update("blend", 0, "OK", "", 4.0)
    board.update("blend", 0, "OK", "", 1.0)  # time went back (a bag looped): the ended ones are forgotten
    assert board.lines(1.0) == []
    board.update("my_node", 1, "SOMETHING", "", 5.0)  # a node not in STATUS_NODES: last
    board.update("sc", 5, "NO_GOALS", "", 5.0)
    assert board.lines(5.0) == ["sc: NO_GOALS", "my_node: SOMETHING"]

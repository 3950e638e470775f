"""The dynamic suite's report (hybrid_sa.campaigns.dynamic_report): the clearance to a moving obstacle from a series."""

import numpy as np

from hybrid_sa.campaigns import dynamic_report as dr
from hybrid_sa.protocol.world import load_world


def series_at(points, t):
    points = np.asarray(points, float)
    return {"t": np.asarray(t, float), "x": points[:, 0], "y": points[:, 1], "z": points[:, 2]}


def test_the_slider_is_the_moving_obstacle_and_a_grasp_centre_on_its_way_is_touched():
    moving = dr.moving_obstacles(load_world("dyn_slide10"))
    assert [name for name, _m, _s in moving] == ["slider"]
    _name, motion, shape = moving[0]
    t = np.linspace(0.0, 8.0, 481)
    on_its_way = motion.position(3.0)  # where it is at 3 s: a grasp centre waiting there is reached
    assert dr.min_clearance(series_at([on_its_way] * len(t), t), moving) == 0.0
    far = motion.position(0.0) + [-0.30, 0.0, 0.0]  # 0.30 m behind its start, along x, never on its line
    assert abs(dr.min_clearance(series_at([far] * len(t), t), moving) - (0.30 - shape[1][0])) < 1e-9


def test_a_removed_obstacle_counts_only_while_present_and_a_prism_by_its_circumscribed_cylinder():
    moving = dr.moving_obstacles(load_world("dyn_removed"))
    ((_name, motion, shape),) = moving
    assert shape[0] == "cylinder"
    centre = motion.position(0.0)
    inside = [centre] * 3
    assert dr.min_clearance(series_at(inside, [0.0, 0.5, 3.0]), moving) == 0.0  # inside while present
    assert np.isnan(dr.min_clearance(series_at(inside, [1.5, 2.0, 3.0]), moving))  # gone from 1.0 s
    beside = centre + [shape[1] + 0.05, 0.0, 0.0]
    assert abs(dr.min_clearance(series_at([beside], [0.0]), moving) - 0.05) < 1e-9


def test_the_table_groups_by_world_map_and_architecture():
    rows = [
        dict(world="w", map=m, arch="hybrid", success=s, time_s=t, moving_contacts=c, contacts=c, min_clearance_m=cl)
        for m, s, t, c, cl in (
            ("static", False, 20.0, 2, 0.0),
            ("live", True, 5.0, 0, 0.04),
            ("live", True, 7.0, 0, 0.02),
        )
    ]
    text = dr.table(rows)
    assert "| w | static | hybrid | 1 | 0 | 2 | 2 | 0.000 | 20.00 |" in text
    assert "| w | live | hybrid | 2 | 2 | 0 | 0 | 0.020 | 6.00 |" in text
    assert text.index("static") < text.index("live")
    assert dr.cost_of_the_static_map(rows) == (
        "static map 0 of 1 successes, 2 contact episode(s) with a moving "
        "obstacle; live map 2 of 2 successes, 0 contact episode(s) with a "
        "moving obstacle."
    )

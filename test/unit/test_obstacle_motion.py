"""Moving, appearing and removed obstacles (hybrid_sa.protocol.obstacle_motion): positions along the declared path,
presence, and each malformed declaration named by the world check."""

import copy
import re

import numpy as np
import pytest

from hybrid_sa.protocol import obstacle_motion as om
from hybrid_sa.protocol.world import check_world, load_world


def slider(**motion):
    return {
        "name": "slider",
        "shape": "box",
        "position": np.array([0.7, -0.3, 0.05]),
        "size": [0.06, 0.06, 0.1],
        "motion": dict({"through": [[0.7, 0.3, 0.05]], "speed": 0.1, "start": 2.0}, **motion),
    }


def test_a_slider_is_held_until_its_start_then_moves_at_its_speed_along_the_path():
    m, problem = om.parse(slider())
    assert problem is None and m.moves and m.changes
    assert np.allclose(m.position(0.0), [0.7, -0.3, 0.05]) and np.allclose(m.position(2.0), [0.7, -0.3, 0.05])
    assert np.allclose(m.position(5.0), [0.7, 0.0, 0.05])  # 3 s at 0.1 m/s: 0.3 m
    assert np.allclose(m.position(30.0), [0.7, 0.3, 0.05])  # once: stays at the end
    assert np.allclose(m.velocity(5.0), [0, 0.1, 0], atol=1e-9)
    b, _ = om.parse(slider(mode="bounce"))
    assert np.allclose(b.position(2.0 + 6.0 + 1.0), [0.7, 0.2, 0.05])  # at the end after 6 s, 1 s back
    assert np.allclose(b.position(2.0 + 12.0), [0.7, -0.3, 0.05])


def test_a_path_of_several_waypoints_is_walked_segment_by_segment():
    m, _ = om.parse(slider(through=[[0.7, 0.0, 0.05], [0.9, 0.0, 0.05]], start=0.0))
    assert np.allclose(m.position(3.0), [0.7, 0.0, 0.05]) and np.allclose(m.position(4.0), [0.8, 0.0, 0.05])


def test_an_obstacle_appears_and_is_removed_at_its_times():
    o = {"name": "late", "shape": "box", "position": np.zeros(3), "size": [0.1, 0.1, 0.1], "appear": 3.0, "remove": 4.5}
    m, _ = om.parse(o)
    assert [m.present(t) for t in (0.0, 2.99, 3.0, 4.49, 4.5)] == [False, False, True, True, False]
    assert not m.moves and m.changes
    still, _ = om.parse({"name": "still", "position": np.zeros(3)})
    assert not still.changes and still.present(1e6)


@pytest.mark.parametrize(
    "change, message",
    [
        ({"motion": {"through": [[0.7, 0.3]], "speed": 0.1}}, "obstacles[2].motion.through: expected a list of finite"),
        ({"motion": {"through": [[0.68, -0.35, 0.125]], "speed": 0.1}}, "two consecutive waypoints coincide"),
        (
            {"motion": {"through": [[0.7, 0.3, 0.1]], "speed": 0.9}},
            "motion.speed: 0.9; expected a speed in (0, 0.5] m/s",
        ),
        (
            {"motion": {"through": [[0.7, 0.3, 0.1]], "speed": 0.1, "mode": "loop"}},
            "motion.mode: 'loop'; one of once, bounce",
        ),
        (
            {"motion": {"through": [[0.7, 0.3, 0.1]], "speed": 0.1, "start": -1}},
            "motion.start: -1; expected a time >= 0 s",
        ),
        ({"motion": {"to": [[0.7, 0.3, 0.1]]}}, "motion: expected {through, speed[, start, mode]}"),
        ({"appear": 3.0, "remove": 2.0}, "removed at 2 s, not after it appears at 3 s"),
        ({"remove": "soon"}, "obstacles[2].remove: 'soon'; expected a time >= 0 s"),
    ],
)
def test_a_malformed_schedule_is_named_by_the_world_check(change, message):
    world = copy.deepcopy(load_world("sim3"))
    world["obstacles"].append(
        dict({"name": "extra", "shape": "box", "position": [0.68, -0.35, 0.125], "size": [0.1, 0.1, 0.1]}, **change)
    )
    with pytest.raises(ValueError, match=re.escape(message)) as e:
        check_world(world, "w")
    assert str(e.value).startswith("world w: obstacles[2]")

"""Volumetric CA core (hybrid_sa.control.volumetric): costmap_2d's cost law in 3D, the voxel rules, goal columns,
the 3D sampler (eq. 2.25V-2.28V) and its arm check (eq. 2.27A), bad maps."""

import numpy as np
import pytest

from hybrid_sa.control.costmap import FREE_SPACE, INSCRIBED, LETHAL, NO_INFORMATION, inflation_cost
from hybrid_sa.control.volumetric import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    ArmMotion,
    Costmap3D,
    GoalColumn,
    MapError,
    VolumetricSampler,
    lethal_voxels,
    voxel_states,
)

RES = 0.01
ORIGIN = np.array([0.2, -0.4, 0.02])
SHAPE = (48, 80, 100)  # z 0.02..0.50, y -0.4..0.4, x 0.2..1.2
INSCRIBED_R, INFLATION_R, K = 0.07, 0.15, 10.0


def centres():
    return [ORIGIN[a] + (np.arange(SHAPE[2 - a]) + 0.5) * RES for a in range(3)]  # xs, ys, zs


def box_mask(lo, hi):
    xs, ys, zs = centres()
    inside = [(v >= a) & (v <= b) for v, a, b in zip((xs, ys, zs), lo, hi)]
    return inside[2][:, None, None] & inside[1][None, :, None] & inside[0][None, None, :]


def wall_map(top=0.14, columns=()):
    """A wall across the whole map at x 0.65..0.70 up to `top`."""
    return Costmap3D.inflated(
        box_mask((0.65, -1, 0), (0.70, 1, top)), RES, ORIGIN, INSCRIBED_R, INFLATION_R, K, columns
    )


def test_cost_law_is_costmap_2d_in_3d():
    lethal = np.zeros(SHAPE, bool)
    lethal[20, 40, 50] = True
    cm = Costmap3D.inflated(lethal, RES, ORIGIN, INSCRIBED_R, INFLATION_R, K)
    xs, ys, zs = centres()
    for dz, dy, dx in [(0, 0, 0), (3, 2, 1), (0, 0, 7), (4, 4, 6), (0, 12, 0), (8, 8, 8), (0, 0, 16)]:
        d = np.sqrt(dx * dx + dy * dy + dz * dz)
        expected = inflation_cost(d, RES, INSCRIBED_R, K) if d <= 15 else FREE_SPACE
        got = cm.cost_at_xyz(xs[50 + dx], ys[40 + dy], zs[20 + dz])
        assert got == expected, (dz, dy, dx)
    assert cm.cost_at_xyz(xs[50], ys[40], zs[20]) == LETHAL
    assert cm.cost_at_xyz(xs[50], ys[40], zs[26]) == INSCRIBED
    assert 0 < cm.cost_at_xyz(xs[50], ys[40], zs[30]) < INSCRIBED
    assert np.isclose(cm.distance_at_xyz(xs[53], ys[44], zs[20]), 0.05)


def test_lookups_off_the_map():
    cm = wall_map()
    assert cm.cost_at_xyz(0.1, 0.0, 0.1) == NO_INFORMATION  # beside the map
    assert cm.cost_at_xyz(0.4, 0.0, 0.0) == FREE_SPACE  # below its bottom: the table the z-range cuts
    assert cm.cost_at_xyz(0.67, 0.0, 0.7) == FREE_SPACE  # above its top
    assert cm.cost_at_xyz(np.nan, 0.0, 0.1) == NO_INFORMATION
    assert np.isinf(cm.distance_at_xyz(0.1, 0.0, 0.1))


def test_a_fast_descent_onto_a_goal_is_not_refused_for_its_look_ahead():
    """v_sc near a low target: 0.2 m/s down, whose 1 s look-ahead ends below the map (the table)."""
    cube = box_mask((0.90, -0.035, 0.0), (0.97, 0.035, 0.07))
    cm = Costmap3D.inflated(
        cube, RES, ORIGIN, INSCRIBED_R, INFLATION_R, K, [GoalColumn(np.array([0.935, 0.0]), 0.13, 0.0)]
    )
    v = np.array([0.01, 0.0, -0.2])
    assert np.array_equal(sampler().safe_velocity(cm, (0.935, 0.0, 0.16), v), v)


def test_unknown_beneath_occupied_is_lethal_and_a_seen_free_underside_stays_free():
    states = np.full((5, 1, 3), UNKNOWN, np.uint8)
    states[4, 0, :] = OCCUPIED  # a plate on top of three columns
    states[0:2, 0, 1] = FREE  # under the middle one: seen free at the bottom
    states[2, 0, 2] = FREE
    lethal = lethal_voxels(states)
    assert lethal[:, 0, 0].all()  # nothing seen beneath: solid
    assert not lethal[0:2, 0, 1].any() and lethal[2:, 0, 1].all()
    assert not lethal[2, 0, 2] and lethal[[0, 1, 3, 4], 0, 2].all()
    assert not lethal_voxels(np.full((3, 2, 2), UNKNOWN, np.uint8)).any()  # shadows with nothing above: free


def test_voxel_states_from_leaves_of_several_sizes():
    lo, hi = np.zeros(3), np.full(3, 0.08)
    states = voxel_states([[0.04, 0.04, 0.04], [0.005, 0.005, 0.075]], [0.08, 0.01], [False, True], RES, lo, hi)
    assert states.shape == (8, 8, 8)
    assert states[7, 0, 0] == OCCUPIED and np.count_nonzero(states == OCCUPIED) == 1
    assert np.count_nonzero(states == FREE) == 511


def test_goal_column_free_from_above_but_its_sides_inflate():
    cube = box_mask((0.90, -0.035, 0.0), (0.97, 0.035, 0.07))
    column = GoalColumn(np.array([0.935, 0.0]), 0.13, 0.0)
    cm = Costmap3D.inflated(cube, RES, ORIGIN, INSCRIBED_R, INFLATION_R, K, [column])
    assert cm.cost_at_xyz(0.935, 0.0, 0.12) == FREE_SPACE  # the grasp target, 5 cm above the top
    assert cm.cost_at_xyz(0.935, 0.0, 0.05) == FREE_SPACE  # inside the cube: the fingers close there
    assert cm.cost_at_xyz(0.84, 0.0, 0.05) >= INSCRIBED  # beside it, below its top: refused
    assert cm.cost_at_xyz(0.84, 0.0, 0.20) < INSCRIBED  # above: the way in
    plain = Costmap3D.inflated(cube, RES, ORIGIN, INSCRIBED_R, INFLATION_R, K)
    assert plain.cost_at_xyz(0.935, 0.0, 0.12) >= INSCRIBED  # without the column the target is blocked
    assert np.isinf(cm.distance_at_xyz(0.935, 0.0, 0.12))  # the arm sees the other obstacles there
    assert cm.distance_at_xyz(0.84, 0.0, 0.05) < 0.075  # and the cube outside the column


def test_from_leaves_refuses_a_map_without_height():
    flat = [[0.505, 0.005, 0.105], [0.605, 0.005, 0.105]]  # one layer of voxels
    with pytest.raises(MapError, match="no height information"):
        Costmap3D.from_leaves(flat, [0.01, 0.01], [True, False], RES, 0.02, 0.5, INSCRIBED_R, INFLATION_R, K)
    with pytest.raises(MapError, match="no leaves"):
        Costmap3D.from_leaves(np.zeros((0, 3)), [], [], RES, 0.02, 0.5, INSCRIBED_R, INFLATION_R, K)
    with pytest.raises(MapError, match="no height information"):  # leaves only outside the z-range
        Costmap3D.from_leaves(
            [[0.505, 0.005, 0.805], [0.505, 0.005, 0.905]],
            [0.01, 0.01],
            [True, True],
            RES,
            0.02,
            0.5,
            INSCRIBED_R,
            INFLATION_R,
            K,
        )


def sampler(**kw):
    return VolumetricSampler(samples=(9, 9, 9), u_scale=10000.0, **kw)


def test_free_space_keeps_the_user_command_exactly():
    v = np.array([0.07, -0.03, 0.02])
    assert np.array_equal(sampler().safe_velocity(wall_map(), (0.3, 0.0, 0.2), v), v)


def test_a_wall_ahead_is_passed_over_at_the_user_speed():
    v = np.array([0.1, 0.0, 0.0])
    out = sampler().safe_velocity(wall_map(), (0.52, 0.0, 0.12), v)
    assert out[2] > 0.03 and out[0] > 0  # up and on, not a stop
    assert np.isclose(np.linalg.norm(out), 0.1)


def test_nothing_safe_gives_zero():
    cm = wall_map()
    assert np.array_equal(sampler().safe_velocity(cm, (0.67, 0.0, 0.10), [0.1, 0.0, 0.0]), np.zeros(3))


def test_arm_check_discards_what_swings_a_link_into_an_obstacle():
    # an obstacle block high up (x 0.60..0.70, z 0.30..0.40): the gripper point at z 0.12 never nears it,
    # a sphere of the arm at z 0.35 that moves with the gripper's x velocity (M: x only) would
    obstacle = box_mask((0.60, -0.05, 0.30), (0.70, 0.05, 0.40))
    cm = Costmap3D.inflated(obstacle, RES, ORIGIN, INSCRIBED_R, INFLATION_R, K)
    arm = ArmMotion(np.array([[0.45, 0.0, 0.35]]), np.array([0.05]), np.array([np.diag([1.0, 1.0, 1.0])]))
    v = np.array([0.12, 0.0, 0.0])
    s = sampler()
    assert np.array_equal(s.safe_velocity(cm, (0.60, 0.0, 0.12), v), v)  # the gripper alone: straight on
    e = s.evaluate(cm, (0.60, 0.0, 0.12), v, arm)
    assert e.best >= 0 and e.arm_checked > 1 and not e.arm_safe[-1]  # v_in itself failed the arm check
    out = e.velocity
    rates = arm.M[0] @ out
    points = arm.centres[0] + np.outer(s.arm_times, rates)
    assert np.all(cm.distance_at_xyz(*points.T) > arm.radii + s.arm_padding)
    assert np.isclose(np.linalg.norm(out), 0.12)
    stuck = ArmMotion(np.array([[0.65, 0.0, 0.35]]), np.array([0.05]), np.array([np.eye(3)]))  # a link inside
    assert np.array_equal(s.safe_velocity(cm, (0.60, 0.0, 0.12), v, stuck), np.zeros(3))


def test_arm_too_close_already_leaves_instead_of_freezing():
    """escape_inscribed: a sphere within radius + padding of an obstacle may move, but not closer."""
    obstacle = box_mask((0.60, -0.05, 0.30), (0.70, 0.05, 0.40))
    cm = Costmap3D.inflated(obstacle, RES, ORIGIN, INSCRIBED_R, INFLATION_R, K)
    near = ArmMotion(np.array([[0.54, 0.0, 0.35]]), np.array([0.05]), np.array([np.eye(3)]))  # 5.5 cm off its face
    v = np.array([0.07, 0.07, 0.0])  # on, and aside
    assert np.array_equal(sampler().safe_velocity(cm, (0.60, 0.0, 0.12), v, near), np.zeros(3))
    s = sampler(escape_inscribed=True)
    out = s.safe_velocity(cm, (0.60, 0.0, 0.12), v, near)
    assert np.isclose(np.linalg.norm(out), np.linalg.norm(v)) and out[0] <= 1e-9  # aside, not towards it
    points = near.centres[0] + np.outer(s.arm_times, near.M[0] @ out)
    d = cm.distance_at_xyz(*points.T)
    assert np.all(d >= d[0])

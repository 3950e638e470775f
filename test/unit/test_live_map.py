"""The live map's pure parts (hybrid_sa.perception.live_map): frames on fixed ticks, a voxel grid's centroids, the map's
age rule and the speed of obstacle its age allows."""

import numpy as np
import pytest

from hybrid_sa.perception import live_map as lm


def test_frames_fall_on_every_kth_tick():
    assert lm.frame_ticks(10.0, 60.0) == 6 and lm.frame_ticks(100.0, 60.0) == 1 and lm.frame_ticks(7.0, 60.0) == 9
    assert [t for t in range(20) if lm.frame_due(t, 6)] == [0, 6, 12, 18]
    with pytest.raises(ValueError, match="camera rate 0"):
        lm.frame_ticks(0, 60.0)


def test_a_voxel_keeps_the_centroid_of_its_points():
    pts = np.array([[0.001, 0.001, 0.001], [0.009, 0.009, 0.009], [0.015, 0.0, 0.0], [-0.005, 0.0, 0.0]])
    out = lm.voxel_downsample(pts, 0.01)
    assert sorted(map(tuple, np.round(out, 4))) == [(-0.005, 0.0, 0.0), (0.005, 0.005, 0.005), (0.015, 0.0, 0.0)]
    rng = np.random.default_rng(1)
    dense = rng.uniform(0, 0.5, (20000, 3))
    thin = lm.voxel_downsample(dense, 0.05)
    assert len(thin) == 1000 and np.all(thin >= 0) and np.all(thin <= 0.5)
    assert lm.voxel_downsample(np.zeros((0, 3)), 0.01).shape == (0, 3)


def test_a_map_too_old_or_from_the_future_is_refused():
    assert lm.map_age_problem(10.0, 9.8, 0.5) is None
    assert lm.map_age_problem(10.0, 9.0, 0.5) == "map 1.000 s old (limit 0.500 s)"
    assert "clock that went back" in lm.map_age_problem(1.0, 2.0, 0.5)


def test_the_avoidable_speed_is_the_clearance_over_the_maps_lag_capped_by_the_arms_speed():
    assert lm.avoidable_obstacle_speed(0.02, 0.1, 0.1, 0.2) == pytest.approx(0.1)
    assert lm.avoidable_obstacle_speed(0.2, 0.1, 0.1, 0.2) == pytest.approx(0.2)
    with pytest.raises(ValueError):
        lm.avoidable_obstacle_speed(0.02, 0.0, 0.0, 0.2)


def test_a_removed_points_ray_clears_the_cells_before_it_but_not_its_own():
    from hybrid_sa.perception.occupancy import OccupancyMap

    m = OccupancyMap(0.02)
    for _ in range(3):
        m.insert(np.array([[0.5, 0.0, 0.0]]), np.zeros(3))  # something that was there
    m.insert(np.array([[1.0, 0.0, 0.0]]), np.zeros(3))  # what the ray ends on
    occupied = lambda x: m.tree.isNodeOccupied(m.tree.search(np.array([x, 0.0, 0.0])))  # noqa: E731
    assert occupied(0.5) and occupied(1.0)
    for _ in range(12):  # octomap's clamped log-odds: ~9 misses undo a saturated hit
        m.clear_rays(np.array([[1.0, 0.0, 0.0]]), np.zeros(3), stop_short=0.05)
    assert not occupied(0.5) and occupied(1.0)
    m.clear_rays(np.zeros((0, 3)), np.zeros(3), 0.05)  # nothing removed: nothing to do


def test_a_map_is_handed_over_at_its_capture_plus_the_latency_never_earlier():
    h = lm.MapHandover(0.1)
    h.offer(1.0, "a")
    assert h.due(1.05) is None and h.due(1.1) == "a" and h.due(1.2) is None  # once
    h.offer(1.2, "b")
    h.offer(1.3, "c")
    assert h.due(1.35) == "b" and h.due(1.5) == "c"
    h.offer(2.0, "d")
    h.offer(2.1, "e")
    assert h.due(2.3) == "e" and h.pending == []  # the newest due; older dropped
    with pytest.raises(ValueError):
        lm.MapHandover(-0.1)


class Jumping:
    """A clock that moves a second on every reading: a wait for anything times out at once."""

    def __init__(self):
        self.now = 0.0

    def __call__(self):
        self.now += 1.0
        return self.now


def test_the_tick_after_a_frame_waits_for_that_frames_map_and_no_older():
    import threading

    cond = threading.Condition()
    acks = lm.MapAcks(timeout=2.5, cond=cond, clock=Jumping())
    assert acks.wait()  # no frame sent: nothing to wait for
    acks.sent(1.0)
    acks.ack(0.9)  # an older frame's map
    assert not acks.wait() and acks.timeouts == 1 and acks.awaiting is None
    acks.sent(1.1)
    acks.ack(1.1)
    assert acks.wait() and acks.timeouts == 1
    acks.sent(1.2)
    acks.ack(1.3)  # a later map: the awaited frame's (or a newer one) is in the handover
    assert acks.wait()
    acks.sent(1.4)
    acks.clear()  # a reset: the old world's frame is not awaited
    assert acks.awaiting is None and acks.acked is None and acks.wait()


def test_a_map_acknowledged_from_another_thread_ends_the_wait():
    import threading

    cond = threading.Condition()
    acks = lm.MapAcks(timeout=30.0, cond=cond)
    acks.sent(2.0)
    threading.Timer(0.05, acks.ack, (2.0,)).start()
    assert acks.wait() and acks.timeouts == 0


def test_a_map_older_than_one_offered_or_in_use_is_refused_out_of_order():
    h = lm.MapHandover(0.1)
    h.in_use(1.0)  # the trial's first map
    assert not h.offer(0.9, "stale view") and not h.offer(1.0, "the same view")
    assert h.offer(1.1, "b") and not h.offer(1.05, "late") and h.due(1.25) == "b"
    h.clear()  # a reset: the next world's maps start over
    assert h.offer(0.5, "c")

"""The per-tick protocol (hybrid_sa.protocol.tick_protocol) on a fake clock: every timing case without a sleep."""

import heapq
import itertools
import math

import pytest

from hybrid_sa.protocol.tick_protocol import (
    BlendWatchdog,
    LockstepGate,
    PreviousTickWeights,
    RequestQueue,
    Verdicts,
    Zero,
    feedback_weight,
    fresh,
)

SC, CA, USER = "sc/cmd_vel", "ca/cmd_vel", "user/cmd_vel"
TIMEOUT, GRACE, USER_TIMEOUT = 0.25, 0.03, 0.8


class FakeClock:
    """Wall time that moves only when told, with events (callables) due at given times."""

    def __init__(self):
        self.now, self.events, self.order = 0.0, [], itertools.count()

    def __call__(self):
        return self.now

    def at(self, when, event):
        heapq.heappush(self.events, (when, next(self.order), event))

    def advance(self, seconds):
        self.run_until(self.now + seconds)

    def run_until(self, end, done=lambda: False):
        """Runs the events due until `end` (or until done()); the clock ends at end, or at the event that made done()."""
        while self.events and self.events[0][0] <= end and not done():
            when, _, event = heapq.heappop(self.events)
            self.now = max(self.now, when)
            event()
        if not done():
            self.now = max(self.now, end)


class FakeCondition:
    """threading.Condition on a FakeClock: wait_for runs the clock's events until the predicate holds."""

    def __init__(self, clock):
        self.clock, self.timeouts = clock, []

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def notify_all(self):
        pass

    def wait_for(self, predicate, timeout):
        self.timeouts.append(timeout)
        self.clock.run_until(self.clock.now + max(0.0, timeout), predicate)
        return predicate()


def watchdog(clock, lockstep=True, inputs=(SC, CA, USER), **kwargs):
    return BlendWatchdog(inputs, USER, lockstep, TIMEOUT, GRACE, USER_TIMEOUT, clock=clock, **kwargs)


def inputs_of(w, stamp, topics):
    for topic in topics:
        w.on_input(topic, stamp)


# --- blend watchdog --------------------------------------------------------------------------------


def test_a_tick_whose_inputs_all_come_is_answered_once_and_never_zeroed():
    clock = FakeClock()
    w = watchdog(clock)
    w.on_pose_tick(1)
    inputs_of(w, 1, (USER, SC, CA))
    assert w.answer(1)
    clock.advance(10.0)
    assert w.expire() == []
    assert not w.answer(1)  # one output per tick


def test_a_late_input_gets_timeout_from_v_in_then_counts_dead_and_gets_dead_grace():
    clock = FakeClock()
    w = watchdog(clock)
    w.on_pose_tick(1)
    clock.advance(0.1)
    inputs_of(w, 1, (USER, CA))  # v_in at 0.1: SC and CA get timeout from then
    clock.advance(TIMEOUT - 1e-6)
    assert w.expire() == []
    clock.advance(2e-6)
    assert w.expire() == [Zero(1, "late", (SC,))]
    assert w.dead == {SC}
    assert not w.answer(1)  # its command, arriving now, is dropped
    w.on_pose_tick(2)
    inputs_of(w, 2, (USER, CA))
    clock.advance(GRACE + 1e-6)  # known dead: only dead_grace
    assert w.expire() == [Zero(2, "dead", (SC,))]
    assert w.on_input(SC, 2)  # arriving again
    assert not w.on_input(SC, 2)
    w.on_pose_tick(3)
    inputs_of(w, 3, (USER, CA))
    clock.advance(GRACE + 1e-6)
    assert w.expire() == []  # the full timeout again
    clock.advance(TIMEOUT)
    assert w.expire() == [Zero(3, "late", (SC,))]


def test_a_second_dead_input_is_late_not_known_dead():
    clock = FakeClock()
    w = watchdog(clock)
    w.dead = {SC}
    w.on_pose_tick(1)
    inputs_of(w, 1, (USER,))
    clock.advance(GRACE + 1e-6)
    assert w.expire() == [Zero(1, "late", (SC, CA))]
    assert w.dead == {SC, CA}


def test_a_paused_user_waits_user_timeout_from_the_pose_and_marks_nothing_dead():
    clock = FakeClock()
    w = watchdog(clock)
    w.on_pose_tick(1)
    clock.advance(USER_TIMEOUT - 1e-6)
    assert w.expire() == []
    clock.advance(2e-6)
    assert w.expire() == [Zero(1, "paused", (SC, CA, USER))]
    assert w.dead == set()


def test_a_resumed_user_gives_sc_and_ca_the_full_timeout_from_its_v_in():
    clock = FakeClock()
    w = watchdog(clock)
    w.on_pose_tick(1)
    clock.advance(0.7)
    inputs_of(w, 1, (USER,))  # v_in 0.7 s after the pose: now SC and CA get 0.25 s
    clock.advance(0.2)  # past user_timeout from the pose
    assert w.expire() == []
    inputs_of(w, 1, (SC, CA))
    assert w.answer(1)


def test_an_input_of_a_newer_tick_counts_for_an_older_one():
    clock = FakeClock()
    w = watchdog(clock, lockstep=False)  # free-run: older ticks stay pending
    w.on_pose_tick(1)
    w.on_pose_tick(2)
    inputs_of(w, 2, (SC, CA))
    clock.advance(TIMEOUT + 1e-6)
    assert w.expire() == [Zero(1, "late", ()), Zero(2, "late", ())]  # nothing missing: the sync did not fire


def test_lockstep_a_newer_pose_tick_ends_older_ticks_unanswered():
    clock = FakeClock()
    w = watchdog(clock)
    w.on_pose_tick(1)
    w.on_pose_tick(2)  # the simulator moved on (timed out, or reset meanwhile)
    assert list(w.pending) == [2]
    assert not w.answer(1)
    clock.advance(10.0)
    assert [z.stamp for z in w.expire()] == [2]


def test_out_of_order_pose_tick_restarts_the_protocol():
    clock = FakeClock()
    w = watchdog(clock)
    w.on_pose_tick(5)
    inputs_of(w, 5, (USER, SC, CA))
    assert w.answer(5)
    w.on_pose_tick(1)  # sim time restarted: every tick forgotten
    assert list(w.pending) == [1] and list(w.answered) == []
    w.on_pose_tick(5)
    assert w.answer(5)  # answered again in the new timeline


def test_free_run_does_not_wait_for_v_in():
    clock = FakeClock()
    w = watchdog(clock, lockstep=False)
    assert w.required == (SC, CA)
    w.on_pose_tick(1)
    clock.advance(TIMEOUT + 1e-6)
    assert w.expire() == [Zero(1, "late", (SC, CA))]


def test_the_watchdog_wakes_at_the_next_deadline_and_at_least_every_dead_grace():
    clock = FakeClock()
    w = watchdog(clock)
    assert w.wake_in() == GRACE
    w.dead = {SC}
    w.on_pose_tick(1)
    inputs_of(w, 1, (USER,))
    clock.advance(0.01)
    assert w.wake_in() == pytest.approx(GRACE - 0.01)
    clock.advance(1.0)
    assert w.wake_in() == 0.0


def test_answered_ticks_are_remembered_up_to_a_bound():
    clock = FakeClock()
    w = watchdog(clock, answered_kept=3)
    for stamp in range(1, 6):
        w.on_pose_tick(stamp)
        assert w.answer(stamp)
    assert list(w.answered) == [3, 4, 5]


def test_any_number_of_inputs():
    clock = FakeClock()
    goal = "goal/cmd_vel"
    w = watchdog(clock, inputs=(SC, CA, goal, USER))
    w.on_pose_tick(1)
    inputs_of(w, 1, (USER, SC, CA))
    clock.advance(TIMEOUT + 1e-6)
    assert w.expire() == [Zero(1, "late", (goal,))]


# --- SC: the previous tick's weights ------------------------------------------------------------


def feedback(clock, wait=0.2, **kwargs):
    return PreviousTickWeights(wait, FakeCondition(clock), **kwargs)


def test_the_first_tick_of_a_trial_has_no_weights_and_the_next_uses_the_previous_ticks():
    clock = FakeClock()
    f = feedback(clock)
    f.add(0, "ready")  # before any tick: not this trial's
    assert f.for_tick(1, expected=True) == (None, None)
    f.ticked(1)
    f.add(1, "w1")
    f.add(2, "w2")  # a newer one does not replace tick 1's
    assert f.for_tick(2, expected=True) == ("w1", None)
    assert f.cond.timeouts == [0.2] and clock.now == 0.0  # there already: no wait


def test_weights_that_arrive_during_the_wait_are_used():
    clock = FakeClock()
    f = feedback(clock)
    f.ticked(1)
    clock.at(0.05, lambda: f.add(1, "w1"))
    assert f.for_tick(2, expected=True) == ("w1", None)
    assert clock.now == pytest.approx(0.05)


def test_weights_later_than_the_wait_fall_back_to_the_latest():
    clock = FakeClock()
    f = feedback(clock)
    f.add(0.5, "older")
    f.ticked(1)
    clock.at(0.3, lambda: f.add(1, "too late"))
    assert f.for_tick(2, expected=True) == ("older", 1)
    assert clock.now == pytest.approx(0.2)


def test_a_reset_during_the_wait_makes_the_tick_a_first_tick():
    clock = FakeClock()
    f = feedback(clock)
    f.ticked(1)

    def new_trial():
        f.reset()
        f.add(0.5, "the new trial's")

    clock.at(0.1, new_trial)
    assert f.for_tick(2, expected=True) == (None, None)
    assert clock.now == pytest.approx(0.1)


def test_without_blend_or_when_the_clock_goes_back_the_latest_weights_are_used_unwaited():
    clock = FakeClock()
    f = feedback(clock)
    f.ticked(5)
    f.add(4, "w4")
    assert f.for_tick(6, expected=False) == ("w4", None)
    assert f.for_tick(3, expected=True) == ("w4", None)
    assert f.cond.timeouts == []


def test_a_shutdown_ends_the_wait():
    clock = FakeClock()
    f = feedback(clock, stop=lambda: True)
    f.add(0, "w0")
    f.ticked(1)
    assert f.for_tick(2, expected=True) == ("w0", None)


def test_weights_are_remembered_up_to_a_bound():
    f = feedback(FakeClock(), kept=2)
    for stamp in range(4):
        f.add(stamp, stamp)
    assert list(f.recent) == [2, 3]


@pytest.mark.parametrize(
    "weights_stamp, w_sc, expected",
    [
        (2.0, 0.3, (1.0, False)),  # stamped with the tick itself, not before it
        (1.9, 0.3, (0.3, False)),
        (1.9, math.nan, (1.0, True)),
        (1.9, 1.5, (1.0, True)),
        (1.4, 0.3, (1.0, False)),  # older than max_age
    ],
)
def test_the_feedback_weight(weights_stamp, w_sc, expected):
    assert feedback_weight(2.0, weights_stamp, w_sc, 0.5) == expected


def test_freshness_is_symmetric_and_inclusive():
    assert fresh(10.0, 9.75, 0.25) and fresh(10.0, 10.25, 0.25)
    assert not fresh(10.0, 9.7, 0.25) and not fresh(10.0, 10.3, 0.25)


# --- simulator: lockstep gate, verdicts, requests -----------------------------------------------


def gate(clock, lockstep=True, timeout=1.0):
    return LockstepGate(lockstep, timeout, FakeCondition(clock), clock=clock)


def never():
    return False


def test_the_gate_takes_the_awaited_command_once():
    clock = FakeClock()
    g = gate(clock)
    g.open(7)
    assert not g.offer(6, "old")
    assert g.offer(7, "cmd")
    assert not g.offer(7, "twice")
    assert g.wrong_stamps == 2
    assert g.wait(never, never) == ("cmd", False)
    assert g.awaiting is None
    assert not g.offer(7, "after the tick")  # the gate is closed between ticks


def test_a_command_during_the_wait_ends_it():
    clock = FakeClock()
    g = gate(clock)
    g.open(7)
    clock.at(0.4, lambda: g.offer(7, "cmd"))
    assert g.wait(never, never) == ("cmd", False)
    assert clock.now == pytest.approx(0.4)


def test_no_command_within_the_timeout_gives_none():
    clock = FakeClock()
    g = gate(clock)
    g.open(7)
    assert g.wait(never, never) == (None, True)
    assert clock.now == pytest.approx(1.0)


def test_a_reset_served_during_the_wait_abandons_the_tick():
    clock = FakeClock()
    g, abandoned = gate(clock), []
    queue = RequestQueue(g.cond)
    g.open(7)
    clock.at(0.3, lambda: queue.put("reset", ""))

    def serve():
        for _ in queue.take(("reset",)):
            abandoned.append(g.abandon())

    assert g.wait(lambda: queue.queued(("reset",)), serve) == (None, False)
    assert g.abandoned and abandoned == [7]
    assert clock.now == pytest.approx(0.3)
    assert not g.offer(7, "the abandoned tick's command")
    g.open(8)  # the next tick waits afresh
    clock.at(0.5, lambda: g.offer(8, "cmd"))
    assert g.wait(lambda: queue.queued(("reset",)), serve) == ("cmd", False)
    assert not g.abandoned


def test_a_render_served_during_the_wait_keeps_the_deadline():
    clock = FakeClock()
    g, served = gate(clock), []
    queue = RequestQueue(g.cond)
    g.open(7)
    clock.at(0.3, lambda: queue.put("render", None))
    clock.at(0.6, lambda: queue.put("pick", None))  # not served during the wait
    assert g.wait(lambda: queue.queued(("render",)), lambda: served.extend(queue.take(("render",)))) == (None, True)
    assert [r.kind for r in served] == ["render"]
    assert clock.now == pytest.approx(1.0)
    assert [r.kind for r in queue.take()] == ["pick"]


def test_a_reset_between_ticks_abandons_nothing():
    g = gate(FakeClock())
    assert g.abandon() is None and not g.abandoned


def test_free_run_keeps_the_latest_command():
    g = gate(FakeClock(), lockstep=False)
    g.open(1)
    assert g.offer(5, "a") and g.offer(3, "b")
    g.open(2)
    assert g.command == "b" and g.awaiting is None and g.wrong_stamps == 0


def test_verdicts_are_awaited_and_older_ones_forgotten():
    clock = FakeClock()
    v = Verdicts(1.0, FakeCondition(clock))
    v.add(1, True)
    v.add(2, False)
    clock.at(0.2, lambda: v.add(3, True))
    assert v.ended(3) == (True, True)
    assert v.verdicts == {}
    assert v.ended(4) == (False, False)
    assert clock.now == pytest.approx(1.2)


def test_requests_are_served_in_order_and_by_kind():
    queue = RequestQueue(FakeCondition(FakeClock()))
    for kind in ("pick", "reset", "render", "pick"):
        queue.put(kind, None)
    assert queue.queued(("render",)) and not queue.queued(("other",))
    assert [r.kind for r in queue.take(("reset", "render"))] == ["reset", "render"]
    assert [r.kind for r in queue.take()] == ["pick", "pick"]
    assert not queue.queued()

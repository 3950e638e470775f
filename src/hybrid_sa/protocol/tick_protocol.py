"""The per-tick protocol of the lockstep chain, without ROS (docs/architecture.md "One tick").

Each class is the timing logic of one node; the node subscribes, converts, calls it and publishes.
Stamps are whatever the node passes (rospy.Time there, floats in the unit tests): ordered, hashable,
their differences converted by `seconds`. Wall time comes from an injected clock (time.monotonic)
and blocking waits from an injected threading.Condition, so every timing case is tested without
sleeps. Nothing here assumes which architecture runs: the blend's inputs are names the node gives.
"""

import collections
import math
import threading
import time


def seconds(duration):
    """A difference of two stamps in seconds (rospy.Duration or a number)."""
    return duration.to_sec() if hasattr(duration, "to_sec") else float(duration)


def fresh(tick, stamp, max_age):
    """Free-run: whether the latest message of an input, stamped `stamp`, belongs to `tick`."""
    return abs(seconds(tick - stamp)) <= max_age


def bounded_put(store, key, value, kept):
    """store[key] = value in an OrderedDict that forgets its oldest entries beyond `kept`."""
    store[key] = value
    while len(store) > kept:
        store.popitem(last=False)


# --- blend: one output per pose tick, a zero when an input is late or dead -------------------------


class PendingTick:
    """A pose tick awaiting its inputs: wall times of the tick and of its v_in, whether a dead input is due."""

    __slots__ = ("pose_wall", "user_wall", "grace")

    def __init__(self, pose_wall, user_wall, grace):
        self.pose_wall, self.user_wall, self.grace = pose_wall, user_wall, grace


Zero = collections.namedtuple("Zero", "stamp cause missing")
"""A tick the watchdog answers with zero; cause "paused" (no v_in: the user paused, nothing counts
as dead), "late" (an input missed the tick: now counted dead) or "dead" (already known dead)."""


class BlendWatchdog:
    """Which pose ticks the blend must answer with zero, and when (wall time).

    Lockstep: a tick whose v_in has not come waits `user_timeout` from the pose tick and marks nothing
    dead (a zero caused by wall time must not hit a tick whose inputs are merely late: determinism);
    from its v_in on, the other inputs get `timeout`, or `dead_grace` while one of them is known dead
    (it missed a tick and sent nothing since; the simulator keeps stepping instead of stalling). A
    newer pose tick ends every older pending tick unanswered (the simulator has moved on), a pose tick
    older than the last one (sim time restarted) forgets every tick. Free-run: the user input is not
    required and every tick gets `timeout` from the pose tick. Each tick is answered once: by the
    blend (`answer`) or with a zero (`expire`), whichever comes first.
    """

    def __init__(
        self, inputs, user, lockstep, timeout, dead_grace, user_timeout, clock=time.monotonic, answered_kept=600
    ):
        self.inputs, self.user, self.lockstep = tuple(inputs), user, lockstep
        self.required = self.inputs if lockstep else tuple(t for t in self.inputs if t != user)
        self.timeout, self.dead_grace, self.user_timeout = timeout, dead_grace, user_timeout
        self.clock, self.answered_kept = clock, answered_kept
        self.pending = collections.OrderedDict()  # tick stamp -> PendingTick
        self.answered = collections.OrderedDict()  # tick stamps already answered (the newest answered_kept)
        self.newest = {topic: None for topic in self.inputs}  # newest stamp received per input
        self.dead = set()
        self.last_tick = None

    def missing(self, stamp, topics):
        return [t for t in topics if self.newest[t] is None or self.newest[t] < stamp]

    def on_input(self, topic, stamp):
        """A message of an input; True when that input was dead and is arriving again."""
        if self.newest[topic] is None or stamp > self.newest[topic]:
            self.newest[topic] = stamp
        if topic == self.user and stamp in self.pending and self.pending[stamp].user_wall is None:
            self.pending[stamp].user_wall = self.clock()
        back = topic in self.dead
        self.dead.discard(topic)
        return back

    def on_pose_tick(self, stamp):
        if self.last_tick is not None and stamp < self.last_tick:  # sim time restarted
            self.pending.clear()
            self.answered.clear()
        elif self.lockstep:  # the simulator has left every older tick: no answer is due any more
            for old in [s for s in self.pending if s < stamp]:
                del self.pending[old]
                self._mark_answered(old)
        self.last_tick = stamp
        if stamp not in self.answered:
            now = self.clock()
            grace = bool(self.missing(stamp, sorted(self.dead)))  # v_in is never counted dead
            user_wall = now if self.user not in self.required or not self.missing(stamp, [self.user]) else None
            self.pending[stamp] = PendingTick(now, user_wall, grace)

    def answer(self, stamp):
        """The blend has every input of tick `stamp`: True when the tick is still to be answered (now it is)."""
        if stamp in self.answered:
            return False  # already answered with zero
        self.pending.pop(stamp, None)
        self._mark_answered(stamp)
        return True

    def deadline(self, tick):
        """Wall time at which a pending tick gets its zero."""
        if tick.user_wall is None:
            return tick.pose_wall + self.user_timeout
        return tick.user_wall + (self.dead_grace if tick.grace else self.timeout)

    def wake_in(self):
        """Seconds until the watchdog must look again: the earliest deadline, at most dead_grace away
        (no tick can fall due sooner after it arrives)."""
        due = min((self.deadline(tick) for tick in self.pending.values()), default=math.inf)
        return max(0.0, min(due - self.clock(), self.dead_grace, self.timeout, self.user_timeout))

    def expire(self):
        """[Zero] of the pending ticks whose deadline has passed, now answered; inputs that missed one
        count as dead from now on."""
        now, zeros = self.clock(), []
        for stamp in [s for s, tick in self.pending.items() if self.deadline(tick) <= now]:
            user_missing = self.pending.pop(stamp).user_wall is None
            if stamp in self.answered:
                continue
            missing = tuple(self.missing(stamp, self.required))
            self._mark_answered(stamp)
            if user_missing:
                zeros.append(Zero(stamp, "paused", missing))
                continue
            known = bool(missing) and self.dead.issuperset(missing)
            self.dead.update(missing)
            zeros.append(Zero(stamp, "dead" if known else "late", missing))
        return zeros

    def _mark_answered(self, stamp):
        bounded_put(self.answered, stamp, True, self.answered_kept)


# --- SC: eq. 2.33's w_sc is blend's weight of the previous tick --------------------------------------


class PreviousTickWeights:
    """The blend weights the SC's belief update of tick t uses (eq. 2.33): those blend stamped with the
    previous tick this SC processed.

    With weights expected (lockstep with a blend) they are waited for up to `wait` (wall seconds: blend
    publishes them before the simulator can produce tick t, but on another connection); then the
    latest are used and the tick is reported late. No deadlock: blend's weights for t-1 need only v_sc
    of t-1, already published. On a trial's first tick (none processed, or a reset while waiting) there
    are none (w_sc = 1). Otherwise, and when the clock went back, the latest weights (`weight` checks
    their age). `cond` guards every call (the node's lock) and is released while waiting.
    """

    def __init__(self, wait, cond, stop=lambda: False, kept=120):
        self.wait, self.cond, self.stop, self.kept = wait, cond, stop, kept
        self.recent = collections.OrderedDict()  # stamp -> weights
        self.reset()

    def reset(self):
        """A new trial: no previous tick, no weights."""
        with self.cond:
            self.latest = None  # the latest weights received
            self.last_tick = None  # the last tick processed: whose weights the next tick uses
            self.recent.clear()

    def add(self, stamp, weights):
        with self.cond:
            self.latest = weights
            bounded_put(self.recent, stamp, weights, self.kept)
            self.cond.notify_all()

    def for_tick(self, stamp, expected):
        """(weights or None, the previous tick's stamp when its weights did not come within `wait`, else None)."""
        with self.cond:
            prev = self.last_tick
            if not expected or (prev is not None and not prev < stamp):
                return self.latest, None
            if prev is None:
                return None, None
            arrived = self.cond.wait_for(
                lambda: prev in self.recent or self.last_tick != prev or self.stop(), self.wait
            )
            if self.last_tick != prev:
                return None, None  # reset (or new goals) while waiting: a new trial's first tick
            if arrived:
                return self.recent.get(prev, self.latest), None
            return self.latest, prev

    def ticked(self, stamp):
        """Tick `stamp` is processed: the next tick uses its weights."""
        with self.cond:
            self.last_tick = stamp


def feedback_weight(stamp, weights_stamp, w_sc, max_age):
    """(w_sc for the belief update of tick `stamp`, whether the weight was rejected): 1 for weights not
    stamped before the tick, older than max_age [s], or with a w_sc outside [0, 1] (rejected)."""
    if not weights_stamp < stamp:
        return 1.0, False
    if not 0.0 <= w_sc <= 1.0:  # also false for NaN
        return 1.0, True
    if seconds(stamp - weights_stamp) > max_age:
        return 1.0, False
    return w_sc, False


# --- simulator: the tick waits for its command, requests are served between ticks ------------------


class LockstepGate:
    """The simulator's wait for the command of the tick it published.

    Lockstep: only the command stamped with the awaited tick is taken, once (others are counted in
    wrong_stamps); the wait ends with it, after `timeout` wall seconds without it (zero command), or
    when a reset served meanwhile `abandon`s the tick (its command would act on the world before the
    reset). Free-run: nothing is awaited and the latest command is kept. `cond` guards every call.
    """

    def __init__(self, lockstep, timeout, cond, clock=time.monotonic, stop=lambda: False):
        self.lockstep, self.timeout, self.cond, self.clock, self.stop = lockstep, timeout, cond, clock, stop
        self.awaiting = None  # lockstep: the stamp whose command the loop waits for
        self.command = None  # lockstep: that command; free-run: the latest command
        self.abandoned = False  # a reset came while the loop waited for the awaited tick's command
        self.wrong_stamps = 0

    def open(self, stamp):
        """Tick `stamp` is about to be published: from now on its command is awaited."""
        with self.cond:
            self.awaiting = stamp if self.lockstep else None
            if self.lockstep:
                self.command = None

    def offer(self, stamp, command):
        """A command arrived: True when taken."""
        with self.cond:
            if not self.lockstep:
                self.command = command
            elif self.awaiting is not None and stamp == self.awaiting and self.command is None:
                self.command = command
                self.cond.notify_all()
            else:
                self.wrong_stamps += 1
                return False
            return True

    def wait(self, servable, serve):
        """(command or None, timed out): the awaited command; servable() says whether a request to be
        served during the wait is queued, serve() serves it (without the lock). (None, False) when a
        reset abandoned the tick."""
        deadline = self.clock() + self.timeout
        self.abandoned = False
        while not self.abandoned:
            with self.cond:
                woken = self.cond.wait_for(
                    lambda: self.command is not None or self.stop() or servable(), deadline - self.clock()
                )
                if self.command is not None or self.stop() or not woken:
                    command, self.awaiting = self.command, None
                    return command, not woken
            serve()
        return None, False

    def abandon(self):
        """A reset: the awaited tick (returned; None between ticks) gets no physics step."""
        with self.cond:
            stamp = self.awaiting
            if stamp is not None:
                self.awaiting, self.command, self.abandoned = None, None, True
            return stamp


class Verdicts:
    """The trial supervisor's verdicts on the ticks (True: the tick ends the trial), awaited per tick."""

    def __init__(self, timeout, cond, stop=lambda: False):
        self.timeout, self.cond, self.stop = timeout, cond, stop
        self.verdicts = {}

    def add(self, stamp, ended):
        with self.cond:
            self.verdicts[stamp] = ended
            self.cond.notify_all()

    def ended(self, stamp):
        """(whether tick `stamp` ends the trial, whether its verdict came within timeout; without it the
        trial goes on). Forgets verdicts on older ticks (those of an abandoned wait)."""
        with self.cond:
            arrived = self.cond.wait_for(lambda: stamp in self.verdicts or self.stop(), self.timeout)
            ended = self.verdicts.pop(stamp, False)
            for old in [s for s in self.verdicts if s < stamp]:
                del self.verdicts[old]
            return ended, arrived


class Request:
    """A request for the simulator's loop (kind, argument); `result` once `done` is set."""

    __slots__ = ("kind", "argument", "done", "result")

    def __init__(self, kind, argument, done):
        self.kind, self.argument, self.done, self.result = kind, argument, done, None


class RequestQueue:
    """Requests from service and subscriber threads, served by the simulator's loop in arrival order:
    all between ticks, only some kinds (reset, render) while a tick waits for its command."""

    def __init__(self, cond):
        self.cond = cond
        self.requests = []

    def put(self, kind, argument):
        request = Request(kind, argument, threading.Event())
        with self.cond:
            self.requests.append(request)
            self.cond.notify_all()
        return request

    def queued(self, kinds=None):
        """Whether a request (of one of kinds, when given) is queued."""
        with self.cond:
            return any(kinds is None or r.kind in kinds for r in self.requests)

    def take(self, kinds=None):
        """The queued requests (of kinds, when given), removed from the queue, oldest first."""
        with self.cond:
            taken = [r for r in self.requests if kinds is None or r.kind in kinds]
            self.requests = [r for r in self.requests if kinds is not None and r.kind not in kinds]
            return taken

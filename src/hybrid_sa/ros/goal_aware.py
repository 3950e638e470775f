"""The CA node's goal-aware mode (arch:=hybrid_goal; hybrid_sa.control.goal_aware, eq. G.1-G.6): sc/belief in, a re-chosen
candidate out. The CA node calls `on_costmap` when it swaps its costmap and `choose` once per tick.

Which belief (determinism, docs/architecture.md): the SC publishes its belief of tick t after v_sc(t), in parallel
with the CA's own tick t, so tick t uses the belief stamped with the previous tick this node processed; in
lockstep it waits for it up to `belief_wait` wall seconds (the SC published it before the simulator could make
tick t, but on another connection), then takes the latest (logged: no longer reproducible). Free-run: the latest
stamped before the tick and not older than `belief_max_age`. No belief: the thesis's choice (w = 0, eq. G.2).
"""

import collections
import threading

import rospy

from hybrid_sa.control.goal_aware import GoalAwareAvoidance
from hybrid_sa.protocol.status import CAStatus as CA
from hybrid_sa.protocol.status import Status
from hybrid_sa.ros.log import warn_status

BELIEFS_KEPT = 120  # 2 s at 60 Hz


class GoalAwareMode:
    """Belief by tick (on_belief: the node's sc/belief subscription) and the eq. G.1 fields of the current
    costmap; `stop` ends a wait for a belief; `status` the CA's (CAStatus)."""

    def __init__(self, params, sampler, lockstep, stop=lambda: False, status=None):
        self.sampler = sampler
        self.status = Status(CA) if status is None else status
        self.wait = params.belief_wait
        self.max_age = rospy.Duration.from_sec(params.belief_max_age)
        self.lockstep, self.stop = lockstep, stop
        self.cond = threading.Condition()
        self.beliefs = collections.OrderedDict()  # stamp -> {id: p}
        self.last_tick = None
        self.avoidance = None  # GoalAwareAvoidance of the costmap in use

    def on_belief(self, msg):
        if len(msg.ids) != len(msg.probabilities):
            warn_status(
                self.status,
                CA.REFUSED_BELIEF,
                "ca_bad_belief",
                "CA: ignoring sc/belief (%d ids, %d probabilities)",
                len(msg.ids),
                len(msg.probabilities),
            )
            return
        with self.cond:
            self.beliefs[msg.header.stamp] = dict(zip(msg.ids, msg.probabilities))
            while len(self.beliefs) > BELIEFS_KEPT:
                self.beliefs.popitem(last=False)
            self.cond.notify_all()

    def on_costmap(self, costmap, goals):
        """The fields of a new costmap and its goals ({id: (xy, size)}), before the node swaps it in."""
        ids = sorted(goals or {})
        self.avoidance = GoalAwareAvoidance(costmap, ids, [goals[g][0] for g in ids], self.sampler) if ids else None

    def reset(self):
        with self.cond:
            self.beliefs.clear()
            self.last_tick = None

    def belief(self, stamp):
        """{id: p} for the tick at stamp (module docstring), or None."""
        with self.cond:
            prev, self.last_tick = self.last_tick, stamp
            if self.lockstep and prev is not None and prev < stamp:
                if self.cond.wait_for(lambda: prev in self.beliefs or self.stop(), self.wait):
                    return self.beliefs.get(prev)
                warn_status(
                    self.status,
                    CA.BELIEF_LATE,
                    "ca_belief_late",
                    "CA: no sc/belief for tick %.4f within "
                    "%.2f s; using the latest (this trial is no longer reproducible)",
                    prev.to_sec(),
                    self.wait,
                    how="note",
                )
            earlier = [s for s in self.beliefs if s < stamp and (self.lockstep or stamp - s <= self.max_age)]
            return self.beliefs[max(earlier)] if earlier else None

    def choose(self, costmap, evaluation, stamp, space=None):
        """Eq. G.5 over this tick's Evaluation (the thesis's when the fields are not of this planar costmap);
        space: the volumetric CA's candidates (hybrid_sa.control.goal_aware.CandidateSpace), else the planar ones."""
        avoidance = self.avoidance
        belief = self.belief(stamp)
        if avoidance is None or avoidance.costmap is not costmap:
            return evaluation
        return avoidance.choose(evaluation, belief, space)

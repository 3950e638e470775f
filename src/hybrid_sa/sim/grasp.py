"""Autonomous grasp of a goal cube (the pick of thesis 2.1): above the target, descend, close, lift.

The cube is held by friction alone: the fingers squeeze it and it rises in the physics (no constraint).
"""

import numpy as np

GRIPPER_LINK_PREFIX = "gripper"


def approach_velocity(x, waypoint, speed, gain):
    """Proportional velocity towards a waypoint, capped at speed."""
    v = gain * (np.asarray(waypoint) - x)
    norm = np.linalg.norm(v)
    return v * (speed / norm) if norm > speed else v


class Pick:
    """One grasp as phases over control ticks; velocity(...) gives each tick's gripper command."""

    PHASES = ("above", "descend", "close", "lift", "done")

    def __init__(self, goal_id, target, cube_position, params):
        self.goal_id = goal_id
        self.params = params
        self.cube_start = np.asarray(cube_position, dtype=float)
        grasp = self.cube_start.copy()  # grasp centre at the cube's centre
        above = np.array([grasp[0], grasp[1], max(float(target[2]), grasp[2])])
        self.waypoints = {"above": above, "descend": grasp, "lift": grasp + np.array([0.0, 0.0, params.lift])}
        self.phase = "above"
        self.phase_time = 0.0
        self.success = None
        self.message = ""
        self.reported = False

    def velocity(self, x, dt, fingers_settled):
        """Gripper velocity for this tick; advances the phase. Returns (v, close_fingers)."""
        self.phase_time += dt
        if self.phase == "close":
            if self.phase_time >= self.params.close_time or (fingers_settled and self.phase_time > 0.1):
                self._next()
            return np.zeros(3), True
        if self.phase == "done":
            return np.zeros(3), self.success
        waypoint = self.waypoints[self.phase]
        if np.linalg.norm(waypoint - x) < self.params.tolerance:
            self._next()
            return np.zeros(3), self.phase in ("close", "lift")
        if self.phase_time > self.params.phase_timeout:
            self.finish(
                False,
                "phase %s timed out %.1f s away from %s"
                % (self.phase, self.phase_time, np.array2string(waypoint, precision=3)),
            )
            return np.zeros(3), False
        v = approach_velocity(x, waypoint, self.params.speed, self.params.gain)
        return v, self.phase == "lift"

    def check_lift(self, cube_position):
        """After the lift: success when the cube rose with the gripper (at least lift − 2 cm)."""
        rise = float(cube_position[2] - self.cube_start[2])
        if rise >= self.params.lift - 0.02:
            self.finish(True, "cube %s lifted %.3f m" % (self.goal_id, rise))
        else:
            self.finish(False, "cube %s rose only %.3f m: not held" % (self.goal_id, rise))

    def finish(self, success, message):
        self.success, self.message, self.phase = success, message, "done"

    def _next(self):
        self.phase = self.PHASES[self.PHASES.index(self.phase) + 1]
        self.phase_time = 0.0

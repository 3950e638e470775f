"""Simulated users of thesis 3.2 (eq. 3.1-3.6) and the three schedules of chapter 3.

The user aims from the gripper at the chosen goal in the table plane, rotates that direction by a
fixed error e = i*epsilon and commands the base speed along it; there is no z component (the users
of chapter 3 cannot command elevation). A positive error index turns the command counter-clockwise
seen from above (towards +y, the robot's left).

Schedules (when the user re-aims, thesis 3.4-3.5):
- sim_once: aims once at the first tick and holds that command (sim1; the thesis re-published it at
  10 Hz, unchanged, so publishing it every tick is the same command sequence),
- sim_tick: re-aims every tick (sim2: 60 Hz, 1200 commands in 20 s),
- sim_periodic: re-aims every `period` seconds of sim time and holds in between (sim3, sim4: 2 s).

A user who changes their mind (issue 18, beyond the thesis): with a `switch_goal` the user aims at
the first goal until the gripper has covered half the way to it (its planar distance to that goal is
at most half the distance at the first tick), then re-aims at once at the other goal and keeps to it
under the same schedule. Halfway by distance, not by time, so it lies at the same place whatever the
architecture's speed.

z control (issue 19; the users of 3.6.2 control elevation, z_control): the user aims at the goal's grasp
target in 3D, the planar heading as eq. 3.1-3.4 (error i*epsilon in the plane) and the elevation
theta = atan2(z_target - z_grip, planar distance) towards the target:
v_in = v_o (cos theta cos phi_c, cos theta sin phi_c, sin theta)                              (3.6Z)
"""

import numpy as np

MODES = ("sim_once", "sim_tick", "sim_periodic")


def goal_direction(p_grip, p_goal):
    """Eq. 3.1: planar angle of the vector from gripper to goal, atan2(y_goal - y_grip, x_goal - x_grip)."""
    d = np.asarray(p_goal, dtype=float)[..., :2] - np.asarray(p_grip, dtype=float)[..., :2]
    return np.arctan2(d[..., 1], d[..., 0])


def command_angle(phi_goal, error_index, epsilon=np.radians(7.0)):
    """Eq. 3.2 with eq. 3.4: phi_c = phi_goal + i*epsilon."""
    return np.asarray(phi_goal, dtype=float) + np.asarray(error_index, dtype=float) * epsilon


def max_error(p_grip, p_goal1, p_goal2):
    """Eq. 3.3's bound |phi_goal1 - phi_goal2| / 2 (angle difference wrapped to [0, pi])."""
    diff = goal_direction(p_grip, p_goal1) - goal_direction(p_grip, p_goal2)
    return np.abs(np.angle(np.exp(1j * diff))) / 2.0


def simulated_command(p_grip, p_goal, error_index, epsilon=np.radians(7.0), speed=0.1):
    """Eq. 3.1-3.6: v_in = (v_o cos phi_c, v_o sin phi_c, 0); zero where gripper and goal coincide in xy."""
    p_grip = np.asarray(p_grip, dtype=float)
    p_goal = np.asarray(p_goal, dtype=float)
    phi_c = command_angle(goal_direction(p_grip, p_goal), error_index, epsilon)
    planar = np.linalg.norm(p_goal[..., :2] - p_grip[..., :2], axis=-1)
    v_o = np.where(planar > 1e-9, speed, 0.0)  # direction undefined on top of the goal
    return np.stack([v_o * np.cos(phi_c), v_o * np.sin(phi_c), np.zeros_like(phi_c)], axis=-1)


def simulated_command_3d(p_grip, p_target, error_index, epsilon=np.radians(7.0), speed=0.1):
    """Eq. 3.6Z (module docstring): zero where gripper and target coincide."""
    p_grip = np.asarray(p_grip, dtype=float)
    p_target = np.asarray(p_target, dtype=float)
    phi_c = command_angle(goal_direction(p_grip, p_target), error_index, epsilon)
    d = p_target - p_grip
    theta = np.arctan2(d[..., 2], np.linalg.norm(d[..., :2], axis=-1))
    v_o = np.where(np.linalg.norm(d, axis=-1) > 1e-9, speed, 0.0)
    return np.stack(
        [v_o * np.cos(theta) * np.cos(phi_c), v_o * np.cos(theta) * np.sin(phi_c), v_o * np.sin(theta)], axis=-1
    )


class SimulatedUser:
    """One simulated user: the command for each tick under its schedule (ROS-free, sim time in s)."""

    def __init__(
        self,
        p_goal,
        error_index,
        mode,
        epsilon=np.radians(7.0),
        speed=0.1,
        period=2.0,
        switch_goal=None,
        z_control=False,
    ):
        if mode not in MODES:
            raise ValueError("simulated input mode %r: expected one of %s" % (mode, MODES))
        if mode == "sim_periodic" and not period > 0.0:
            raise ValueError("sim_periodic needs a period > 0 s, got %r" % (period,))
        self.first_goal = np.asarray(p_goal, dtype=float)
        self.switch_goal = None if switch_goal is None else np.asarray(switch_goal, dtype=float)
        self.error_index = int(error_index)
        self.mode = mode
        self.epsilon = float(epsilon)
        self.speed = float(speed)
        self.period = float(period)
        self.aim = simulated_command_3d if z_control else simulated_command  # p_goal: the target with z_control
        self.reset()

    def reset(self):
        """Forget the held command: the next tick aims afresh (a new trial)."""
        self.command = None
        self.aimed_at = None
        self.aims = 0  # aims since the last reset
        self.p_goal = self.first_goal
        self.halfway = None  # planar distance to the first goal at which the user switches

    def due(self, t):
        """Whether the user re-aims at sim time t under its schedule."""
        if self.command is None:
            return True
        if self.mode == "sim_tick":
            return True
        if self.mode == "sim_periodic":
            return t - self.aimed_at >= self.period - 1e-6  # stamps are integer nanoseconds
        return False

    def switch_due(self, p_grip):
        """Whether the user switches to switch_goal at this tick (halfway to the first goal, once)."""
        if self.switch_goal is None or self.p_goal is self.switch_goal:
            return False
        distance = np.hypot(*(self.first_goal[:2] - np.asarray(p_grip, dtype=float)[:2]))
        if self.halfway is None:
            self.halfway = distance / 2.0
        return distance <= self.halfway

    def step(self, t, p_grip):
        """The command v_in (3,) for the tick at sim time t with the gripper at p_grip."""
        if self.aimed_at is not None and t < self.aimed_at:
            self.reset()  # time went backwards: the simulation was reset
        switching = self.switch_due(p_grip)
        if switching:
            self.p_goal = self.switch_goal
        if switching or self.due(t):
            self.command = self.aim(p_grip, self.p_goal, self.error_index, self.epsilon, self.speed)
            self.aimed_at = t
            self.aims += 1
        return self.command.copy()

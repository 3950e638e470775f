"""A simulated human operator for the MYO studies of thesis 3.6 (ROS-free).

It drives the real MYO pipeline (hybrid_sa.inputs.myo_control.MyoController, thesis 3.3) as a person would: it
puts out the armband's orientation (an IMU stream, q_in of eq. 3.7) and gesture names, not
velocities. What the person does, and the profile parameter that says how much
(config/operators/<profile>.yaml; each value's unit and range in param_schema.OPERATOR_PROFILE):

- Sees the scene: the gripper and the goal cube, and the obstacles as bodies on the table (a person
  looks at the workspace), never the costmap. It sees the gripper `reaction_delay_s` late and
  predicts where it will be once its arm acts, from what it saw moving (`prediction`: 0 none, 1 a
  perfect internal model); it misjudges the gripper's position relative to the goal by a fixed offset per trial
  (`perception_error_m`, std per axis: the depth misjudgement the thesis reports, 3.6.1-3.6.2).
- Aims with an angular error: the direction it wants is rotated by an angle drawn every
  `aim_period_s` (std `aim_error_deg`; in 3D also tilted in elevation).
- Moves its arm like a limb: the arm angle per command axis follows
  clip(gain_deg_per_m * error, ±max_deflection_deg) through a second-order response
  (`arm_frequency_hz`, `arm_damping` < 1 overshoots, then corrects) with a speed limit
  (`max_arm_speed_deg_s`), plus a physiological tremor (`tremor_deg` at `tremor_hz`, random phase
  per angle). Near the goal the error per axis falls below what tilts the arm past the MYO's
  threshold, so that axis stops: the bang-bang MYO command then overshoots by the delay and the person
  corrects, as a person does.
- Within `fine_radius_m` of the goal it moves and waits: it stops, looks, tilts each axis fully for
  as long as it reckons that axis needs at the MYO's speed, and looks again (the intermittent
  control of teleoperation with delay; continuous steering there would circle the goal, as the
  MYO's command is all or nothing per axis).
- Goes around obstacles it sees: while the straight line to the goal crosses an obstacle's
  footprint grown by `clearance_m`, it aims at the corner of that footprint that makes the
  shorter way (re-decided at every step, so it turns for the goal once past); inside that grown
  footprint (the assistance pulled it in, or it misjudged) it pulls out by the nearest side first,
  the "fight against the assistance" of 3.6.1.
- Gestures (edge-triggered as the drivers report poses): a double tap at the start when the MYO
  control waits for one (start_double_tap); a fist when it believes the gripper is within
  `satisfied_radius_m` of the goal and it has stayed there for `dwell_s` (the user's decision of
  3.6.1), or when it gives up after `give_up_s`. Each gesture is followed by REST 0.2 s later.

The axis map (config/myo_control.yaml) is what the person learned when familiarising with the controller:
the model tilts the angle that drives the axis it wants. Angles are about the armband's neutral
pose, q_in = q(roll, pitch, yaw) · q_neutral, so eq. 3.7 recovers them.
Decision: the scene is the world YAML's ground truth (what a person at the table sees), not the
AprilTag detector's estimate. What that implies: the operator knows every obstacle's true footprint
(footprints(): the world's bodies, a cylinder or prism as its bounding square) and keeps `clearance_m`
from it without error; only its view of the gripper is imperfect (`perception_error_m`,
`reaction_delay_s`, `prediction`). Without assistance it therefore meets an obstacle only when that
misjudgement or an overshoot exceeds its clearance, so a study finding that No Assist does not collide
(and hence "SC Only is the only one that collides", 3.6.1) is partly built into this operator, not
measured; a person misjudges obstacles too. A noisy footprint estimate would change every published
study trial (the random draws' order included), so it is stated here instead of modelled.
"""

import os

import numpy as np

from hybrid_sa.inputs.myo_control import parse_axis_map, quaternion_from_euler, quaternion_multiply
from hybrid_sa.protocol.param_schema import validate_profile
from hybrid_sa.protocol.params import config_path, load_yaml

GESTURE_HOLD = 0.2  # [s] a gesture pose is held this long, then REST
SUBSTEP = 0.005  # [s] integration step of the arm dynamics
ESCAPE = 0.01  # [m] how far beyond an obstacle's grown footprint it heads when inside it


def profile_path(name):
    """config/operators/<name>.yaml, or name itself when it is a path to a .yaml."""
    return name if name.endswith((".yaml", ".yml")) else config_path("operators", name + ".yaml")


def available_profiles():
    return sorted(f[:-5] for f in os.listdir(config_path("operators")) if f.endswith(".yaml"))


def load_profile(name):
    """An operator profile, checked (ParameterError naming the key; ValueError for a missing file)."""
    path = profile_path(name)
    if not os.path.isfile(path):
        raise ValueError(
            "operator profile %s: no file %s (profiles: %s)" % (name, path, ", ".join(available_profiles()))
        )
    return validate_profile(load_yaml(path), "operator profile %s" % name)


def footprints(world, clearance):
    """Axis-aligned (lo_xy, hi_xy) of each obstacle of a world seen from above, grown by clearance
    (a cylinder or prism by its bounding square)."""
    out = []
    for o in world.get("obstacles") or []:
        half = np.asarray(o["size"][:2], dtype=float) / 2.0 if o["shape"] == "box" else np.full(2, o["radius"])
        c = np.asarray(o["position"][:2], dtype=float)
        out.append((c - half - clearance, c + half + clearance))
    return out


def segment_hits_box(a, b, lo, hi):
    """Whether the planar segment a->b passes through the open box (lo, hi) (slab method)."""
    d = b - a
    t0, t1 = 0.0, 1.0
    for k in range(2):
        if abs(d[k]) < 1e-12:
            if not lo[k] < a[k] < hi[k]:
                return False
            continue
        ta, tb = sorted(((lo[k] - a[k]) / d[k], (hi[k] - a[k]) / d[k]))
        t0, t1 = max(t0, ta), min(t1, tb)
        if t0 >= t1 - 1e-9:
            return False
    return True


def via_point(p, goal, boxes):
    """Where a person heads from p to reach goal around the boxes: out of a box by its nearest side when
    p is inside one (closer to the obstacle than it wants: it pulls away, also against the assistance);
    the goal when the straight line is free; else the corner (of a box in the way) with a free first
    leg and the shortest way."""
    p, goal = np.asarray(p[:2], float), np.asarray(goal[:2], float)
    for lo, hi in boxes:
        if np.all(p > lo) and np.all(p < hi):  # too close (pulled in, or it misjudged): out by the nearest side
            gaps = np.array([p - lo, hi - p])  # [low/high side, axis]
            side, axis = np.unravel_index(np.argmin(gaps), gaps.shape)
            out = p.copy()
            out[axis] = lo[axis] - ESCAPE if side == 0 else hi[axis] + ESCAPE
            return out
    if not any(segment_hits_box(p, goal, lo, hi) for lo, hi in boxes):
        return goal
    best, best_len = goal, np.inf
    margin = 1e-3  # corners just outside, so their own box does not block the leg to them
    for lo, hi in boxes:
        if not segment_hits_box(p, goal, lo, hi):
            continue
        for cx in (lo[0] - margin, hi[0] + margin):
            for cy in (lo[1] - margin, hi[1] + margin):
                c = np.array([cx, cy])
                if any(segment_hits_box(p, c, lo_, hi_) for lo_, hi_ in boxes):
                    continue
                length = np.linalg.norm(c - p) + np.linalg.norm(goal - c)
                if length < best_len:
                    best, best_len = c, length
    return best


class SimulatedOperator:
    """One operator in one trial: observe(t, gripper) when it sees the scene, step(t) for the IMU.

    target: the goal's pick target (3-vector, base_link); obstacles: footprints() boxes (already
    grown by the profile's clearance when built with from_world); axis_map and myo_speed (v_o): config/myo_control.yaml's,
    what the person learned; planar: the person commands no z (3.6.1); seed: the random draws (aim,
    perception, tremor).
    """

    def __init__(
        self,
        profile,
        target,
        boxes=(),
        axis_map=("roll", "pitch", "yaw"),
        planar=False,
        seed=0,
        start_double_tap=False,
        neutral_rpy_deg=(0.0, 0.0, 0.0),
        myo_speed=0.15,
        myo_threshold_deg=15.0,
    ):
        self.p = validate_profile(dict(profile))
        self.target = np.asarray(target, dtype=float)
        self.boxes = list(boxes)
        self.axes = parse_axis_map(axis_map)
        self.planar = planar
        self.myo_speed = float(myo_speed)  # v_o and gamma_t of eq. 3.10, as the person learned them
        self.myo_threshold = np.radians(myo_threshold_deg)
        # lag of the second-order arm behind a ramp of its input: 2 zeta / omega
        self.arm_lag = self.p["arm_damping"] / (np.pi * self.p["arm_frequency_hz"])
        self.rng = np.random.default_rng(seed)
        self.q_neutral = quaternion_from_euler(*np.radians(neutral_rpy_deg))
        dims = 2 if planar else 3
        self.misjudged = np.zeros(3)
        self.misjudged[:dims] = self.rng.normal(0.0, self.p["perception_error_m"], dims)
        self.tremor_phase = self.rng.uniform(0.0, 2.0 * np.pi, 3)
        self.angle = np.zeros(3)  # arm deflection per command axis x, y, z [rad]
        self.rate = np.zeros(3)  # its rate [rad/s]
        self.pulse_extra = self._pulse_extra(self.myo_threshold)
        self.seen = []  # (t, gripper position) as observed
        self.t = None  # time of the last step
        self.t0 = None  # first observation: the trial runs
        self.aim, self.aim_until = np.zeros(2), -np.inf
        self.still_since = None
        self.pulse, self.wait_until = None, None  # move-and-wait near the goal
        self.gestures = [(None, "DOUBLE_TAP")] if start_double_tap else []  # (time or None: at reaction, name)
        self.done = False  # fisted: it waits, arm at rest

    @classmethod
    def from_world(cls, profile, world, goal_id, pick_offset, **kw):
        from hybrid_sa.protocol.trial import world_goal
        from hybrid_sa.protocol.world import goal_target

        profile = validate_profile(dict(profile))
        return cls(
            profile,
            goal_target(world_goal(world, goal_id), pick_offset),
            footprints(world, profile["clearance_m"]),
            **kw,
        )

    # --- what it sees ----------------------------------------------------------------------------
    def observe(self, t, gripper):
        """The gripper at position `gripper` at time t (the operator looks at it; it uses it later)."""
        g = np.asarray(gripper, dtype=float)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            return
        if self.t0 is None:
            self.t0 = t
        self.seen.append((float(t), g))
        horizon = t - self.p["reaction_delay_s"] - 1.0
        while len(self.seen) > 2 and self.seen[1][0] < horizon:
            self.seen.pop(0)

    def perceived_gripper(self, t):
        """Where it believes the gripper is at t: seen reaction_delay_s ago, extrapolated by `prediction`
        of the motion it saw over that delay and its arm's lag (a person knows a tilt takes effect
        late), offset by its misjudgement; None before it saw any."""
        delay = self.p["reaction_delay_s"]
        past = [(ts, g) for ts, g in self.seen if ts <= t - delay + 1e-9]
        if not past:
            return None
        ts, g = past[-1]
        earlier = [(tb, gb) for tb, gb in past if tb <= ts - 0.1 + 1e-9]
        velocity = (g - earlier[-1][1]) / (ts - earlier[-1][0]) if earlier else np.zeros(3)
        return g + self.p["prediction"] * velocity * (t - ts + self.arm_lag) + self.misjudged

    # --- what it does ----------------------------------------------------------------------------
    def _aim_error(self, t):
        if t >= self.aim_until:
            self.aim = np.radians(self.rng.normal(0.0, self.p["aim_error_deg"], 2))
            self.aim_until = t + self.p["aim_period_s"]
        return self.aim

    def _aimed_error(self, t, p):
        """What it wants to close from its perceived gripper p: towards the goal or a corner around an
        obstacle, rotated by its aiming error (azimuth; in 3D tilted in elevation too)."""
        head = via_point(p, self.target, self.boxes)
        error = np.append(head - p[:2], 0.0 if self.planar else self.target[2] - p[2])
        yaw_err, tilt_err = self._aim_error(t)
        c, s = np.cos(yaw_err), np.sin(yaw_err)
        error[:2] = (c * error[0] - s * error[1], s * error[0] + c * error[1])
        if not self.planar:
            error[2] += np.tan(tilt_err) * np.linalg.norm(error[:2])
        return error

    def wanted_deflection(self, t):
        """Arm deflection [rad] per axis x, y, z it wants at t (zero before it reacts or once done).

        Far from the goal it steers continuously: clip(gain * error, ±max_deflection), scaled up to the
        full tilt when no axis would pass the MYO's threshold. Within
        fine_radius_m it moves and waits (the intermittent control of teleoperation with delay): it
        stops, waits to see where the gripper is, then tilts each axis fully for as long as it thinks
        that axis needs at the MYO's speed, and waits again (reaction delay and arm settling)."""
        p = self.perceived_gripper(t)
        if p is None or self.done:
            return np.zeros(3)
        limit = np.radians(self.p["max_deflection_deg"])
        d = self.target - p
        near = np.linalg.norm(d[:2] if self.planar else d) <= self.p["fine_radius_m"]
        if not near:
            self.pulse, self.wait_until = None, None
            tilt = np.clip(np.radians(self.p["gain_deg_per_m"]) * self._aimed_error(t, p), -limit, limit)
            top = np.abs(tilt).max()
            # Away from the goal it always means to move: a tilt that would not pass the threshold it has
            # learned (a short way to a corner, out of a clearance) it makes full on its main axis.
            return tilt * (limit / top) if 0.0 < top < self.myo_threshold else tilt
        settle = self.p["reaction_delay_s"] + 1.0 / self.p["arm_frequency_hz"]
        if self.wait_until is None:  # just arrived near: stop and look
            self.wait_until = t + settle
        if self.pulse is None and t >= self.wait_until:
            error = self._aimed_error(t, p)
            axis_ok = self.p["satisfied_radius_m"] / np.sqrt(2.0 if self.planar else 3.0)  # all axes: inside
            hold = np.maximum(np.abs(error) / self.myo_speed + self.pulse_extra, self.pulse_min)
            needed = np.where(np.abs(error) > axis_ok, hold, 0.0)
            self.pulse = (t, np.sign(error) * limit, needed)
            self.wait_until = t + needed.max() + settle
        if self.pulse is not None:
            start, tilt, needed = self.pulse
            if t >= self.wait_until:
                self.pulse = None
            return np.where(t < start + needed, tilt, 0.0)
        return np.zeros(3)

    def _pulse_extra(self, threshold):
        """How much longer than |error| / v_o it holds a full tilt so the gripper moves |error|: the arm
        crosses the MYO's threshold late on the way out and early on the way back (what practice
        teaches; found by running its own arm)."""
        full = np.full(3, np.radians(self.p["max_deflection_deg"]))
        rise = fall = 0.0
        while self.angle[0] < threshold and rise < 5.0:
            self._arm(full, SUBSTEP)
            rise += SUBSTEP
        self._arm(full, 1.0)
        while self.angle[0] >= threshold and fall < 5.0:
            self._arm(np.zeros(3), SUBSTEP)
            fall += SUBSTEP
        self.angle, self.rate = np.zeros(3), np.zeros(3)
        self.pulse_min = rise + 2 * SUBSTEP  # a shorter tilt never reaches the threshold: no motion
        return rise - fall

    def _arm(self, wanted, dt):
        """Second-order arm response to the wanted deflection, with a speed limit (explicit substeps)."""
        w = 2.0 * np.pi * self.p["arm_frequency_hz"]
        vmax = np.radians(self.p["max_arm_speed_deg_s"])
        for h in np.full(int(np.ceil(dt / SUBSTEP - 1e-9)), dt / max(1, int(np.ceil(dt / SUBSTEP - 1e-9)))):
            acc = w * w * (wanted - self.angle) - 2.0 * self.p["arm_damping"] * w * self.rate
            self.rate = np.clip(self.rate + acc * h, -vmax, vmax)
            self.angle = self.angle + self.rate * h

    def _decide(self, t):
        """Gestures due at t: the start double tap, the fist when satisfied or giving up, REST after each."""
        if self.t0 is None:
            return
        for k, (when, name) in enumerate(self.gestures):
            if when is None:
                self.gestures[k] = (self.t0 + self.p["reaction_delay_s"], name)
        if self.done:
            return
        p = self.perceived_gripper(t)
        if p is None:
            return
        d = self.target - p
        inside = np.linalg.norm(d[:2] if self.planar else d) <= self.p["satisfied_radius_m"]
        self.still_since = (t if self.still_since is None else self.still_since) if inside else None
        satisfied = inside and t - self.still_since >= self.p["dwell_s"]
        if satisfied or t - self.t0 >= self.p["give_up_s"]:
            self.done = True
            self.gestures.append((t, "FIST"))

    def step(self, t):
        """Advance to time t; returns (q_in (x, y, z, w), gesture name or None) for the IMU at t."""
        dt = 0.0 if self.t is None else max(0.0, t - self.t)
        self.t = t
        wanted = self.wanted_deflection(t)
        if dt > 0.0:
            self._arm(wanted, dt)
        self._decide(t)
        gesture = None
        if self.gestures and self.gestures[0][0] is not None and self.gestures[0][0] <= t + 1e-9:
            when, gesture = self.gestures.pop(0)
            if gesture != "REST":
                self.gestures.insert(0, (when + GESTURE_HOLD, "REST"))
        tremor = np.radians(self.p["tremor_deg"]) * np.sin(2.0 * np.pi * self.p["tremor_hz"] * t + self.tremor_phase)
        return self.orientation(self.angle + tremor), gesture

    def orientation(self, deflection):
        """q_in for a deflection per command axis: each axis's angle (axis map, with its sign) tilted."""
        rpy = np.zeros(3)
        for axis, (index, sign) in enumerate(self.axes):
            if index >= 0:
                rpy[index] = sign * deflection[axis]
        return quaternion_multiply(quaternion_from_euler(*rpy), self.q_neutral)

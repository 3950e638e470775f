"""One typed schema per node: every parameter's type, unit, allowed range and meaning
(docs/architecture.md "Rules every node keeps"). config/<name>.yaml stays the documented default of
each value (its comments say why); this module says what a value may be. `validate(name, params)`
lists every problem (an unknown key, a wrong type, a value out of range) as "key: value ...;
allowed: ...", and the nodes exit non-zero at start when there is one (hybrid_sa.ros.params.node_params).

Decisions: an int is accepted where a float is expected (roslaunch types "1" as int), a bool never is
a number; a range is what keeps the system safe and meaningful, not what the thesis used, so values
a researcher might try (a slower tick, a larger map) stay allowed.
"""
import abc
import math
import numbers


class ParameterError(ValueError):
    """A node's parameters break its schema; the message names every key, value and allowed range."""


class Spec(abc.ABC):
    """One parameter: a type check and a range, with its unit and meaning for the message."""

    def __init__(self, meaning="", unit=""):
        self.meaning, self.unit = meaning, unit

    def problems(self, key, value):
        """[(key, value, allowed)] for what is wrong with value (empty when it is fine)."""
        return [] if self.accepts(value) else [(key, value, self.allowed())]

    @abc.abstractmethod
    def accepts(self, value):
        """Whether value fits."""

    @abc.abstractmethod
    def allowed(self):
        """What fits, in words for the message."""

    def _unit(self):
        return " " + self.unit if self.unit else ""


class Real(Spec):
    """A finite number in [lo, hi] (open ends with lo_open / hi_open; None: unbounded)."""

    def __init__(self, lo=None, hi=None, unit="", meaning="", lo_open=False, hi_open=False, integer=False):
        super().__init__(meaning, unit)
        self.lo, self.hi, self.lo_open, self.hi_open, self.integer = lo, hi, lo_open, hi_open, integer

    def accepts(self, value):
        kind = numbers.Integral if self.integer else numbers.Real
        if isinstance(value, bool) or not isinstance(value, kind) or not math.isfinite(value):
            return False
        if self.lo is not None and (value <= self.lo if self.lo_open else value < self.lo):
            return False
        return self.hi is None or not (value >= self.hi if self.hi_open else value > self.hi)

    def allowed(self):
        kind = "an integer" if self.integer else "a number"
        lo = "-inf" if self.lo is None else repr(self.lo)
        hi = "inf" if self.hi is None else repr(self.hi)
        return "%s in %s%s, %s%s%s" % (kind, "(" if self.lo_open or self.lo is None else "[", lo, hi,
                                       ")" if self.hi_open or self.hi is None else "]", self._unit())


def Int(lo=None, hi=None, unit="", meaning=""):
    return Real(lo, hi, unit, meaning, integer=True)


def Positive(hi=None, unit="", meaning=""):
    """A number > 0 (and <= hi)."""
    return Real(0.0, hi, unit, meaning, lo_open=True)


class Flag(Spec):
    def accepts(self, value):
        return isinstance(value, bool)

    def allowed(self):
        return "true or false"


class Text(Spec):
    """A string, one of `choices` when given."""

    def __init__(self, meaning="", choices=None):
        super().__init__(meaning)
        self.choices = tuple(choices) if choices is not None else None

    def accepts(self, value):
        return isinstance(value, str) and (self.choices is None or value in self.choices)

    def allowed(self):
        return "one of %s" % ", ".join(map(repr, self.choices)) if self.choices else "a string"


class Either(Spec):
    """Any one of several specs (e.g. true, false or "auto")."""

    def __init__(self, *specs, meaning=""):
        super().__init__(meaning)
        self.specs = specs

    def accepts(self, value):
        return any(s.accepts(value) for s in self.specs)

    def allowed(self):
        return " or ".join(s.allowed() for s in self.specs)


class List(Spec):
    """A list of items of one spec; `length` fixes its length, `min_length` bounds it."""

    def __init__(self, item, length=None, min_length=0, meaning="", unit=""):
        super().__init__(meaning, unit)
        self.item, self.length, self.min_length = item, length, min_length

    def problems(self, key, value):
        if not isinstance(value, (list, tuple)) or (self.length is not None and len(value) != self.length) \
                or len(value) < self.min_length:
            return [(key, value, self.allowed())]
        return [p for i, v in enumerate(value) for p in self.item.problems("%s[%d]" % (key, i), v)]

    def accepts(self, value):
        return not self.problems("", value)

    def allowed(self):
        size = ("%d " % self.length) if self.length is not None else ("at least %d " % self.min_length
                                                                       if self.min_length else "")
        return "a list of %sitems, each %s" % (size, self.item.allowed())


class Group(Spec):
    """A dict with these keys (all required but `optional`); unknown keys are problems."""

    def __init__(self, fields, optional=(), meaning=""):
        super().__init__(meaning)
        self.fields, self.optional = fields, set(optional)

    def problems(self, key, value):
        prefix = key + "." if key else ""
        if not isinstance(value, dict):
            return [(key, value, self.allowed())]
        out = [(prefix + str(k), v, "no such parameter (known: %s)" % ", ".join(sorted(self.fields)))
               for k, v in value.items() if k not in self.fields]
        for k, spec in self.fields.items():
            if k in value:
                out += spec.problems(prefix + k, value[k])
            elif k not in self.optional:
                out.append((prefix + k, None, "required: " + spec.allowed()))
        return out

    def accepts(self, value):
        return not self.problems("", value)

    def allowed(self):
        return "a dict with keys %s" % ", ".join(sorted(self.fields))


class MapOf(Spec):
    """A dict of any string keys whose values follow one spec (e.g. sc's profiles)."""

    def __init__(self, value, meaning=""):
        super().__init__(meaning)
        self.value = value

    def problems(self, key, value):
        if not isinstance(value, dict):
            return [(key, value, self.allowed())]
        return [p for k, v in value.items() for p in self.value.problems("%s.%s" % (key, k), v)]

    def accepts(self, value):
        return not self.problems("", value)

    def allowed(self):
        return "a dict of names to %s" % self.value.allowed()


SPEED = Real(0.0, 2.0, "m/s", "commands faster than this (or non-finite) are replaced by zero", lo_open=True)
FRAME = Text("a tf frame id")
FRAMES = List(Text(), min_length=1, meaning="accepted frame_ids of stamped inputs")
GOAL_PUBLISHERS = List(Text(), min_length=1, meaning="nodes whose goals (and ca/clear squares) are taken; "
                       "relative names resolve in the node's namespace")
INPUT_TIMEOUT = Positive(5.0, "s", "free-run: an input further than this from the tick is missing (zero command)")
TICK_RATE = Real(1.0, 1000.0, "Hz", "free-run publishing rate")
WORLD = Text("config/worlds/<world>.yaml or a path to a .yaml")

ARCHS = ("none", "sc", "direct", "hybrid", "hybrid_goal")   # sim.launch's arch values
STUDY_MEASURES = ("time_s", "direction_changes", "success", "collisions", "obstacle_collisions", "cube_collisions",
                  "gripper_obstacle_collisions", "path_direction_changes")   # as hybrid_sa.campaigns.study_report.MEASURES
STUDY_RULES = ("lowest", "highest", "only_nonzero", "zero", "nonzero", "every", "most_zero", "lower_than", "close",
               "goal_spread_below", "intercept_below")                       # as hybrid_sa.campaigns.study_report.RULES

SAMPLER = {
    "v_min": List(Real(-2.0, 0.0, "m/s"), 2, meaning="lower (v_x, v_y) of the sampled velocities"),
    "v_max": List(Real(0.0, 2.0, "m/s"), 2, meaning="upper (v_x, v_y) of the sampled velocities"),
    "samples": List(Int(1, 201), 2, meaning="samples per axis"),
    "t_max": Positive(10.0, "s", "look-ahead of each trajectory"),
    "t_samples": Int(1, 1000, meaning="time points per trajectory"),
    "c_scale": Real(0.0, None, meaning="weight of the cell costs, eq. 2.28"),
    "u_scale": Real(0.0, None, "1/m", "weight of the distance to the user's trajectory, eq. 2.28"),
    "escape_inscribed": Flag("leave an inscribed cell by the quickest safe way"),
}

VOLUMETRIC = Group({
    "resolution": Real(0.002, 0.1, "m", "3D cost voxel"),
    "min_z": Real(None, None, "m", "3D map z-range, lower end (octomap occupancy_min_z)"),
    "max_z": Real(None, None, "m", "3D map z-range, upper end (octomap occupancy_max_z)"),
    "v_min": List(Real(-2.0, 0.0, "m/s"), 3, meaning="lower (v_x, v_y, v_z) of the sampled velocities"),
    "v_max": List(Real(0.0, 2.0, "m/s"), 3, meaning="upper (v_x, v_y, v_z) of the sampled velocities"),
    "samples": List(Int(1, 41), 3, meaning="samples per axis"),
    "t_max": Positive(10.0, "s", "look-ahead of each trajectory"),
    "t_samples": Int(1, 1000, meaning="time points per trajectory"),
    "arm_check": Flag("check the arm's links along the predicted motion"),
    "arm_links": List(Text("a URDF link with collision geometry"), min_length=1, meaning="links approximated by spheres"),
    "tip_link": Text("the URDF link of the commanded gripper frame"),
    "arm_padding": Real(0.0, 0.2, "m", "clearance beyond each sphere's radius"),
    "arm_time_stride": Int(1, 1000, meaning="arm check on every n-th time point"),
    "arm_batch": Int(1, 100000, meaning="candidates arm-checked at a time"),
    "damping": Real(0.0, 1.0, meaning="damped least squares lambda_max (as ur_control.yaml arm.damping)"),
    "singular_threshold": Positive(1.0, "", "sigma_min below which damping sets in"),
}, meaning="ca_mode volumetric")

PROFILE = {
    "linear": Positive(None, "", "Huber cost slope (eq. 2.23)"),
    "delta": Positive(1.0, "m", "switch between linear and constant cost"),
    "constant": Real(0.0, None, meaning="cost added to every step"),
    "m_far": Real(0.0, None, meaning="assistance gain far from the target"),
    "m_close": Real(0.0, None, meaning="assistance gain near the target"),
    "attracted": Flag("with u = 0, act on the last non-zero command"),
}

# A simulated operator's profile (config/operators/<profile>.yaml; hybrid_sa.inputs.sim_operator says what
# each does). Ranges: what a person at a MYO can plausibly be, not what one profile uses.
OPERATOR_PROFILE = Group({
    "description": Text("what kind of person this profile is"),
    "reaction_delay_s": Real(0.0, 2.0, "s", "visuomotor delay: it sees the gripper this late"),
    "prediction": Real(0.0, 1.0, meaning="share of the seen motion it extrapolates over its delay"),
    "perception_error_m": Real(0.0, 0.2, "m", "std per axis of its fixed misjudgement of the gripper's position"),
    "aim_error_deg": Real(0.0, 60.0, "deg", "std of its aiming error (azimuth; in 3D also elevation)"),
    "aim_period_s": Positive(60.0, "s", "a new aiming error is drawn this often"),
    "gain_deg_per_m": Positive(20000.0, "deg/m", "arm deflection per metre of perceived error"),
    "max_deflection_deg": Real(0.0, 85.0, "deg", "largest arm deflection per axis", lo_open=True),
    "arm_frequency_hz": Real(0.05, 10.0, "Hz", "natural frequency of the arm's response"),
    "arm_damping": Real(0.05, 3.0, meaning="damping ratio of the arm's response (< 1 overshoots)"),
    "max_arm_speed_deg_s": Positive(2000.0, "deg/s", "angular speed limit of the arm"),
    "tremor_deg": Real(0.0, 10.0, "deg", "tremor amplitude per angle"),
    "tremor_hz": Real(0.0, 30.0, "Hz", "tremor frequency"),
    "fine_radius_m": Real(0.0, 1.0, "m", "within this of the goal it moves in pulses and waits to see each"),
    "clearance_m": Real(0.0, 0.5, "m", "how far it keeps the gripper from an obstacle's footprint"),
    "satisfied_radius_m": Positive(0.5, "m", "it fists once it believes the gripper is this close to the goal"),
    "dwell_s": Real(0.0, 10.0, "s", "... and has been for this long"),
    "give_up_s": Positive(3600.0, "s", "it fists (gives up) after this long in a trial"),
})


def validate_profile(profile, name="operator profile"):
    """An operator profile when it fits OPERATOR_PROFILE; ParameterError naming every problem otherwise."""
    found = OPERATOR_PROFILE.problems("", profile)
    if found:
        raise ParameterError("%s: %s" % (name, "; ".join("%s = %r; allowed: %s" % f for f in found)))
    return profile


SCHEMAS = {
    "blend": Group({
        "k": Positive(None, "1/rad", "slope of the sigmoid of eq. 2.30"),
        "alpha_thresh": Real(0.0, math.pi, "rad", "angle of full intervention (eq. 2.30)", lo_open=True),
        "h": Real(0.0, 1.0, meaning="w_ca = 0.5 at alpha = h * alpha_thresh", lo_open=True),
        "stop_angle": Real(0.0, math.pi + 1e-3, "rad", "alpha when v_ca is zero but v_in is not"),
        "max_speed": SPEED,
        "timeout": Positive(5.0, "s", "a tick's missing v_sc or v_ca gives zero after this"),
        "dead_grace": Positive(5.0, "s", "the same while that input is known dead"),
        "user_timeout": Positive(10.0, "s", "lockstep: a missing v_in gives zero after this"),
        "frame_id": FRAME,
        "input_frames": FRAMES,
    }),
    "ca": Group({
        "first_map_only": Flag("keep the first projected map"),
        "max_map_age": Positive(10.0, "s", "a live map older than this at the tick: zero command"),
        "map_latency": Real(0.0, 5.0, "s", "a live map is used from its capture plus this"),
        "lethal_threshold": Int(1, 100, meaning="occupancy >= this is lethal"),
        "track_unknown": Flag("unknown cells are obstacles"),
        "frames": FRAMES,
        "clear_margin": Real(0.0, 0.1, "m", "margin around a goal's footprint a clear square may cover"),
        "goal_publishers": GOAL_PUBLISHERS,
        "max_goal_size": Positive(1.0, "m", "a goals message with a larger goal is ignored"),
        "wait_for_goals": Flag("no costmap until the goals and their clear squares came"),
        "planar": Flag("v_ca's z is zero (the thesis's planar CA); false: the input's z passes through"),
        "ca_mode": Text("planar: 2D costmap; volumetric: 3D cost and arm check", ("planar", "volumetric")),
        "volumetric": VOLUMETRIC,
        "inscribed_radius": Real(0.0, 0.5, "m", "gripper radius in the plane", lo_open=True),
        "inflation_radius": Real(0.0, 2.0, "m", "graded cost out to this distance", lo_open=True),
        "cost_scaling_factor": Positive(None, "1/m", "k of the graded cost"),
        **SAMPLER,
        "max_speed": SPEED,
        "input_timeout": INPUT_TIMEOUT,
        "frame_id": FRAME,
        "debug_markers": Flag("publish ca/trajectories"),
        "debug_marker_stride": Int(1, None, meaning="draw every n-th trajectory"),
        "goal_aware": Flag("the belief informs the choice among safe candidates (arch:=hybrid_goal, eq. G.1-G.6)"),
        "belief_wait": Positive(5.0, "s", "goal_aware, lockstep: wait this long for the previous tick's sc/belief"),
        "belief_max_age": Positive(10.0, "s", "goal_aware, free-run: an older sc/belief counts as none"),
    }),
    "sc": Group({
        "profile": Text("entry of profiles in use", ("always_attracted", "not_attracted")),
        "profiles": MapOf(Group(PROFILE, optional=PROFILE), meaning="cost profiles by name"),
        **PROFILE,
        "apply_time": Positive(10.0, "s", "T^u of eq. 2.10"),
        "max_prob": Real(0.0, 1.0, meaning="cap of any goal's probability", lo_open=True),
        "robot_cost_multiplier": Positive(None, "", "robot cost C^r = this * C^u"),
        "near_distance": Real(0.0, 1.0, "m", "assistance fades to zero below this"),
        "threshold_enabled": Flag("eq. 2.24 pick"),
        "p_thresh": Real(0.0, 1.0, meaning="eq. 2.24 margin"),
        "user_pick_enabled": Flag("user/pick picks the most probable goal"),
        "weights_max_age": Positive(5.0, "s", "older blend/weights count as w_sc = 1"),
        "wait_for_weights": Either(Flag(), Text(choices=["auto"]), meaning="lockstep: wait for the weights"),
        "weights_wait": Positive(5.0, "s", "wait for the previous tick's weights this long"),
        "weights_connect_timeout": Positive(600.0, "s", "wait for blend/weights to connect"),
        "max_speed": SPEED,
        "input_timeout": INPUT_TIMEOUT,
        "frame_id": FRAME,
        "input_frames": FRAMES,
        "goal_publishers": GOAL_PUBLISHERS,
    }, optional=PROFILE),
    "ur_control": Group({
        "world": WORLD,
        "gui": Flag("PyBullet GUI"),
        "tick_rate": TICK_RATE,
        "substeps": Int(1, 100, meaning="physics steps per tick"),
        "start_time": Positive(None, "s", "sim time of the first /clock"),
        "lockstep_timeout": Positive(60.0, "s", "lockstep: no command for the tick within this -> zero"),
        "stale_command": Positive(5.0, "s", "free-run: an older command is replaced by zero"),
        "max_speed": SPEED,
        "wait_for": List(Text(), meaning="latched topics awaited before the first tick"),
        "wait_timeout": Positive(3600.0, "s", "wall time for them; then the trial did not run (hybrid_sa.protocol.readiness)"),
        "wait_for_trial": Flag("each tick also waits for the trial supervisor's verdict on trial/tick"),
        "obstacles": Text("blocking: obstacles stop the arm; ghost: it passes through, overlaps are contacts",
                          ("blocking", "ghost")),
        "start_z": Either(Real(0.0, 0.0), Real(0.04, 0.8, "m"),
                          meaning="grasp-centre height at a trial's start (0: the world's gripper_start)"),
        "camera": Group({
            "start_frames": Int(0, 100, meaning="frames published with the gripper parked"),
            "rate": Real(0.0, 100.0, "Hz", "frames during the trial (0: none)"),
            "map_ack": Text("lockstep, map:=live: a std_msgs/Header topic on which the live map's user acknowledges "
                            "each frame's map; the tick after a frame waits for it (empty: no wait)"),
            "map_timeout": Positive(3600.0, "s", "wall time the tick after a frame waits for its map_ack")}),
        "arm": Group({
            "damping": Real(0.0, 1.0, meaning="lambda_max of the damped least squares"),
            "singular_threshold": Real(0.0, 1.0, meaning="sigma_min below which damping sets in"),
            "position_gain": Real(0.0, 1000.0, "1/s", "pull onto the Cartesian reference"),
            "orientation_gain": Real(0.0, 1000.0, "1/s", "pull back to pointing down"),
            "max_reference_error": Real(0.0, 0.5, "m", "the reference stays this close to a blocked gripper"),
            "joint_speed_fraction": Real(0.0, 1.0, meaning="fraction of the URDF joint speed limits", lo_open=True),
            "finger_force": Real(0.0, 1000.0, "N", "force of fingers b and c"),
            "finger_speed": Positive(10.0, "m/s", "finger closing speed"),
            "finger_friction": Real(0.0, 10.0, meaning="lateral friction of the fingers")}),
        "objects": Group({"cube_mass": Positive(100.0, "kg", "mass of a goal cube"),
                          "cube_friction": Real(0.0, 10.0, meaning="lateral friction of a cube")}),
        "pick": Group({
            "speed": Positive(2.0, "m/s", "autonomous approach, descent and lift"),
            "gain": Positive(100.0, "1/s", "proportional approach to each waypoint"),
            "tolerance": Positive(0.1, "m", "waypoint reached"),
            "lift": Real(0.0, 1.0, "m", "lift after closing"),
            "close_time": Real(0.0, 60.0, "s", "fingers closing"),
            "phase_timeout": Positive(600.0, "s", "a phase not reaching its waypoint fails the pick")}),
    }),
    "octomap": Group({
        "frame_id": FRAME,
        "resolution": Real(0.001, 1.0, "m", "voxel side"),
        "sensor_model": Group({
            "hit": Real(0.5, 1.0, meaning="P(occupied | beam ends in the voxel)", lo_open=True, hi_open=True),
            "miss": Real(0.0, 0.5, meaning="P(occupied | beam passes through)", lo_open=True, hi_open=True),
            "min": Real(0.0, 1.0, meaning="lower clamping probability", lo_open=True, hi_open=True),
            "max": Real(0.0, 1.0, meaning="upper clamping probability", lo_open=True, hi_open=True),
            "max_range": Either(Real(-1.0, -1.0), Positive(None, "m"), meaning="beams cut here (-1: no limit)")}),
        "pointcloud_min_z": Real(None, None, "m", "pass-through below this before insertion"),
        "pointcloud_max_z": Real(None, None, "m", "pass-through above this before insertion"),
        "occupancy_min_z": Real(None, None, "m", "projection z-range, lower end"),
        "occupancy_max_z": Real(None, None, "m", "projection z-range, upper end"),
        "first_map_only": Flag("only the first valid cloud"),
        "self_filter": Group({
            "enabled": Flag("remove the robot's own points before insertion (their beams still clear)"),
            "padding": Real(0.0, 0.2, "m", "link shapes grown by this"),
            "scale": Real(1.0, 2.0, meaning="link shapes scaled by this")}),
        "downsample": Flag("one point per voxel (the centroid) before insertion"),
        "crop": Group({
            "enabled": Flag("live map: each cloud updates only the costmap's box (beams clipped to it)"),
            "xy_min": List(Real(None, None, "m"), 2, meaning="the box's lower (x, y), world"),
            "xy_max": List(Real(None, None, "m"), 2, meaning="the box's upper (x, y), world")}),
        "save_path": Text("~save writes the tree here"),
        "publish_markers": Flag("occupied voxels as markers"),
        "publish_leaves": Flag("the leaves in the z-range on octomap/leaves (volumetric CA)"),
        "transform_timeout": Positive(60.0, "s", "wait per try for the camera transform"),
    }),
    "goal_detector": Group({
        "tag_family": Text("libapriltag family", ("tag36h11", "tag25h9", "tag16h5", "tagStandard41h12")),
        "standalone_tags": List(Group({"id": Int(0, None, meaning="tag id"),
                                       "size": Positive(1.0, "m", "side of the black square"),
                                       "name": Text("goal id"),
                                       "cube_size": Positive(1.0, "m", "this goal's cube side")},
                                      optional=["cube_size"]), min_length=1, meaning="the goals' tags, in order"),
        "cube_size": Positive(1.0, "m", "side of a goal cube"),
        "sticker_height": Real(0.0, 0.01, "m", "the tag sticker above the cube's top face"),
        "pick_offset": Real(0.0, 0.5, "m", "pick target above the cube's top face"),
        "gripper_orientation": List(Real(-1.0, 1.0), 4, meaning="target orientation (x, y, z, w)"),
        "clear_margin": Real(0.0, 0.1, "m", "added on each side of a cube to its clear square"),
        "average_frames": Int(1, 1000, meaning="detections averaged over this many frames"),
        "frame_timeout": Positive(60.0, "s", "average the frames so far after this without a new one"),
        "use_depth": Flag("the tag's range from the depth image"),
        "frame_id": FRAME,
        "detector": Group({"threads": Int(1, 64, meaning="libapriltag threads"),
                           "decimate": Real(1.0, 8.0, meaning="image decimation"),
                           "blur": Real(0.0, 10.0, meaning="Gaussian blur sigma"),
                           "refine_edges": Flag("refine the quad edges"),
                           "max_hamming": Int(0, 3, meaning="bit errors corrected")}),
    }),
    "trial_supervisor": Group({
        "world": WORLD, "goal": Text("the chosen goal"),
        "switch_to": Text("the user switches to this goal halfway; success is judged on it (empty: goal)"),
        "success_radius": Positive(1.0, "m", "success within this of the goal's target"),
        "time_limit": Real(0.0, None, "s", "failure when not reached by then (0: none)"),
        "end_on_user_pick": Flag("user/pick ends the trial"),
        "end_at_radius": Flag("reaching success_radius ends the trial"),
        "pick_offset": Real(0.0, 0.5, "m", "target above the cube's top face"),
        "direction_change_deg": Real(0.0, 180.0, "deg", "consecutive commands further apart: a direction change"),
        "contact_gap": Real(0.0, 10.0, "s", "contacts closer in time are one collision"),
        "gripper_links": List(Text(), meaning="link-name parts that make a contact the gripper's"),
        "stall_timeout": Positive(3600.0, "s", "no tick for this long: end as stalled"),
        "results_dir": Text("where the trial's files go (empty: none)"),
        "trial_name": Text("file stem (empty: from the labels)"),
        "sim": Text("label"), "arch": Text("label"), "input": Text("label"),
        "error_index": Int(-2, 2, meaning="label: i of eq. 3.4"),
        "trials": Text("several trials, 'goal:error ...'"),
        "user_node": Text("the simulated user's node"),
        "sim_reset": Text("the simulator's reset service"),
        "sc_reset": Text("the SC's reset service"),
        "provenance": Text("a provenance record file (empty: collect one at start)"),
        "launch": Text("the launch and its arguments, for a record collected here"),
        "end_launch": Flag("after the last trial, end the launch (SIGINT to its roslaunch)"),
        "status_file": Text("JSON status written at the end, for run_sim (empty: none)"),
        "bag_dir": Text("one bag per trial in this folder (empty: no recording)"),
        "bag_topics": List(Text(), meaning="topics recorded into each trial's bag"),
        "input_frames": FRAMES,
    }),
    "sim_input": Group({
        "world": WORLD, "goal": Text("goal id the user reaches for"), "error_index": Int(-2, 2, meaning="i of eq. 3.4"),
        "mode": Text("when the user re-aims", ("sim_once", "sim_tick", "sim_periodic")),
        "epsilon_deg": Real(0.0, 45.0, "deg", "epsilon of eq. 3.4"),
        "speed": Real(0.0, 2.0, "m/s", "v_o of eq. 3.5-3.6"),
        "period": Positive(600.0, "s", "sim_periodic: re-aim every period"),
        "z_control": Flag("aim at the grasp target in 3D (eq. 3.6Z)"),
        "pick_offset": Real(0.0, 0.5, "m", "z_control: target above the top face"),
        "start_stamp": Real(0.0, None, "s", "ticks before it are not answered"),
        "switch_to": Text("halfway to goal the user re-aims at this goal (empty: no switch)"),
    }),
    "keyboard_teleop": Group({
        "speed": Real(0.0, 2.0, "m/s", "per axis"), "hold_time": Real(0.0, 10.0, "s", "a key counts as held this long"),
        "keys": Group({k: List(Text(), min_length=1, meaning="key names for " + k)
                       for k in ("+x", "-x", "+y", "-y", "+z", "-z", "pick", "stop", "quit")}),
        "tick_rate": TICK_RATE, "max_speed": SPEED,
    }),
    "myo_control": Group({
        "threshold_deg": Real(0.0, 90.0, "deg", "gamma_t of eq. 3.10"), "speed": Real(0.0, 2.0, "m/s", "v_o of eq. 3.10"),
        "axis_map": List(Text(), 3, meaning="orientation angle per axis x, y, z"),
        "planar": Flag("no z"), "start_active": Flag("control on from the first orientation"),
        "stale_timeout": Positive(10.0, "s", "without an IMU message for this long: zero"),
        "tick_rate": TICK_RATE, "max_speed": SPEED,
        "imu_frames": List(Text(), min_length=1, meaning="accepted frame_ids of myo/imu (the armband's)"),
    }),
    "imu_replay": Group({
        "file": Text("a recording: a path or a name under config/recordings/"),
        "rate": Positive(100.0, meaning="playback speed"),
        "start_delay": Real(0.0, None, "s", "before the first sample"), "loop": Flag("play again and again"),
        "loop_pause": Real(0.0, None, "s", "between two plays"), "frame_id": FRAME,
    }),
    "sim_operator": Group({
        "profile": Text("a profile under config/operators/ or a path to a .yaml"),
        "seed": Int(0, 2 ** 31 - 1, meaning="seed of the operator's random draws"),
        "imu_rate": Real(1.0, 1000.0, "Hz", "IMU messages per second of ROS time (the MYO: 50 Hz)"),
        "frame_id": FRAME, "world": WORLD, "goal": Text("the goal id it reaches for"),
        "planar": Flag("it commands no z (3.6.1)"),
        "start_double_tap": Flag("it double-taps to start the MYO control"),
        "neutral_rpy_deg": List(Real(-180.0, 180.0, "deg"), 3, meaning="the armband's neutral orientation"),
    }),
    "study": Group({
        "version": Int(1, None, meaning="the study folder format this runner writes"),
        "participant_pattern": Text("a regular expression a participant id must match"),
        "simulated_prefix": Text("ids starting with it run with the simulated operator"),
        "seed": Int(0, 2 ** 31 - 1, meaning="the study's seed; with the id it gives each participant's"),
        "trials_per_goal": Int(1, 100, meaning="trials of each goal per architecture"),
        "operator_profiles": List(Text(), min_length=1, meaning="profiles of simulated participants, by number"),
        "min_trials_for_tests": Int(2, None, meaning="trials per group below which no test is run"),
        "wall_timeout": Positive(86400.0, "s", "a trial's launch is stopped after this long (wall)"),
        "parts": MapOf(Group({
            "section": Text("the thesis's section"), "world": WORLD,
            "archs": List(Text(choices=ARCHS), min_length=1,
                          meaning="architectures of the part"),
            "goals": List(Text(), min_length=1, meaning="goal ids"),
            "planar": Flag("the user commands no z"),
            "end_at_radius": Flag("reaching the success radius ends the trial (else only the user)"),
        }), meaning="the parts of the study by number"),
        "findings": List(Group({
            "part": Either(Int(1, None), Text(choices=("all",)), meaning="the part it is about, or all"),
            "claim": Text("the thesis's finding"), "figure": Text("its figure"),
            "measure": Text("the measure compared (hybrid_sa.campaigns.study_report.MEASURES)", STUDY_MEASURES),
            "rule": Text("how the architecture's mean must compare (hybrid_sa.campaigns.study_report.RULES)", STUDY_RULES),
            "arch": Text("the architecture it is about, or all", ARCHS + ("all",)),
            "other": Text("the architecture it is compared with", ARCHS),
            "goal": Text("only the trials of this goal"),
            "tolerance": Real(0.0, 1.0, meaning="close: largest difference, a fraction of the larger mean"),
            "by_construction": Group({"outcome": Text("what the protocol makes inevitable", ("holds", "fails")),
                                      "why": Text("how")}, meaning="the outcome the protocol makes inevitable"),
            "note": Text("why the trials lack the measure"),
        }, optional=("other", "goal", "tolerance", "by_construction", "note")),
            meaning="the findings of 3.6 compared with the data"),
    }),
    "visualization": Group({
        "rate": Positive(1000.0, "Hz", "markers at most this often"),
        "arrow_seconds": Positive(60.0, "s", "an arrow's length in seconds of its velocity"),
        "arrow_shaft": Positive(1.0, "m", "shaft diameter"),
        "stale": Positive(60.0, "s", "an older velocity is not drawn"),
        "belief_size_gain": Real(0.0, 10.0, meaning="a goal's cube grows by this at p(g) = 1"),
        "label_height": Positive(1.0, "m", "text size"),
        "frames": FRAMES,
        "goal_publishers": GOAL_PUBLISHERS,
        "velocities": List(Group({"name": Text("arrow label"), "topic": Text("TwistStamped topic"),
                                  "color": List(Real(0.0, 1.0), 3, meaning="RGB")}), meaning="one arrow per topic"),
        "trail": Group({"min_step": Real(0.0, 1.0, "m", "between trail points"),
                        "max_points": Int(1, None, meaning="oldest points dropped beyond this"),
                        "jump": Positive(10.0, "m", "a jump this large restarts the trail")}),
    }),
}


def problems(name, params):
    """[(key, value, allowed)] of every problem of node `name`'s parameters."""
    return SCHEMAS[name].problems("", params)


def validate(name, params):
    """params when they fit the schema of `name`; ParameterError naming every problem otherwise."""
    found = problems(name, params)
    if found:
        raise ParameterError("%s parameters: %s" % (name, "; ".join(
            "%s = %r; allowed: %s" % problem for problem in found)))
    return params


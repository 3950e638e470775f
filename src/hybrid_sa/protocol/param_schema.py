"""Every node parameter declared once: its type, default, allowed range, unit and meaning, one schema per
node (docs/parameters.md, docs/architecture.md "Rules every node keeps"). `validate(name, params)` lists
every problem (an unknown key, a wrong type, a value out of range) as "key = value; allowed: ...", and the
nodes exit non-zero at start when there is one (hybrid_sa.ros.params.node_params); `read(name, params)`
gives a node its validated parameters as a frozen Params (p.max_speed, p.arm.damping).

Decisions: the schema holds the default too, and the shipped config/<node>.yaml (what roslaunch loads, and
the defaults of a node started by hand) is generated from it (hybrid_sa.protocol.config_yaml, `make
params`; a unit test checks that the shipped files are what the schemas give): one place says what a key
is, its value and why, and the YAML still shows both to whoever opens it, rather than holding the values
alone beside a schema that must be kept in step by hand. config/study.yaml is no node's: the study's
definition, written by hand and checked by its schema here. An int is accepted where a float is expected
(roslaunch types "1" as int), a bool never is a number; a range is what keeps the system safe and
meaningful, not what the thesis used, so values a researcher might try (a slower tick, a larger map) stay
allowed.
"""

import abc
import collections.abc
import copy
import keyword
import math
import numbers

from hybrid_sa.protocol.status import STATUS_CODES

NO_DEFAULT = object()  # a spec without a default: an optional key, a data file's (study, operator profiles)


class ParameterError(ValueError):
    """A node's parameters break its schema; the message names every key, value and allowed range."""


class Params:
    """A node's parameters, read-only and read as attributes (p.max_speed); a group of them is a Params too."""

    __slots__ = ("_values",)

    def __init__(self, values):
        object.__setattr__(self, "_values", dict(values))

    def __getattr__(self, key):
        try:
            return object.__getattribute__(self, "_values")[key]
        except KeyError:
            raise AttributeError("no parameter %r (known: %s)" % (key, ", ".join(sorted(self._values)))) from None

    def __setattr__(self, key, value):
        raise AttributeError("parameters are read-only: %s" % key)

    def __contains__(self, key):
        return key in self._values

    def items(self):
        """(key, value) of every parameter, in the schema's order."""
        return self._values.items()

    def __eq__(self, other):
        return isinstance(other, Params) and self._values == other._values

    def __hash__(self):
        return hash(tuple(sorted(self._values.items())))

    def __repr__(self):
        return "Params(%s)" % ", ".join("%s=%r" % kv for kv in self._values.items())

    def __reduce__(self):  # copy and pickle (its __setattr__ refuses)
        return Params, (self._values,)

    def replace(self, **changes):
        """A copy with these keys changed (e.g. the in-process engine's markers off)."""
        unknown = set(changes) - set(self._values)
        if unknown:
            raise AttributeError("no parameter %s" % ", ".join(sorted(unknown)))
        return Params(dict(self._values, **changes))

    def as_dict(self):
        """Plain nested dicts and lists, as the YAML holds them."""
        return thaw(self)


class ReadOnlyMap(collections.abc.Mapping):
    """A read-only map of names to values (the SC's profiles, the keyboard's bindings): m["+x"]."""

    __slots__ = ("_items",)

    def __init__(self, items):
        object.__setattr__(self, "_items", dict(items))

    def __getitem__(self, key):
        return self._items[key]

    def __iter__(self):
        return iter(self._items)

    def __len__(self):
        return len(self._items)

    def __setattr__(self, key, value):
        raise AttributeError("parameters are read-only: %s" % key)

    def __repr__(self):
        return "ReadOnlyMap(%r)" % self._items

    def __reduce__(self):
        return ReadOnlyMap, (self._items,)


def thaw(value):
    """A frozen value (Params, ReadOnlyMap, tuple) as plain dicts and lists."""
    if isinstance(value, Params):
        value = object.__getattribute__(value, "_values")
    if isinstance(value, (dict, ReadOnlyMap)):
        return {k: thaw(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return [thaw(v) for v in value]
    return value


class Spec(abc.ABC):
    """One parameter: a type check and a range, with its unit, meaning and default."""

    def __init__(self, meaning="", unit="", default=NO_DEFAULT):
        self.meaning, self.unit, self.default = meaning, unit, default

    def __call__(self, default, meaning=None):
        """This spec with a node's default (and the node's meaning, when given): a shared spec (SPEED) per node."""
        spec = copy.copy(self)
        spec.default = default
        spec.meaning = spec.meaning if meaning is None else meaning
        return spec

    def defaults(self):
        """The default value (NO_DEFAULT when there is none)."""
        return self.default

    def freeze(self, value):
        """A valid value as a node reads it (immutable)."""
        return value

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

    def __init__(
        self, lo=None, hi=None, unit="", meaning="", lo_open=False, hi_open=False, integer=False, default=NO_DEFAULT
    ):
        super().__init__(meaning, unit, default)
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
        return "%s in %s%s, %s%s%s" % (
            kind,
            "(" if self.lo_open or self.lo is None else "[",
            lo,
            hi,
            ")" if self.hi_open or self.hi is None else "]",
            self._unit(),
        )


def Int(lo=None, hi=None, unit="", meaning="", default=NO_DEFAULT):
    return Real(lo, hi, unit, meaning, integer=True, default=default)


def Positive(hi=None, unit="", meaning="", default=NO_DEFAULT):
    """A number > 0 (and <= hi)."""
    return Real(0.0, hi, unit, meaning, lo_open=True, default=default)


class Flag(Spec):
    def __init__(self, meaning="", default=NO_DEFAULT):
        super().__init__(meaning, "", default)

    def accepts(self, value):
        return isinstance(value, bool)

    def allowed(self):
        return "true or false"


class Text(Spec):
    """A string, one of `choices` when given."""

    def __init__(self, meaning="", choices=None, default=NO_DEFAULT):
        super().__init__(meaning, "", default)
        self.choices = tuple(choices) if choices is not None else None

    def accepts(self, value):
        return isinstance(value, str) and (self.choices is None or value in self.choices)

    def allowed(self):
        return "one of %s" % ", ".join(map(repr, self.choices)) if self.choices else "a string"


class Either(Spec):
    """Any one of several specs (e.g. true, false or "auto")."""

    def __init__(self, *specs, meaning="", unit="", default=NO_DEFAULT):
        super().__init__(meaning, unit, default)
        self.specs = specs

    def accepts(self, value):
        return any(s.accepts(value) for s in self.specs)

    def allowed(self):
        return " or ".join(s.allowed() for s in self.specs)


class List(Spec):
    """A list of items of one spec; `length` fixes its length, `min_length` bounds it. A node reads a tuple."""

    def __init__(self, item, length=None, min_length=0, meaning="", unit="", default=NO_DEFAULT):
        super().__init__(meaning, unit, default)
        self.item, self.length, self.min_length = item, length, min_length

    def problems(self, key, value):
        if (
            not isinstance(value, (list, tuple))
            or (self.length is not None and len(value) != self.length)
            or len(value) < self.min_length
        ):
            return [(key, value, self.allowed())]
        return [p for i, v in enumerate(value) for p in self.item.problems("%s[%d]" % (key, i), v)]

    def accepts(self, value):
        return not self.problems("", value)

    def allowed(self):
        size = (
            ("%d " % self.length)
            if self.length is not None
            else ("at least %d " % self.min_length if self.min_length else "")
        )
        return "a list of %sitems, each %s" % (size, self.item.allowed())

    def freeze(self, value):
        return tuple(self.item.freeze(v) for v in value)


def _names(keys):
    return all(isinstance(k, str) and k.isidentifier() and not keyword.iskeyword(k) for k in keys)


class Group(Spec):
    """A dict with these keys (all required but `optional`); unknown keys are problems. Its default is its
    fields' defaults; `sections`: {key: a heading the YAML shows above it}. A node reads a Params (a
    ReadOnlyMap when its keys are no names, as the keyboard's "+x")."""

    def __init__(self, fields, optional=(), meaning="", sections=None):
        super().__init__(meaning)
        self.fields, self.optional, self.sections = fields, set(optional), dict(sections or {})

    def defaults(self):
        values = {k: spec.defaults() for k, spec in self.fields.items()}
        return {k: v for k, v in values.items() if v is not NO_DEFAULT}

    def freeze(self, value):
        values = {k: self.fields[k].freeze(v) for k, v in value.items()}
        return Params(values) if _names(values) else ReadOnlyMap(values)

    def problems(self, key, value):
        prefix = key + "." if key else ""
        if not isinstance(value, dict):
            return [(key, value, self.allowed())]
        out = [
            (prefix + str(k), v, "no such parameter (known: %s)" % ", ".join(sorted(self.fields)))
            for k, v in value.items()
            if k not in self.fields
        ]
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
    """A dict of any string keys whose values follow one spec (e.g. sc's profiles); a node reads a ReadOnlyMap."""

    def __init__(self, value, meaning="", default=NO_DEFAULT):
        super().__init__(meaning, "", default)
        self.value = value

    def freeze(self, value):
        return ReadOnlyMap({k: self.value.freeze(v) for k, v in value.items()})

    def problems(self, key, value):
        if not isinstance(value, dict):
            return [(key, value, self.allowed())]
        return [p for k, v in value.items() for p in self.value.problems("%s.%s" % (key, k), v)]

    def accepts(self, value):
        return not self.problems("", value)

    def allowed(self):
        return "a dict of names to %s" % self.value.allowed()


# Shared by several nodes; each node gives its default (and its own meaning): SPEED(0.5, "...").
SPEED = Real(0.0, 2.0, "m/s", "commands faster than this (or non-finite) are replaced by zero", lo_open=True)
FRAME = Text("a tf frame id")
FRAMES = List(Text(), min_length=1, meaning="accepted frame_ids of stamped inputs")
GOAL_PUBLISHERS = List(
    Text(),
    min_length=1,
    meaning="the only nodes whose goals (and ca/clear squares) are taken "
    "(their caller id; relative names resolve in this node's namespace): in ROS 1 any process "
    "can publish",
)
INPUT_TIMEOUT = Positive(5.0, "s", "free-run: an input further than this from the tick is missing (zero command)")
TICK_RATE = Real(1.0, 1000.0, "Hz", "free-run (lockstep false) publishing rate; in lockstep one per ur/gripper_pose")
WORLD = Text("config/worlds/<world>.yaml, or a path to a .yaml")

ARCHS = ("none", "sc", "direct", "hybrid", "hybrid_goal")  # sim.launch's arch values
STUDY_MEASURES = (
    "time_s",
    "direction_changes",
    "success",
    "collisions",
    "obstacle_collisions",
    "cube_collisions",
    "gripper_obstacle_collisions",
    "path_direction_changes",
)  # as hybrid_sa.campaigns.study_report.MEASURES
STUDY_RULES = (
    "lowest",
    "highest",
    "only_nonzero",
    "zero",
    "nonzero",
    "every",
    "most_zero",
    "lower_than",
    "close",
    "goal_spread_below",
    "intercept_below",
)  # as hybrid_sa.campaigns.study_report.RULES

PROFILE = {
    "linear": Positive(None, "", "Huber cost slope (eq. 2.23's alpha)"),
    "delta": Positive(1.0, "m", "switch between the linear (near) and the constant (far) cost"),
    "constant": Real(0.0, None, meaning="cost added to every step"),
    "m_far": Real(0.0, None, meaning="assistance gain farther than delta from the target"),
    "m_close": Real(0.0, None, meaning="assistance gain within delta of the target"),
    "attracted": Flag(
        "with u = 0, act on the last non-zero command (v_sc = u_last + a); false: v_sc = 0 and the "
        "belief sees a zero command"
    ),
}


# A simulated operator's profile (config/operators/<profile>.yaml; hybrid_sa.inputs.sim_operator says what
# each does). Ranges: what a person at a MYO can plausibly be, not what one profile uses.
OPERATOR_PROFILE = Group(
    {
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
    }
)


def validate_profile(profile, name="operator profile"):
    """An operator profile when it fits OPERATOR_PROFILE; ParameterError naming every problem otherwise."""
    found = OPERATOR_PROFILE.problems("", profile)
    if found:
        raise ParameterError("%s: %s" % (name, "; ".join("%s = %r; allowed: %s" % f for f in found)))
    return profile


SCHEMAS = {
    "blend": Group(
        {
            "k": Positive(None, "1/rad", "slope of the sigmoid of eq. 2.30", default=10.0),
            "alpha_thresh": Real(
                0.0,
                math.pi,
                "rad",
                "angle of full intervention (eq. 2.30; 0.7854: 45 deg): above it w_ca is ~1 (0.993 at k 10, h 0.5)",
                lo_open=True,
                default=0.7854,
            ),
            "h": Real(0.0, 1.0, meaning="w_ca = w_sc = 0.5 at alpha = h * alpha_thresh", lo_open=True, default=0.5),
            "stop_angle": Real(
                0.0,
                math.pi + 1e-3,
                "rad",
                "alpha when v_ca is zero but v_in is not: the CA stopping a "
                "moving user (no safe trajectory, or no map yet) is full intervention (w_ca ~1); 0 would "
                "hand the robot to the shared control exactly then (the plain eq. 2.29 reading)",
                default=3.1416,
            ),
            "max_speed": SPEED(0.5, "a faster or non-finite input gives a zero output that tick"),
            "timeout": Positive(
                5.0,
                "s",
                "wall time: a tick (ur/gripper_pose) whose v_sc or v_ca has not come by then "
                "(lockstep: this long after its v_in) gets a zero command; below the simulator's "
                "lockstep_timeout, so the zero, not its own fallback, ends the tick",
                default=0.25,
            ),
            "dead_grace": Positive(
                5.0,
                "s",
                "wall time: the same while that input is known dead (missed a tick, nothing "
                "since): the trial runs on at ~30 ticks/s with the robot stopped",
                default=0.03,
            ),
            "user_timeout": Positive(
                10.0,
                "s",
                "wall time, lockstep: a tick whose v_in has not come (the user paused, "
                "e.g. held between two trials) waits this long before its zero and marks nothing "
                "dead; then SC and CA get timeout (dead_grace) from v_in on. Below the simulator's "
                "lockstep_timeout; long, so a resumed user is not cut off (determinism)",
                default=0.8,
            ),
            "frame_id": FRAME("base_link", "frame of blend/cmd_vel"),
            "input_frames": FRAMES(
                ["base_link", "world", ""], "accepted frames of v_sc, v_ca and v_in (world == base_link here)"
            ),
        },
        meaning="Blend node (thesis 2.4, eq. 2.29-2.32; scripts/blend): v_out = w_sc v_sc + w_ca v_ca.",
    ),
    "ca": Group(
        {
            "first_map_only": Flag("keep the first octomap/projected_map (the thesis's static map)", default=True),
            "max_map_age": Positive(
                10.0,
                "s",
                "sim time; first_map_only false (map:=live): a costmap from a frame older "
                "than this at the tick is stale: zero command (10 Hz frames: 5 missed)",
                default=0.5,
            ),
            "map_latency": Real(
                0.0,
                5.0,
                "s",
                "sim time; a live map captured at t is used from the first tick at or after "
                "t + this (both engines alike: the graph's lockstep simulator holds that tick for it)",
                default=0.1,
            ),
            "lethal_threshold": Int(
                1, 100, meaning="occupancy >= this is lethal (254); lower values are scaled to 0..253", default=100
            ),
            "track_unknown": Flag(
                "unknown (-1) is 255, which the sampler treats as an obstacle; false: unknown counts as free space",
                default=True,
            ),
            "frames": FRAMES(
                ["world", "base_link", ""], "accepted frame_ids of map, ClearRegion and pose (world == base_link)"
            ),
            "goal_publishers": GOAL_PUBLISHERS(["goal_detector"]),
            "clear_margin": Real(
                0.0,
                0.1,
                "m",
                "a ca/clear square is applied only inside the square around a held goal "
                "of half side size/sqrt(2) (an upright cube at any yaw) + this margin; the goal "
                "detector's squares (side = size + 2 of its clear_margin) fit; a square never frees an "
                "occupied region the goal's footprint does not explain",
                default=0.03,
            ),
            "max_goal_size": Positive(
                1.0,
                "m",
                "a goals message with a larger (or negative, non-finite) size is ignored: "
                "a goal as large as an obstacle would explain it (the cubes are 0.07, config/worlds)",
                default=0.10,
            ),
            "wait_for_goals": Flag(
                "no costmap (and zero commands) until the goals (topic goals) have come and each goal's "
                "(x, y) lies in a ca/clear square: the first costmap is complete. false: the map and "
                "the squares so far suffice (a square is still applied only around a goal held from "
                "`goals`: clear_margin)",
                default=True,
            ),
            "inscribed_radius": Real(
                0.0,
                0.5,
                "m",
                "gripper radius in the plane (0.055: palm + fingers, config/robot) "
                "plus 1.5 cm for the grid (a point is up to res/sqrt(2) from its cell centre)",
                lo_open=True,
                default=0.07,
            ),
            "inflation_radius": Real(
                0.0,
                2.0,
                "m",
                "graded cost 252*exp(-k (d - inscribed)) out to this distance",
                lo_open=True,
                default=0.15,
            ),
            "cost_scaling_factor": Positive(None, "1/m", "k of the graded cost (costmap_2d's default)", default=10.0),
            "v_min": List(
                Real(-2.0, 0.0, "m/s"),
                2,
                meaning="lower (v_x, v_y) of the sampled velocities; the range must cover the commands' speeds",
                default=[-0.2, -0.2],
            ),
            "v_max": List(
                Real(0.0, 2.0, "m/s"), 2, meaning="upper (v_x, v_y) of the sampled velocities", default=[0.2, 0.2]
            ),
            "samples": List(
                Int(1, 201),
                2,
                meaning='samples per axis (odd: includes v = 0, the "stop" trajectory)',
                default=[21, 21],
            ),
            "t_max": Positive(10.0, "s", "look-ahead of each trajectory", default=1.0),
            "t_samples": Int(1, 1000, meaning="time points per trajectory, t_step = t_max / t_samples", default=20),
            "c_scale": Real(0.0, None, meaning="weight of the cell costs (0..252 each) in eq. 2.28", default=1.0),
            "u_scale": Real(
                0.0, None, "1/m", "weight of the distance to the user's trajectory in eq. 2.28", default=10000.0
            ),
            "escape_inscribed": Flag(
                "on an inscribed cell, leave by the quickest safe way instead of freezing", default=True
            ),
            "ca_mode": Text(
                "planar: the thesis's CA on the 2D costmap (eq. 2.25-2.28); volumetric: 3D cost from the "
                "OctoMap's leaves, (v_x, v_y, v_z) sampled, the arm's links checked (hybrid_sa.control."
                "volumetric, eq. 2.25V-2.28V; `planar` below does not apply)",
                ("planar", "volumetric"),
                default="planar",
            ),
            "volumetric": Group(
                {
                    "resolution": Real(0.002, 0.1, "m", "3D cost voxel (the OctoMap's resolution)", default=0.01),
                    "min_z": Real(
                        None,
                        None,
                        "m",
                        "z-range of the 3D map, lower end: the octomap's occupancy_min_z (the table top below it)",
                        default=0.02,
                    ),
                    "max_z": Real(
                        None,
                        None,
                        "m",
                        "z-range of the 3D map, upper end: the octomap's occupancy_max_z (the parked gripper above it)",
                        default=0.5,
                    ),
                    "v_min": List(
                        Real(-2.0, 0.0, "m/s"),
                        3,
                        meaning="lower (v_x, v_y, v_z) of the sampled velocities",
                        default=[-0.2, -0.2, -0.2],
                    ),
                    "v_max": List(
                        Real(0.0, 2.0, "m/s"),
                        3,
                        meaning="upper (v_x, v_y, v_z) of the sampled velocities",
                        default=[0.2, 0.2, 0.2],
                    ),
                    "samples": List(
                        Int(1, 41),
                        3,
                        meaning="samples per axis (odd: v = 0 included); 9: 729 candidates + v_in",
                        default=[9, 9, 9],
                    ),
                    "t_max": Positive(10.0, "s", "look-ahead of each trajectory (as the planar sampler)", default=1.0),
                    "t_samples": Int(1, 1000, meaning="time points per trajectory", default=20),
                    "arm_check": Flag(
                        "check the arm's links (spheres from robot_description) along the predicted motion",
                        default=True,
                    ),
                    "arm_links": List(
                        Text("a URDF link with collision geometry"),
                        min_length=1,
                        meaning="links approximated "
                        "by spheres; the fingers are the gripper point's inscribed sphere; base, shoulder and "
                        "upper arm stay near the base (in the map: the camera sees them), never over the table",
                        default=["forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link", "gripper_palm"],
                    ),
                    "tip_link": Text("the URDF link of the commanded gripper frame", default="gripper"),
                    "arm_padding": Real(
                        0.0, 0.2, "m", "a sphere must keep this beyond its radius from every lethal voxel", default=0.02
                    ),
                    "arm_time_stride": Int(
                        1, 1000, meaning="check the arm every n-th time point of the look-ahead", default=2
                    ),
                    "arm_batch": Int(
                        1, 100000, meaning="candidates arm-checked at a time, in order of eq. 2.28's cost", default=64
                    ),
                    "damping": Real(
                        0.0,
                        1.0,
                        meaning="lambda_max of the simulator's damped least squares (as ur_control's arm.damping)",
                        default=0.05,
                    ),
                    "singular_threshold": Positive(
                        1.0,
                        "",
                        "sigma_min below which damping sets in (as ur_control's arm.singular_threshold)",
                        default=0.05,
                    ),
                },
                meaning="ca_mode volumetric",
            ),
            "planar": Flag(
                "true: v_ca's z is zero, the thesis's planar CA (2.3, 3.4): in \"direct\" nothing then moves z, "
                "in \"hybrid\" only the SC's share w_sc*v_sc. false: the input's z passes through (physical "
                'protocol). docs/architecture.md "Two protocols"',
                default=False,
            ),
            "max_speed": SPEED(0.5, "a faster or non-finite input is rejected: zero that tick"),
            "input_timeout": INPUT_TIMEOUT(
                0.25,
                "free-run: a user/cmd_vel further than this from the pose tick is "
                "missing: zero that tick (a dead input node stops the gripper within "
                "this + one tick)",
            ),
            "frame_id": FRAME("base_link", "frame of ca/cmd_vel"),
            "goal_aware": Flag(
                "true (arch:=hybrid_goal): among the safe candidates the SC's belief chooses the side of an "
                "obstacle by the geodesic distance to the goal the user aims at (hybrid_sa.control."
                "goal_aware, eq. G.1-G.6); false: the thesis's eq. 2.28 alone",
                default=False,
            ),
            "belief_wait": Positive(
                5.0,
                "s",
                "wall time; goal_aware, lockstep: a tick waits this long for the sc/belief "
                "of the previous tick (published with it, on another connection), then uses the latest",
                default=0.2,
            ),
            "belief_max_age": Positive(
                10.0,
                "s",
                "goal_aware, free-run: an sc/belief older than this counts as none (no goal term)",
                default=0.5,
            ),
            "debug_markers": Flag(
                "publish ca/trajectories (MarkerArray: surviving, discarded and chosen)", default=False
            ),
            "debug_marker_stride": Int(
                1, None, meaning="draw every n-th sampled trajectory (all of them is heavy for rviz)", default=4
            ),
        },
        meaning="Collision avoidance node (thesis 2.3; scripts/ca). Distances in metres, velocities in m/s, positions "
        "in base_link (== world). Values the thesis does not give were tuned on sim1's obstacle (tools: "
        "hybrid_sa.control.avoidance with the map below) so that a user heading straight at the obstacle at "
        "0.1-0.2 m/s is turned aside, a user passing clear of it is left alone, and no one stops.",
        sections={
            "first_map_only": "Static layer (costmap_2d's static layer semantics, hybrid_sa.control.costmap).",
            "inscribed_radius": "Inflation layer (costmap_2d's formula).",
            "v_min": "Sampler (eq. 2.25-2.28).",
        },
    ),
    "sc": Group(
        {
            "profile": Text(
                "which entry of `profiles` is used", ("always_attracted", "not_attracted"), default="always_attracted"
            ),
            "profiles": MapOf(
                Group(PROFILE, optional=PROFILE),
                meaning="cost profiles by name; the one in use overrides "
                "the top-level keys. always_attracted: the original node of [18] (Javdani's defaults), the "
                "goals pull the gripper every tick. not_attracted (thesis 2.2): the robot moves only while "
                "the user commands; a lower cost per command (many small commands, each weighs less) and "
                "m_far < m_close (a stronger help to reach the grasp target)",
                default={
                    "always_attracted": {
                        "linear": 2.25,
                        "delta": 0.07,
                        "constant": 0.2,
                        "m_far": 1.0,
                        "m_close": 1.0,
                        "attracted": True,
                    },
                    "not_attracted": {
                        "linear": 1.5,
                        "delta": 0.10,
                        "constant": 0.1,
                        "m_far": 2.0,
                        "m_close": 8.0,
                        "attracted": False,
                    },
                },
            ),
            **PROFILE,
            "apply_time": Positive(10.0, "s", "x' = x + u * apply_time (T^u of eq. 2.10)", default=0.1),
            "max_prob": Real(
                0.0,
                1.0,
                meaning="cap of any goal's probability; the excess is spread over the others",
                lo_open=True,
                default=0.99,
            ),
            "robot_cost_multiplier": Positive(
                None, "", "the assistance -grad Q is divided by this (robot cost C^r = this * C^u)", default=40.0
            ),
            "near_distance": Real(
                0.0,
                1.0,
                "m",
                "below this the assistance fades linearly to zero (no jitter at the target)",
                default=0.02,
            ),
            "threshold_enabled": Flag("eq. 2.24 pick: off in the chapter-3 experiments, on in the demo", default=False),
            "p_thresh": Real(
                0.0, 1.0, meaning="eq. 2.24: pick when p(g) >= p(g') + p_thresh for every other goal g'", default=0.5
            ),
            "user_pick_enabled": Flag(
                "an Empty on user/pick picks the most probable goal (once per trial)", default=True
            ),
            "weights_max_age": Positive(
                5.0, "s", "blend/weights older than this (blend not running) count as w_sc = 1 (eq. 2.33)", default=0.5
            ),
            "wait_for_weights": Either(
                Flag(),
                Text(choices=["auto"]),
                meaning="lockstep: tick t uses exactly the weights "
                "blend stamped with the previous tick, waiting for them (true), or the latest "
                "(false); auto: true while blend/weights has a connected publisher (arch:=hybrid), "
                "false otherwise",
                default="auto",
            ),
            "weights_wait": Positive(
                5.0,
                "s",
                "wall time a tick waits for the previous tick's weights; then the latest "
                "are used (logged). Below blend's timeout",
                default=0.2,
            ),
            "weights_connect_timeout": Positive(
                600.0,
                "s",
                "wall time; with weights expected, the goals' uniform belief "
                "(the readiness the simulator waits for) waits this long for blend/weights "
                "to connect",
                default=10.0,
            ),
            "max_speed": SPEED(
                0.5,
                "a faster or non-finite user/cmd_vel is rejected (v_sc = 0 that tick); v_sc itself is "
                "scaled down to this speed",
            ),
            "input_timeout": INPUT_TIMEOUT(
                0.25,
                "free-run: a user/cmd_vel further than this from the pose tick is "
                "missing: v_sc = 0 that tick (a dead input node stops the gripper within "
                "this + one tick)",
            ),
            "frame_id": FRAME("base_link", "frame of v_sc and of the positions it expects"),
            "input_frames": FRAMES(
                ["base_link", "world", ""],
                "accepted frames of goals, gripper pose and user/cmd_vel (world == base_link here)",
            ),
            "goal_publishers": GOAL_PUBLISHERS(
                ["goal_detector"],
                "the only nodes whose goals are taken (caller id; "
                "relative names in this node's namespace): in ROS 1 any process can "
                "publish",
            ),
        },
        optional=PROFILE,
        meaning="Shared control node (thesis 2.1-2.2): goal prediction (eq. 2.15-2.20, 2.23, 2.33) "
        "and assistance. Distances in metres, velocities in m/s, positions in base_link.",
    ),
    "ur_control": Group(
        {
            "world": WORLD("sim1_central"),
            "gui": Flag("PyBullet GUI window instead of DIRECT", default=False),
            "tick_rate": Real(
                1.0,
                1000.0,
                "Hz",
                "control tick: one ur/gripper_pose, one ur/cmd_vel per tick (thesis: 60 Hz)",
                default=60.0,
            ),
            "substeps": Int(1, 100, meaning="physics steps per tick (4: 240 Hz)", default=4),
            "start_time": Positive(
                None, "s", 'sim time of the first /clock (ROS treats time 0 as "unset")', default=1.0
            ),
            "lockstep_timeout": Positive(
                60.0,
                "s",
                "wall time; lockstep: no ur/cmd_vel for the tick within this -> zero command (counted, logged)",
                default=1.0,
            ),
            "wait_for_trial": Flag(
                "true (sim.launch): each tick also waits (up to lockstep_timeout) for the trial "
                "supervisor's verdict on trial/tick; the tick that ends the trial is the last one: no "
                "step, no tick, no /clock until ~reset (the next trial) or shutdown",
                default=False,
            ),
            "stale_command": Positive(
                5.0, "s", "sim time; free-run: a command older than this is replaced by zero", default=0.25
            ),
            "max_speed": SPEED(0.5, "commands faster than this (or NaN/inf) are replaced by zero"),
            "obstacles": Text(
                "blocking: the world's obstacles stop the arm (real physics); ghost: the robot passes "
                "through them and every overlap of a robot link with one is still published on ur/contacts "
                '(thesis 3.5; docs/architecture.md "Two protocols"). Goal cubes and the table are '
                "physical in both modes",
                ("blocking", "ghost"),
                default="blocking",
            ),
            "start_z": Either(
                Real(0.0, 0.0),
                Real(0.04, 0.8, "m"),
                unit="m",
                meaning="0, or 0.04..0.80: grasp-centre "
                "height at each trial's start, replacing the z of the world's robot.gripper_start (0: keep "
                'it). Thesis protocol: 0.04, finger tips 2 cm above the table ("just above the table", '
                "3.1)",
                default=0.0,
            ),
            "wait_for": List(
                Text(),
                meaning="latched topics that must publish once before the control ticks start: every "
                "node's readiness (sim.launch: /goals, /octomap/projected_map, and /ca/costmap, /sc/belief "
                "when CA, SC run). After a ~reset to another world they must publish again (same world: no "
                "wait)",
                default=[],
            ),
            "wait_timeout": Positive(
                3600.0,
                "s",
                "wall time; not all of them by then: the trial did not run "
                "(trial/not_run, this node exits 1; hybrid_sa.protocol.readiness: sim time stands "
                "still meanwhile)",
                default=60.0,
            ),
            "camera": Group(
                {
                    "start_frames": Int(
                        0, 100, meaning="frames rendered and published (latched) with the gripper parked", default=1
                    ),
                    "rate": Real(
                        0.0,
                        100.0,
                        "Hz",
                        "sim time; frames during the trial (0: none; one costs ~0.15 s wall)",
                        default=0.0,
                    ),
                    "map_ack": Text(
                        "lockstep, map:=live: the tick after a frame waits for its map's acknowledgement on this "
                        "topic (std_msgs/Header; sim.launch: /ca/map_taken when a CA runs), so the CA has the map "
                        "before any tick may use it however long the insertion takes (live_map.MapAcks); empty: no "
                        "wait",
                        default="",
                    ),
                    "map_timeout": Positive(
                        3600.0,
                        "s",
                        "wall time the tick after a frame waits for its map_ack at most; then "
                        "the tick goes on (the map is late: ca's max_map_age)",
                        default=30.0,
                    ),
                },
                meaning="the RGB-D camera",
            ),
            "arm": Group(
                {
                    "damping": Real(
                        0.0, 1.0, meaning="lambda_max of the damped least squares near singularities", default=0.05
                    ),
                    "singular_threshold": Real(0.0, 1.0, meaning="sigma_min below which damping sets in", default=0.05),
                    "position_gain": Real(
                        0.0, 1000.0, "1/s", "pull onto the integrated Cartesian reference", default=10.0
                    ),
                    "orientation_gain": Real(0.0, 1000.0, "1/s", "pull back to pointing down", default=10.0),
                    "max_reference_error": Real(
                        0.0, 0.5, "m", "the reference stays this close to a blocked gripper", default=0.02
                    ),
                    "joint_speed_fraction": Real(
                        0.0,
                        1.0,
                        meaning="fraction of the URDF joint speed limits (UR10: 2.16/2.16/3.15/3.2/3.2/3.2 rad/s)",
                        lo_open=True,
                        default=0.5,
                    ),
                    "finger_force": Real(
                        0.0, 1000.0, "N", "force of fingers b and c (finger a: twice, it faces both)", default=15.0
                    ),
                    "finger_speed": Positive(10.0, "m/s", "finger closing speed", default=0.1),
                    "finger_friction": Real(0.0, 10.0, meaning="lateral friction of the fingers", default=1.0),
                },
                meaning="the UR10 and its gripper",
            ),
            "objects": Group(
                {
                    "cube_mass": Positive(100.0, "kg", "mass of a goal cube", default=0.1),
                    "cube_friction": Real(0.0, 10.0, meaning="lateral friction of a cube", default=0.8),
                },
                meaning="the goal cubes",
            ),
            "pick": Group(
                {
                    "speed": Positive(2.0, "m/s", "autonomous approach, descent and lift", default=0.1),
                    "gain": Positive(100.0, "1/s", "proportional approach to each waypoint", default=4.0),
                    "tolerance": Positive(0.1, "m", "waypoint reached", default=0.003),
                    "lift": Real(
                        0.0, 1.0, "m", "lift after closing (success: the cube rose at least lift - 2 cm)", default=0.10
                    ),
                    "close_time": Real(0.0, 60.0, "s", "sim time of the fingers closing", default=1.0),
                    "phase_timeout": Positive(
                        600.0, "s", "sim time; a phase that does not reach its waypoint fails the pick", default=8.0
                    ),
                },
                meaning="the autonomous pick of a sc/pick request",
            ),
        },
        meaning="Simulated UR10 + gripper + RGB-D camera (scripts/ur_control; hybrid_sa.sim). Thesis 3.1.",
    ),
    "octomap": Group(
        {
            "frame_id": FRAME("world", "fixed frame of the tree and the map"),
            "resolution": Real(0.001, 1.0, "m", "voxel side (octomap_server: resolution)", default=0.01),
            "sensor_model": Group(
                {
                    "hit": Real(
                        0.5,
                        1.0,
                        meaning="P(occupied | beam ends in the voxel)",
                        lo_open=True,
                        hi_open=True,
                        default=0.7,
                    ),
                    "miss": Real(
                        0.0, 0.5, meaning="P(occupied | beam passes through)", lo_open=True, hi_open=True, default=0.4
                    ),
                    "min": Real(
                        0.0,
                        1.0,
                        meaning="lower clamping threshold of the log-odds",
                        lo_open=True,
                        hi_open=True,
                        default=0.12,
                    ),
                    "max": Real(
                        0.0,
                        1.0,
                        meaning="upper clamping threshold of the log-odds",
                        lo_open=True,
                        hi_open=True,
                        default=0.97,
                    ),
                    "max_range": Either(
                        Real(-1.0, -1.0),
                        Positive(None, "m"),
                        unit="m",
                        meaning="beams longer than this are cut there and only clear space (-1: no limit)",
                        default=3.5,
                    ),
                },
                meaning="octomap_server's defaults",
            ),
            "pointcloud_min_z": Real(
                None,
                None,
                "m",
                "world z; pass-through before insertion, lower end: drops the floor and the table's sides",
                default=-0.05,
            ),
            "pointcloud_max_z": Real(
                None,
                None,
                "m",
                "world z; pass-through before insertion, upper end (the table top is "
                "kept: its beams clear the space above it)",
                default=1.5,
            ),
            "occupancy_min_z": Real(
                None, None, "m", "world z; projection z-range, lower end: above the table top (z = 0)", default=0.02
            ),
            "occupancy_max_z": Real(
                None,
                None,
                "m",
                "world z; projection z-range, upper end: below the gripper parked for the first cloud (thesis 2.3.1)",
                default=0.5,
            ),
            "first_map_only": Flag("static map (thesis): only the first valid cloud; false: every cloud", default=True),
            "self_filter": Group(
                {
                    "enabled": Flag("remove the robot's own points before insertion", default=False),
                    "padding": Real(
                        0.0, 0.2, "m", "link shapes grown by this (robot_self_filter's default)", default=0.02
                    ),
                    "scale": Real(
                        1.0, 2.0, meaning="link shapes scaled by this (robot_self_filter's default)", default=1.0
                    ),
                },
                meaning="live map: the robot's own points (its URDF's link shapes, grown) are not marked, their beams "
                "still clear space (hybrid_sa.perception.self_filter)",
            ),
            "downsample": Flag("live map: one point per voxel (the centroid) before insertion", default=False),
            "crop": Group(
                {
                    "enabled": Flag(
                        "each cloud updates only the box; off: the whole tree (the static map's path, unchanged)",
                        default=False,
                    ),
                    "xy_min": List(
                        Real(None, None, "m"), 2, meaning="the box's lower (x, y), world", default=[0.10, -0.75]
                    ),
                    "xy_max": List(
                        Real(None, None, "m"), 2, meaning="the box's upper (x, y), world", default=[1.30, 0.75]
                    ),
                },
                meaning="live map (issue 33, 100 ms a cloud): each cloud updates only the box the costmap reads, its beams "
                "clipped to it (they clear inside it wherever they end); z: the voxel layers the projection counts "
                "(occupancy_min_z/max_z); x-y: every world's workspace (0.25..1.15, -0.60..0.60) grown by ca's "
                "inflation_radius 0.15, the farthest a cell can be and still give the gripper a cost. Lost: the "
                "tree (leaves, markers, .bt) holds only the box, the projected map is the box's extent, and the "
                "volumetric CA's arm check sees no voxel outside it",
            ),
            "save_path": Text("~save writes the tree here (.bt); empty: $ROS_HOME/octomap.bt", default=""),
            "publish_leaves": Flag(
                "the leaves in the occupancy z-range on octomap/leaves (x, y, z, size, occupied): the "
                "volumetric CA's 3D map (ca's ca_mode)",
                default=True,
            ),
            "publish_markers": Flag(
                "occupied voxels as a MarkerArray (rviz) on octomap/occupied_cells_vis_array", default=True
            ),
            "transform_timeout": Positive(
                60.0,
                "s",
                "wall time to wait per try for the camera -> frame_id transform (then retry, warning)",
                default=0.1,
            ),
        },
        meaning="OctoMap node (scripts/octomap): camera cloud -> OctoMap -> projected 2D map, as octomap_server.",
    ),
    "goal_detector": Group(
        {
            "tag_family": Text(
                "libapriltag family", ("tag36h11", "tag25h9", "tag16h5", "tagStandard41h12"), default="tag36h11"
            ),
            "standalone_tags": List(
                Group(
                    {
                        "id": Int(0, None, meaning="tag id"),
                        "size": Positive(1.0, "m", "side of the black square"),
                        "name": Text("goal id"),
                        "cube_size": Positive(1.0, "m", "this goal's cube side"),
                    },
                    optional=["cube_size"],
                ),
                min_length=1,
                meaning="the goals' tags (apriltag_ros's standalone_tags format: id, size = side of "
                "the black square [m], name = goal id, cube_size optional); order = order of "
                "the goals in /goals",
                default=[{"id": 0, "size": 0.056, "name": "box0"}, {"id": 1, "size": 0.056, "name": "box1"}],
            ),
            "cube_size": Positive(
                1.0, "m", "side of a goal cube (Goal.size); a tag entry may override it with cube_size", default=0.07
            ),
            "sticker_height": Real(
                0.0, 0.01, "m", "the tag sticker's height above the cube's top face (sim scene.py)", default=0.0005
            ),
            "pick_offset": Real(
                0.0,
                0.5,
                "m",
                "pick target = centre of the cube's top face raised by this (world.goal_target)",
                default=0.05,
            ),
            "gripper_orientation": List(
                Real(-1.0, 1.0),
                4,
                meaning="target orientation (x, y, z, w): the gripper pointing "
                "down as the sim holds it (robot.DOWN: x = -y, y = -x, z = -z of world)",
                default=[0.70710678, -0.70710678, 0.0, 0.0],
            ),
            "clear_margin": Real(
                0.0,
                0.1,
                "m",
                "added on each side of a cube to its /ca/clear square (side = cube + 2 margin)",
                default=0.03,
            ),
            "average_frames": Int(
                1, 1000, meaning="detections are averaged over the first N frames; ids missing then -> error", default=5
            ),
            "frame_timeout": Positive(
                60.0, "s", "wall time; ... or over the frames so far when no new one comes for this long", default=1.0
            ),
            "use_depth": Flag(
                "the tag's range from the registered depth image (else from the corners alone)", default=True
            ),
            "frame_id": FRAME("world", "frame of /goals and /ca/clear"),
            "detector": Group(
                {
                    "threads": Int(1, 64, meaning="libapriltag threads", default=1),
                    "decimate": Real(
                        1.0,
                        8.0,
                        meaning="image decimation; 1: full resolution (the tags are ~20 "
                        "px wide in the 640 x 480 image)",
                        default=1.0,
                    ),
                    "blur": Real(0.0, 10.0, meaning="Gaussian blur sigma", default=0.0),
                    "refine_edges": Flag("refine the quad edges", default=True),
                    "max_hamming": Int(0, 3, meaning="bit errors corrected", default=1),
                },
                meaning="libapriltag options (Debian apriltag module)",
            ),
        },
        meaning="Goal detector (scripts/goal_detector): AprilTags on the goal cubes -> /goals and /ca/clear. A cube's "
        "sticker covers its top face: 0.07 m cube, tag image 10 cells of 7 mm, black square 8 cells = 0.056 m; "
        "the worlds under config/worlds/ share these dimensions.",
    ),
    "trial_supervisor": Group(
        {
            "world": WORLD("sim1_central", "config/worlds/<world>.yaml: goal targets and collision bodies"),
            "goal": Text("the chosen goal of the trial", default="box0"),
            "switch_to": Text(
                "a goal id: the simulated user switches to it halfway (sim_input's switch_to), success is "
                "judged on it; empty: the chosen goal",
                default="",
            ),
            "success_radius": Positive(
                1.0, "m", "success when the gripper centre is this close to the goal's target", default=0.02
            ),
            "time_limit": Real(
                0.0,
                None,
                "s",
                "sim time; failure when not reached by then (thesis: 200 x 10 Hz); 0: none",
                default=20.0,
            ),
            "end_on_user_pick": Flag("true: user/pick ends the trial", default=False),
            "end_at_radius": Flag(
                "false: reaching success_radius ends nothing, only the user does (3.6.1)", default=True
            ),
            "pick_offset": Real(
                0.0, 0.5, "m", "target = centre of the cube's top face raised by this (world.goal_target)", default=0.05
            ),
            "direction_change_deg": Real(
                0.0,
                180.0,
                "deg",
                "a direction change of v_in: consecutive non-zero commands "
                "more than this apart (below the 45 deg between the MYO's eight directions)",
                default=30.0,
            ),
            "contact_gap": Real(
                0.0, 10.0, "s", "a pair's contacts closer than this in time are one collision episode", default=0.1
            ),
            "gripper_links": List(
                Text(),
                meaning="link-name parts that make a contact the gripper's, else the arm's",
                default=["gripper", "finger", "palm"],
            ),
            "stall_timeout": Positive(
                3600.0, "s", 'wall time; no tick for this long after the first one: end as "stalled"', default=30.0
            ),
            "results_dir": Text(
                "where <trial_name>.csv (time series) and <trial_name>.json go; empty: none", default=""
            ),
            "trial_name": Text("file stem; empty: <world>_<arch>_<input>_<goal>_<error_index>", default=""),
            "sim": Text("label", default=""),
            "arch": Text("label", default=""),
            "input": Text("label", default=""),
            "error_index": Int(-2, 2, meaning="label: i of eq. 3.4", default=0),
            "trials": Text(
                "several trials in one launch (the runner's --batch): \"goal:error_index goal:error_index "
                '..."; empty: the one trial of goal/error_index',
                default="",
            ),
            "user_node": Text(
                "the simulated user's node: its ~hold (std_srvs/SetBool) and ~start (hybrid_sa/StartTrial: "
                "goal, error, T)",
                default="/sim_input",
            ),
            "sim_reset": Text(
                "the simulator's reset service (hybrid_sa/ResetWorld); its reply's resume is the first tick "
                "after the reset, T",
                default="/ur_control/reset",
            ),
            "sc_reset": Text(
                "the SC's reset service (std_srvs/Trigger), called when it exists (architectures with SC)",
                default="/sc/reset",
            ),
            "provenance": Text(
                "a record file (run_experiments: results/<suite>/provenance/<id>.json); empty: collect one at start",
                default="",
            ),
            "launch": Text(
                "the launch and its arguments, for a record collected here (sim.launch sets it)", default=""
            ),
            "end_launch": Flag(
                'true: after the last trial, end the launch (SIGINT to its roslaunch: no "REQUIRED process '
                'has died" banner); false: only this node ends (tests: the graph runs on)',
                default=False,
            ),
            "status_file": Text(
                'JSON written at the end: {"ran", "problem", "trials"} (scripts/run_sim\'s exit status); empty: none',
                default="",
            ),
            "bag_dir": Text(
                "one bag per trial, <bag_dir>/<trial name>.bag (created where missing); empty: none", default=""
            ),
            "bag_topics": List(
                Text(),
                meaning="topics recorded into each trial's bag (+ trial/result); relative names "
                "(sim.launch remaps myo/*)",
                default=[
                    "tf",
                    "tf_static",
                    "joint_states",
                    "ur/gripper_pose",
                    "user/cmd_vel",
                    "sc/cmd_vel",
                    "sc/belief",
                    "ca/cmd_vel",
                    "ca/costmap",
                    "blend/cmd_vel",
                    "blend/weights",
                    "goals",
                    "octomap/projected_map",
                    "ur/contacts",
                    "camera/color/image_raw",
                    "camera/color/camera_info",
                    "user/pick",
                    "myo/imu",
                    "myo/gesture",
                    # each node's status codes (latched: a bag opens with every running node's current one)
                    *("%s/status" % node for node in STATUS_CODES),
                ],
            ),
            "input_frames": FRAMES(
                ["world", "base_link", ""],
                "accepted frame_ids of ur/gripper_pose and the recorded "
                "velocities; another is not recorded (rate-limited warning): the metrics are in world",
            ),
        },
        meaning="Trial supervisor (thesis 3.4: success radius, 20 s limit; scripts/trial_supervisor).",
        sections={
            "end_on_user_pick": "Human mode (thesis 3.6; sim.launch sets end_on_user_pick true, success_radius "
            "0.03 and time_limit 0 for input myo / keyboard): the user ends the trial with "
            "user/pick (std_msgs/Empty: the MYO's fist, the teleop's pick key), decided at "
            'the first tick at or after it: reason "user_pick", a success only when the '
            "gripper is within success_radius then. One trial per launch (no trials, no "
            "hold); its files never overwrite an earlier run's (<trial_name>-2, -3, ...).",
            "sim": "Labels copied into the TrialResult and the row of trials.csv (the launch passes them).",
            "user_node": "Between the trials of a launch the supervisor uses these services.",
            "provenance": "Provenance (hybrid_sa.protocol.provenance), written into every trial's JSON and "
            "beside the bag.",
            "end_launch": "Ending and recording (sim.launch sets them).",
        },
    ),
    "sim_input": Group(
        {
            "world": WORLD("sim1_central", "config/worlds/<world>.yaml, where the goal positions come from"),
            "goal": Text("goal id the user reaches for", default="box0"),
            "error_index": Int(
                -2, 2, meaning="i of eq. 3.4; positive turns the command counter-clockwise (+y side)", default=0
            ),
            "mode": Text("when the user re-aims", ("sim_once", "sim_tick", "sim_periodic"), default="sim_once"),
            "epsilon_deg": Real(
                0.0, 45.0, "deg", "epsilon of eq. 3.4 (thesis: 7 deg; eq. 3.3 bounds 2*epsilon)", default=7.0
            ),
            "speed": Real(
                0.0,
                2.0,
                "m/s",
                "base speed v_o of eq. 3.5-3.6; the thesis gives no value: 0.1 m/s covers the "
                "~0.56 m from the start to a cube in ~6 s of the 20 s limit",
                default=0.1,
            ),
            "period": Positive(
                600.0, "s", "sim time; sim_periodic: re-aim every period (sim3/sim4: 2 s, thesis 3.5)", default=2.0
            ),
            "switch_to": Text(
                "a goal id: halfway to `goal` (half its planar distance at the first tick) the user re-aims "
                "at this goal and keeps to it (issue 18); empty: no switch",
                default="",
            ),
            "z_control": Flag(
                "true: the user also controls z, aiming at the grasp target in 3D (eq. 3.6Z, thesis 3.6.2's "
                "users; hybrid_sa.inputs.sim_input); false: no z component (chapter 3's sims)",
                default=False,
            ),
            "pick_offset": Real(
                0.0,
                0.5,
                "m",
                "z_control: target = top face centre raised by this (as trial_supervisor's pick_offset)",
                default=0.05,
            ),
            "start_stamp": Real(
                0.0,
                None,
                "s",
                "sim time; ticks before it are not answered (the launch's trial; the next "
                "trials of a launch come through ~start, hybrid_sa/StartTrial)",
                default=0.0,
            ),
        },
        meaning="Simulated user (thesis 3.2, eq. 3.1-3.6; scripts/sim_input). The user aims from the gripper at the "
        "chosen goal's position in the table plane (ground truth from the world YAML, not the detector), adds "
        "the error i*epsilon and commands the base speed along it, no z component. One user/cmd_vel per "
        "ur/gripper_pose tick, stamped with the tick (lockstep). Input rates of the thesis, for the record: "
        "sim_once was published at 10 Hz (200 commands in 20 s) and sim_tick at 60 Hz (1200 commands). Here "
        "every tick carries the held or re-aimed command, which is the same command sequence at the 60 Hz "
        "control tick.",
    ),
    "keyboard_teleop": Group(
        {
            "speed": Real(
                0.0, 2.0, "m/s", "per axis (as the MYO's v_o; a diagonal is speed*sqrt(2) in the plane)", default=0.15
            ),
            "hold_time": Real(
                0.0,
                10.0,
                "s",
                "0: a key latches its axis until the opposite key steps it back (+v -> 0 -> "
                "-v) or stop; > 0: an axis returns to 0 this many seconds after its key was last pressed "
                "(hold the key)",
                default=0.0,
            ),
            "keys": Group(
                {
                    "+x": List(Text(), min_length=1, meaning="away from the robot", default=["w", "up"]),
                    "-x": List(Text(), min_length=1, meaning="towards the robot", default=["s", "down"]),
                    "+y": List(Text(), min_length=1, meaning="to the robot's left", default=["a", "left"]),
                    "-y": List(Text(), min_length=1, meaning="to the robot's right", default=["d", "right"]),
                    "+z": List(Text(), min_length=1, meaning="up", default=["r", "page_up"]),
                    "-z": List(Text(), min_length=1, meaning="down", default=["f", "page_down"]),
                    "pick": List(
                        Text(),
                        min_length=1,
                        meaning='user/pick (std_msgs/Empty): the user\'s "pick"/"done" (trial supervisor, SC)',
                        default=["p", "enter"],
                    ),
                    "stop": List(Text(), min_length=1, meaning="all axes to zero", default=["space", "x"]),
                    "quit": List(Text(), min_length=1, meaning="shuts the node down (Ctrl-C works too)", default=["q"]),
                },
                meaning="key names per action: letters, space, enter, up, down, left, right, page_up, page_down, ...",
            ),
            "tick_rate": TICK_RATE(60.0),
            "max_speed": SPEED(0.5, "a command above it (a misconfigured speed) is replaced by zero"),
        },
        meaning="Keyboard teleop (scripts/keyboard_teleop): a terminal's keys -> user/cmd_vel (base_link) and "
        "user/pick. Run it in a terminal of its own (rosrun hybrid_sa keyboard_teleop) or from sim.launch "
        'input:=keyboard (output="screen": it reads the launching terminal). Directions are those of a '
        "user standing behind the robot: up/w away from the robot (+x), left/a to its left (+y).",
    ),
    "myo_control": Group(
        {
            "threshold_deg": Real(0.0, 90.0, "deg", "gamma_t of eq. 3.10, per angle", default=15.0),
            "speed": Real(
                0.0, 2.0, "m/s", "v_o of eq. 3.10, per axis (a diagonal is v_o*sqrt(2) in the plane)", default=0.15
            ),
            "axis_map": List(
                Text(),
                3,
                meaning="the angle driving each of (x, y, z) of base_link (eq. 3.8-3.9): roll, "
                'pitch or yaw of q_arm (fixed axes x-y-z of the armband\'s reference frame), "-" in front '
                'flips the sign, "none" disables the axis. The default suits a user standing behind the '
                "robot, looking along +x: raising the arm (negative pitch) moves away from the robot, "
                "swinging it left (positive yaw) moves left (+y), rolling the forearm (positive roll) moves "
                "up",
                default=["-pitch", "yaw", "roll"],
            ),
            "planar": Flag("true: no z (the first MYO experiment, 3.6.1)", default=False),
            "start_active": Flag("control is on from the first orientation; a double tap toggles it", default=True),
            "stale_timeout": Positive(10.0, "s", "ROS time without an IMU message -> zero command", default=0.5),
            "tick_rate": TICK_RATE(60.0),
            "max_speed": SPEED(0.5, "a command above it (a misconfigured speed) is replaced by zero"),
            "imu_frames": List(
                Text(),
                min_length=1,
                meaning="accepted frame_ids of myo/imu (the armband's reference; "
                'imu_replay sends "myo"): another frame is another IMU, whose orientation axis_map does '
                "not describe",
                default=["myo", "myo_raw"],
            ),
        },
        meaning="MYO control node (thesis 3.3, eq. 3.7-3.11): orientation of the armband -> user/cmd_vel. Inputs: "
        "myo/imu (sensor_msgs/Imu, only .orientation is used) and myo/gesture (std_msgs/String, the pose name "
        "as ros_myo's myo_raw/myo_gest_str publishes it: REST, FIST, WAVE_IN, WAVE_OUT, FINGERS_SPREAD, "
        "THUMB_TO_PINKY, UNKNOWN; DOUBLE_TAP is accepted too, THUMB_TO_PINKY is the same firmware pose, the "
        "SDK's double tap). With ros_myo: remap myo/imu:=/myo_raw/myo_imu and "
        "myo/gesture:=/myo_raw/myo_gest_str.",
    ),
    "imu_replay": Group(
        {
            "file": Text("a recording: a path, or a name under config/recordings/ (.csv optional)", default="myo_demo"),
            "rate": Positive(100.0, meaning="playback speed: 2.0 plays twice as fast", default=1.0),
            "start_delay": Real(0.0, None, "s", "ROS time after the clock starts before the first sample", default=1.0),
            "loop": Flag("true: play again and again", default=False),
            "loop_pause": Real(0.0, None, "s", "between two plays when looping", default=1.0),
            "frame_id": FRAME("myo", "header.frame_id of the Imu messages"),
        },
        meaning="IMU replay (scripts/imu_replay): plays a CSV recording (format: src/hybrid_sa/inputs/imu_recording.py) "
        "on myo/imu and myo/gesture, as a MYO driver would, timed in ROS time (sim time in the graph).",
    ),
    "sim_operator": Group(
        {
            "profile": Text("config/operators/<profile>.yaml, or a path to a .yaml", default="steady"),
            "seed": Int(
                0, 2**31 - 1, meaning="seed of the operator's random draws (aim, misjudgement, tremor phase)", default=0
            ),
            "imu_rate": Real(1.0, 1000.0, "Hz", "IMU messages per second of ROS time (the MYO: 50 Hz)", default=50.0),
            "frame_id": FRAME("myo", "header.frame_id of the Imu messages"),
            "world": WORLD("myo1", "config/worlds/<world>.yaml: the scene it sees (goals, obstacles)"),
            "goal": Text("the goal id it reaches for", default="box0"),
            "planar": Flag("true: it commands no z (3.6.1)", default=False),
            "start_double_tap": Flag(
                "true: it double-taps first (for myo_control's start_active false)", default=False
            ),
            "neutral_rpy_deg": List(
                Real(-180.0, 180.0, "deg"),
                3,
                unit="deg",
                meaning="the armband's orientation at rest in its own reference frame (roll, pitch, yaw)",
                default=[0.0, 0.0, 30.0],
            ),
        },
        meaning="Simulated operator node (scripts/sim_operator; hybrid_sa.inputs.sim_operator): publishes myo/imu "
        "(sensor_msgs/Imu, orientation only) and myo/gesture (std_msgs/String) as a MYO driver would, from a "
        "model of a person watching the gripper (ur/gripper_pose) and the goal. sim.launch "
        "operator:=<profile>.",
    ),
    "study": Group(
        {
            "version": Int(1, None, meaning="the study folder format this runner writes"),
            "participant_pattern": Text("a regular expression a participant id must match"),
            "simulated_prefix": Text("ids starting with it run with the simulated operator"),
            "seed": Int(0, 2**31 - 1, meaning="the study's seed; with the id it gives each participant's"),
            "trials_per_goal": Int(1, 100, meaning="trials of each goal per architecture"),
            "operator_profiles": List(Text(), min_length=1, meaning="profiles of simulated participants, by number"),
            "min_trials_for_tests": Int(2, None, meaning="trials per group below which no test is run"),
            "wall_timeout": Positive(86400.0, "s", "a trial's launch is stopped after this long (wall)"),
            "parts": MapOf(
                Group(
                    {
                        "section": Text("the thesis's section"),
                        "world": WORLD,
                        "archs": List(Text(choices=ARCHS), min_length=1, meaning="architectures of the part"),
                        "goals": List(Text(), min_length=1, meaning="goal ids"),
                        "planar": Flag("the user commands no z"),
                        "end_at_radius": Flag("reaching the success radius ends the trial (else only the user)"),
                    }
                ),
                meaning="the parts of the study by number",
            ),
            "findings": List(
                Group(
                    {
                        "part": Either(Int(1, None), Text(choices=("all",)), meaning="the part it is about, or all"),
                        "claim": Text("the thesis's finding"),
                        "figure": Text("its figure"),
                        "measure": Text(
                            "the measure compared (hybrid_sa.campaigns.study_report.MEASURES)", STUDY_MEASURES
                        ),
                        "rule": Text(
                            "how the architecture's mean must compare (hybrid_sa.campaigns.study_report.RULES)",
                            STUDY_RULES,
                        ),
                        "arch": Text("the architecture it is about, or all", ARCHS + ("all",)),
                        "other": Text("the architecture it is compared with", ARCHS),
                        "goal": Text("only the trials of this goal"),
                        "tolerance": Real(0.0, 1.0, meaning="close: largest difference, a fraction of the larger mean"),
                        "by_construction": Group(
                            {
                                "outcome": Text("what the protocol makes inevitable", ("holds", "fails")),
                                "why": Text("how"),
                            },
                            meaning="the outcome the protocol makes inevitable",
                        ),
                        "note": Text("why the trials lack the measure"),
                    },
                    optional=("other", "goal", "tolerance", "by_construction", "note"),
                ),
                meaning="the findings of 3.6 compared with the data",
            ),
        }
    ),
    "visualization": Group(
        {
            "rate": Positive(
                1000.0, "Hz", "ROS time; markers and trail at most this often (driven by ur/gripper_pose)", default=20.0
            ),
            "arrow_seconds": Positive(
                60.0,
                "s",
                "an arrow ends where this long of its velocity would take the gripper (2 s: 0.1 m/s -> 20 cm)",
                default=2.0,
            ),
            "arrow_shaft": Positive(1.0, "m", "shaft diameter (head: twice as wide)", default=0.008),
            "stale": Positive(60.0, "s", "a velocity older than this (relative to the pose) is not drawn", default=0.5),
            "belief_size_gain": Real(
                0.0,
                10.0,
                meaning="a goal's cube grows by this fraction at p(g) = 1 (colour shows p(g) too)",
                default=0.5,
            ),
            "label_height": Positive(1.0, "m", "text size of the goal labels and velocity names", default=0.04),
            "frames": FRAMES(
                ["world", "base_link", ""],
                "accepted frame_ids of goals, gripper pose and velocities (others not drawn)",
            ),
            "goal_publishers": GOAL_PUBLISHERS(
                ["goal_detector", "play"], 'goals drawn only from these nodes (inspect.launch\'s rosbag is "play")'
            ),
            "velocities": List(
                Group(
                    {
                        "name": Text("arrow label"),
                        "topic": Text("TwistStamped topic"),
                        "color": List(Real(0.0, 1.0), 3, meaning="RGB"),
                    }
                ),
                meaning="one arrow per topic: name, topic (relative names; launch files remap v_out per "
                "architecture), color (RGB)",
                default=[
                    {"name": "v_in", "topic": "user/cmd_vel", "color": [1.0, 1.0, 1.0]},
                    {"name": "v_sc", "topic": "sc/cmd_vel", "color": [0.2, 0.8, 0.2]},
                    {"name": "v_ca", "topic": "ca/cmd_vel", "color": [1.0, 0.75, 0.0]},
                    {"name": "v_out", "topic": "ur/cmd_vel", "color": [0.9, 0.1, 0.6]},
                ],
            ),
            "trail": Group(
                {
                    "min_step": Real(0.0, 1.0, "m", "between trail points", default=0.003),
                    "max_points": Int(1, None, meaning="oldest points dropped beyond this", default=5000),
                    "jump": Positive(10.0, "m", "in one pose: a reset, the trail starts over", default=0.2),
                },
                meaning="the gripper's trail",
            ),
        },
        meaning="Visualization node (scripts/visualization): markers and the gripper trail for rviz "
        "(config/hybrid_sa.rviz). Inputs: goals, sc/belief, ur/gripper_pose, and the velocities below.",
    ),
}

# The nodes' schemas (config/<node>.yaml is generated from each); config/study.yaml is the study's, by hand.
NODES = tuple(name for name in SCHEMAS if name != "study")


def problems(name, params):
    """[(key, value, allowed)] of every problem of node `name`'s parameters."""
    return SCHEMAS[name].problems("", params)


def validate(name, params):
    """params when they fit the schema of `name`; ParameterError naming every problem otherwise."""
    found = problems(name, params)
    if found:
        raise ParameterError(
            "%s parameters: %s" % (name, "; ".join("%s = %r; allowed: %s" % problem for problem in found))
        )
    return params


def read(name, params):
    """Node `name`'s parameters (a dict, as merged from its YAML and the parameter server), validated, as the
    frozen Params the node reads (ParameterError as validate)."""
    return SCHEMAS[name].freeze(validate(name, params))


def defaults(name):
    """The defaults of node `name` as its YAML holds them (plain dicts and lists)."""
    return copy.deepcopy(SCHEMAS[name].defaults())

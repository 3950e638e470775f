"""Status codes (issue 32): why a node zeroes a command or refuses a message, as a number instead of log wording.

One IntEnum per node that zeroes or refuses things, modelled on moveit_servo's StatusCode: 0 is OK (no
warning), every other value a cause. A node's stage keeps a Status: per decision (a tick's command, a
cloud, a frame) the cause it noted, else OK; a refused message sets its code at once. The node publishes
each change on its `~status` (`/ca/status`, ...: hybrid_sa/NodeStatus, latched; hybrid_sa.ros.status); the in-process
engine reads none of it. The log lines stay and end with the code's name in brackets.

A change is a new (code, subject): the code, or what it is about (the rejected input's topic, the call
site's wording), not the values of each tick; so a cause that holds is published once, not every tick.
docs/architecture.md "Status codes" lists every code (STATUS_CODES; a unit test keeps them in step).
"""

import collections
import enum
import threading


class StatusCode(enum.IntEnum):
    """A node's codes: each member is (value, meaning); 0 is OK."""

    def __new__(cls, value, meaning):
        member = int.__new__(cls, value)
        member._value_ = value
        member.meaning = meaning
        return member


class CAStatus(StatusCode):
    """The CA node (hybrid_sa.ros.ca, hybrid_sa.ros.volumetric, hybrid_sa.ros.goal_aware)."""

    OK = 0, "v_ca is the sampler's choice (the input itself in free space)"
    NO_INPUT = 1, "no fresh user/cmd_vel within input_timeout of the tick: zero"
    INPUT_REJECTED = 2, "the input command is non-finite or above max_speed: zero"
    TICK_REJECTED = 3, "the tick's gripper pose is non-finite, or pose or command in a frame outside frames: zero"
    NO_MAP = 4, "no costmap yet (waiting for the map, the goals or their clear squares): zero, z too"
    STALE_MAP = 5, "the live map is older than max_map_age at the tick: zero"
    NO_3D_MAP = 6, "ca_mode volumetric: no usable 3D cost (no octomap/leaves yet, or no height in it): zero"
    ARM_MODEL_UNUSABLE = 7, "ca_mode volumetric: the arm cannot be approximated from robot_description: zero"
    NO_JOINT_STATE = 8, "ca_mode volumetric: no joint state with the arm's joints this tick: zero"
    GOAL_IN_VOLUME = 9, "ca_mode volumetric: a goal's grasp target lies in the inflated volume: zero"
    NO_SAFE_TRAJECTORY = 10, "no sampled trajectory is safe: the gripper stops (in the plane; volumetric: in 3D)"
    BELIEF_LATE = 11, "goal-aware: no sc/belief for the previous tick within belief_wait; the latest used"
    REFUSED_MAP = 12, "an octomap/projected_map or octomap/leaves that cannot be used: ignored"
    MAP_OUT_OF_ORDER = 13, "a live map captured before the newest one taken: ignored"
    REFUSED_GOALS = 14, "goals in a frame outside frames, non-finite, or larger than max_goal_size: ignored"
    REFUSED_CLEAR = 15, "a malformed ca/clear square, or one around no held goal: not applied"
    LETHAL_KEPT = 16, "lethal cells inside clear squares kept (an obstacle reaching beyond its goal's footprint)"
    REFUSED_SENDER = 17, "goals or ca/clear from a node not in goal_publishers: ignored"
    REFUSED_BELIEF = 18, "an sc/belief whose ids and probabilities differ in number: ignored"


class BlendStatus(StatusCode):
    """The blend node (hybrid_sa.ros.blend; its watchdog hybrid_sa.protocol.tick_protocol.BlendWatchdog)."""

    OK = 0, "v_out mixes v_sc and v_ca (eq. 2.29-2.32)"
    USER_PAUSED = 1, "no user/cmd_vel within user_timeout of the pose tick (a paused user): zero"
    INPUT_LATE = 2, "sc/cmd_vel or ca/cmd_vel missed the tick's timeout (the node dead?): zero"
    INPUT_DEAD = 3, "an input known dead (missed a tick, nothing since): zero at once, every tick"
    NO_CA_COMMAND = 4, "no fresh ca/cmd_vel with the tick's inputs (the CA dead?): zero"
    INPUT_FRAME_REJECTED = 5, "an input in a frame outside input_frames: zero"
    INPUT_REJECTED = 6, "an input non-finite or above max_speed: zero"


class SCStatus(StatusCode):
    """The SC node (hybrid_sa.ros.sc)."""

    OK = 0, "v_sc assists v_in towards the predicted goal"
    POSE_REJECTED = 1, "ur/gripper_pose non-finite or in a frame outside input_frames: v_sc zero"
    NO_INPUT = 2, "no fresh user/cmd_vel within input_timeout of the tick: v_sc zero"
    INPUT_FRAME_REJECTED = 3, "user/cmd_vel in a frame outside input_frames: zero, the held command dropped"
    INPUT_REJECTED = 4, "user/cmd_vel non-finite or above max_speed: zero, the held command dropped"
    NO_GOALS = 5, "no usable goals: v_sc = v_in"
    WEIGHTS_LATE = 6, "lockstep: no blend/weights for the previous tick within weights_wait; the latest used"
    REFUSED_WEIGHTS = 7, "blend/weights with w_sc outside [0, 1]: w_sc = 1 used"
    REFUSED_GOALS = 8, "goals in a frame outside input_frames, or goals rejected (duplicate id, no target, ...)"
    REFUSED_PICK = 9, "user/pick ignored (user_pick_enabled false, no goals, or picked already)"
    REFUSED_SENDER = 10, "goals from a node not in goal_publishers: ignored"


class URControlStatus(StatusCode):
    """The simulator node (hybrid_sa.ros.ur_control)."""

    OK = 0, "the tick's ur/cmd_vel was applied"
    COMMAND_REJECTED = 1, "ur/cmd_vel in a frame other than base_link/world, non-finite or above max_speed: zero"
    COMMAND_TIMEOUT = 2, "lockstep: no ur/cmd_vel for the tick within lockstep_timeout: zero, the next tick"
    NO_COMMAND = 3, "free-run: no ur/cmd_vel received yet: zero"
    STALE_COMMAND = 4, "free-run: the latest ur/cmd_vel is older than stale_command: zero"
    WRONG_STAMP = 5, "a ur/cmd_vel stamped with another tick than the one waited for: ignored"
    MAP_ACK_TIMEOUT = 6, "lockstep live map: no map ack for the last frame within map_timeout: the tick goes on"
    VERDICT_TIMEOUT = 7, "no trial/tick verdict within lockstep_timeout: the trial goes on"
    PICK_REFUSED = 8, "an sc/pick in a wrong frame or of an unknown goal: refused"
    NOT_RUN = 9, "the nodes it waits for did not answer within wait_timeout: no tick (trial/not_run)"


class OctomapStatus(StatusCode):
    """The OctoMap node (hybrid_sa.ros.octomap)."""

    OK = 0, "the last cloud was inserted (or, the static map made, is no longer needed)"
    MALFORMED_CLOUD = 1, "a cloud without float32 x, y, z or of the wrong size: dropped"
    EMPTY_CLOUD = 2, "no valid point in [pointcloud_min_z, pointcloud_max_z]: dropped"
    NO_SELF_FILTER = 3, "the self-filter lacks robot_description or a link's pose at the cloud's stamp: dropped"
    OUT_OF_ORDER_CLOUD = 4, "a cloud stamped before the view the map has: dropped"
    WAITING_FOR_TRANSFORM = 5, "no transform to frame_id at the cloud's stamp yet: kept, retried"
    PROCESS_FAILED = 6, "inserting the cloud raised: dropped"


class GoalDetectorStatus(StatusCode):
    """The goal detector node (hybrid_sa.ros.goal_detector)."""

    OK = 0, "frames averaged, or the goals published"
    BAD_FRAME = 1, "an image, CameraInfo or depth image that cannot be read: dropped"
    GOALS_MISSING = 2, "a configured tag not seen in the averaged frames: no goals, the next frames tried"
    WAITING_FOR_TRANSFORM = 3, "no camera transform at the frame's stamp yet: kept, retried"


class SimInputStatus(StatusCode):
    """The simulated user (hybrid_sa.ros.sim_input)."""

    OK = 0, "v_in is the simulated user's command"
    BAD_POSE = 1, "a non-finite ur/gripper_pose: zero"
    POSE_REJECTED = 2, "ur/gripper_pose in a frame other than base_link/world: zero"


class MyoStatus(StatusCode):
    """The MYO armband's input (hybrid_sa.ros.myo_control)."""

    OK = 0, "v_in from the armband's orientation"
    IMU_FRAME_REJECTED = 1, "myo/imu in a frame outside imu_frames: ignored"
    NO_ORIENTATION = 2, "myo/imu without an orientation (orientation_covariance[0] == -1): ignored"
    BAD_QUATERNION = 3, "myo/imu with an unusable (non-finite or zero) quaternion: ignored"
    STALE_IMU = 4, "no myo/imu within stale_timeout: zero"
    BAD_VELOCITY = 5, "the command is non-finite or above max_speed (check speed): zero"


class KeyboardStatus(StatusCode):
    """The keyboard's input (hybrid_sa.ros.keyboard_teleop)."""

    OK = 0, "v_in from the keys held"
    NO_TTY = 1, "stdin is not a terminal: zero"
    BAD_VELOCITY = 2, "the command is non-finite or above max_speed (check speed): zero"
    TERMINAL_CLOSED = 3, "the terminal closed: zero from then on (nobody can steer)"


STATUS_CODES = {
    "ca": CAStatus,
    "blend": BlendStatus,
    "sc": SCStatus,
    "ur_control": URControlStatus,
    "octomap": OctomapStatus,
    "goal_detector": GoalDetectorStatus,
    "sim_input": SimInputStatus,
    "myo_control": MyoStatus,
    "keyboard_teleop": KeyboardStatus,
}
"""Node name (sim.launch's; its status topic `/<name>/status`) -> its codes."""


Change = collections.namedtuple("Change", "code detail stamp")
"""One change of a Status: the code, its detail (text) and the stamp it came with (None: not a tick's)."""


class Status:
    """A node's current code, changed by decisions (note()/outcome(), then settle()) and events (set()).

    A decision settles on its outcome (a zero, a dropped cloud: the first one counts), else the last code
    noted during it (a warning: the gripper stops, a belief came late), else OK. Each change is kept in
    `changes` (the newest `kept`) for the node to publish, and `on_change()` is called (the node wakes its
    publisher; None in the in-process engine: nothing but an assignment happens there). Details are
    formatted (detail % args) only when the code changes. `clock()` stamps a change that brings none."""

    def __init__(self, codes, kept=64):
        self.codes = codes
        self.code, self.subject, self.detail, self.stamp = codes.OK, "", "", None
        self.changes = collections.deque(maxlen=kept)
        self.on_change = None
        self.clock = None
        self.lock = threading.Lock()
        self._noted = self._outcome = None

    def note(self, code, detail="", *args, subject=None):
        """A warning of the decision under way (the last noted counts, unless an outcome comes)."""
        self._noted = (code, detail, args, subject)

    def outcome(self, code, detail="", *args, subject=None):
        """The outcome of the decision under way (a zero, a drop); the first one counts."""
        if self._outcome is None:
            self._outcome = (code, detail, args, subject)

    def settle(self, stamp=None):
        """The decision is made: its outcome, else the last code noted, else OK."""
        decided = self._outcome or self._noted
        self._noted = self._outcome = None
        if decided is None:
            self._change(self.codes.OK, "", (), None, stamp)
        else:
            self._change(*decided, stamp)

    def set(self, code, detail="", *args, subject=None, stamp=None):
        """An event outside a decision (a refused message): its code from now on."""
        self._change(code, detail, args, subject, stamp)

    def _change(self, code, detail, args, subject, stamp):
        subject = detail if subject is None else subject
        if code == self.code and subject == self.subject:
            return False
        with self.lock:
            if code == self.code and subject == self.subject:
                return False
            text = (detail % args) if args else detail
            if stamp is None and self.clock is not None:
                stamp = self.clock()
            self.code, self.subject, self.detail, self.stamp = code, subject, text, stamp
            self.changes.append(Change(code, text, stamp))
        if self.on_change is not None:
            self.on_change()
        return True

    def take(self):
        """The changes not taken yet, oldest first."""
        out = []
        while True:
            try:
                out.append(self.changes.popleft())
            except IndexError:
                return out

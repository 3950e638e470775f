"""The in-process engine: sim.launch's lockstep trials in one process, through the nodes' own stage classes.

The graph is transport around stages (SimulatorStage, OctomapStage, GoalDetectorStage, SimInputStage,
SharedControlStage, CollisionAvoidanceStage, BlendStage, SupervisorStage); here the same stages are called
in the order in which a lockstep tick's messages flow, and each message is handed over as an object
instead of over TCP. What a launch runs and with which parameters is read by roslaunch's own loader from
sim.launch and its arguments (no process starts), so both engines see the same nodes, remaps and values.

Where the wire changes a value, the message is serialised and read back as a subscriber would: the
start-up messages (maps, goals, clear squares, camera frames and transforms; OccupancyGrid's resolution
is float32 on the wire). Tick messages are float64, int and string only and pass as they are.
The camera's pose comes from tf2's own BufferCore, as the perception nodes' tf2 buffers compute it.

Only what runs in lockstep without a person can run here: sim.launch with a simulated input (sim_*),
lockstep true. A trial whose perception gives no goals or no map does not run (an error, the reason named).
"""

import collections
import hashlib
import io
import logging
import os
import threading
import time

import rospy
import tf2_ros

from hybrid_sa.protocol.orders import ORDERED_KEYS, speed_order_problem, timeout_order_problem
from hybrid_sa.protocol.param_schema import ParameterError, read
from hybrid_sa.protocol.params import load_defaults, merge, package_dir
from hybrid_sa.protocol.readiness import DID_NOT_RUN, MEANING
from hybrid_sa.protocol.status import URControlStatus
from hybrid_sa.ros.blend import BlendStage
from hybrid_sa.ros.ca import CollisionAvoidanceStage
from hybrid_sa.ros.goal_detector import GoalDetectorStage
from hybrid_sa.ros.octomap import OctomapStage
from hybrid_sa.ros.sc import SharedControlStage
from hybrid_sa.ros.sensors import link_poses, transform_to_matrix
from hybrid_sa.ros.sim_input import SimInputStage
from hybrid_sa.ros.tick import keep_freed_heap
from hybrid_sa.ros.trial_supervisor import VELOCITIES, SupervisorStage, outcome_line
from hybrid_sa.ros.ur_control import NOT_TF_LINKS, SimulatorStage, robot_description

STAGED = (
    "ur_control",
    "octomap",
    "goal_detector",
    "sim_input",
    "sc",
    "ca",
    "blend",
    "trial_supervisor",
)  # the nodes it has stages for
REQUIRED = ("ur_control", "octomap", "goal_detector", "trial_supervisor")


class EngineUnsupported(ValueError):
    """What the in-process engine cannot run (free-run timing, a human's input, a launch of other nodes)."""


def roundtrip(msg):
    """msg as a subscriber receives it: serialised and read back."""
    buff = io.BytesIO()
    msg.serialize(buff)
    return type(msg)().deserialize(buff.getvalue())


class LaunchGraph:
    """The nodes, remaps and parameters of a launch file for given arguments, as roslaunch would start them."""

    def __init__(self, args, launch_file=None):
        import roslaunch.config
        import roslaunch.core
        import roslaunch.xmlloader

        path = launch_file or os.path.join(package_dir(), "launch", "sim.launch")
        config = roslaunch.config.ROSLaunchConfig()
        try:
            roslaunch.xmlloader.XmlLoader().load(path, config, argv=[path] + list(args), verbose=False)
        except roslaunch.core.RLException as e:
            raise ValueError(str(e)) from None
        self.nodes = {n.name: n for n in config.nodes}
        self.values = {k: v.value for k, v in config.params.items()}

    def private(self, node):
        """The parameters under /node/ as a nested dict."""
        out, prefix = {}, "/%s/" % node
        for key, value in self.values.items():
            if key.startswith(prefix):
                parts = key[len(prefix) :].split("/")
                d = out
                for part in parts[:-1]:
                    d = d.setdefault(part, {})
                d[parts[-1]] = value
        return out

    def params(self, node):
        """The node's validated parameters, its frozen Params (hybrid_sa.ros.params.node_params' rule)."""
        return read(node, merge(load_defaults(node), self.private(node)))

    def topic(self, node, name):
        """The absolute topic the node's relative `name` resolves to, with its remaps."""
        for source, target in self.nodes[node].remap_args:
            if source == name:
                return target if target.startswith("/") else "/" + target
        return "/" + name


def supported(graph):
    """The launch's validated parameters per node; EngineUnsupported unless it runs only nodes this engine has
    stages for, with a simulated user, in lockstep, on a map built once; ValueError for a bad parameter."""
    others = sorted(set(graph.nodes) - set(STAGED))
    if others:
        raise EngineUnsupported(
            "the in-process engine runs simulated users only; this launch also runs %s" % ", ".join(others)
        )
    missing = [n for n in REQUIRED + ("sim_input",) if n not in graph.nodes]
    if missing:
        raise EngineUnsupported("the in-process engine needs the nodes %s" % ", ".join(missing))
    if not graph.values.get("/lockstep", True):
        raise EngineUnsupported(
            "the in-process engine runs lockstep trials only (lockstep:=false is free-run timing, for a person)"
        )
    try:
        params = {node: graph.params(node) for node in graph.nodes}
    except ParameterError as e:
        raise ValueError("bad configuration: %s" % e) from None
    live = {
        "octomap/first_map_only": not params["octomap"].first_map_only,
        "ur_control/camera/rate": params["ur_control"].camera.rate > 0,
    }
    if "ca" in params:
        live["ca/first_map_only"] = not params["ca"].first_map_only
    if any(live.values()) and not all(live.values()):
        raise EngineUnsupported(
            "the in-process engine runs the static map (the thesis's: first frame only) or a live "
            "one (map:=live: frames during the trial, every one inserted and used); %s"
            % ", ".join(
                "%s %s" % (k, "asks for a live map" if v else "for a static one") for k, v in sorted(live.items())
            )
        )
    return params


def check_supported(args):
    """ValueError (a bad argument) or EngineUnsupported when these sim.launch arguments cannot run here."""
    supported(LaunchGraph(args))


class Trials:
    """One launch's trials (sim.launch arguments, including `trials` for a batch), run in this process;
    a trial running longer than wall_timeout [s] ends as an error ("wall time-out")."""

    def __init__(self, args, echo=False, wall_timeout=None):
        self.graph = g = LaunchGraph(args)
        self.p = supported(g)
        self.echo, self.wall_timeout = echo, wall_timeout
        self.check_orders()
        keep_freed_heap()
        never = lambda: False  # noqa: E731 (no wait here can be ended by a shutdown)
        self.sim = SimulatorStage(self.p["ur_control"])
        # markers reach no one here (no rviz): not drawn
        self.octomap = OctomapStage(self.p["octomap"].replace(publish_markers=False), robot_description)
        self.live = not self.p["octomap"].first_map_only  # map:=live: frames during the trial (supported())
        self.detector = GoalDetectorStage(self.p["goal_detector"])
        self.user = SimInputStage(self.p["sim_input"])
        self.sc = SharedControlStage(self.p["sc"], True, never) if "sc" in g.nodes else None
        # ca/costmap is for rviz and the simulator's start wait; here the CA's own costmap is checked instead
        self.ca = (
            CollisionAvoidanceStage(
                self.p["ca"], True, lambda _msg: None, robot_description=robot_description, stop=never
            )
            if "ca" in g.nodes
            else None
        )
        self.blend = BlendStage(self.p["blend"], True) if "blend" in g.nodes else None
        self.supervisor = SupervisorStage(self.p["trial_supervisor"])
        if self.live and len(self.supervisor.specs) > 1:  # runner.batches gives each its own launch
            raise EngineUnsupported(
                "map:=live runs one trial per launch: a reset keeps a live map as the last "
                "trial left it (its moving obstacles' cells)"
            )
        self.command_topic = g.topic("ur_control", "ur/cmd_vel")
        self.ca_input = g.topic("ca", "user/cmd_vel") if self.ca else None
        self.recorded = {name: g.topic("trial_supervisor", topic) for name, topic in VELOCITIES.items()}
        # the SC waits for blend/weights when it is told to and a blend publishes them (wait_for_weights auto)
        mode = self.p["sc"].wait_for_weights if self.sc else False
        self.weights_expected = mode is True or (mode == "auto" and self.blend is not None)

    def check_orders(self):
        """The cross-node timeout and speed orders the nodes check at start."""
        values = {}
        for key in ORDERED_KEYS:
            node, param = key.split("/")
            if node in self.p and param in self.p[node]:
                values[key] = getattr(self.p[node], param)
        problem = timeout_order_problem(values) or speed_order_problem(values)
        if problem:
            raise ValueError("bad configuration: %s" % problem)

    # --- trial start (ur_control's start_trial with the perception nodes' first frame) ---------------
    def perceive(self):
        """The first frame with the gripper parked: the map, the goals and clear squares, the costmap and the
        SC's goals. The reason when the trial cannot run (no goals, no map), else None."""
        sim, t = self.sim, self.sim.time
        sim.park()
        self.tf = tf = tf2_ros.BufferCore(rospy.Duration(10.0))
        for transform in sim.static_transforms():
            tf.set_transform_static(roundtrip(transform), "ur_control")
        decided, projected = None, None
        for _ in range(int(self.p["ur_control"].camera.start_frames)):
            image, depth, info, cloud = (roundtrip(m) for m in sim.camera(t))
            if projected is None:
                camera = self.camera_pose(tf, self.p["octomap"].frame_id, cloud.header)
                projected = (
                    self.octomap.process(cloud, *camera, self.link_poses(t))
                    if self.live
                    else perceived_map(self.octomap, cloud, camera)
                )
            if decided is None:
                frame = self.detector.read_frame(image, info, depth if self.p["goal_detector"].use_depth else None)
                camera = self.camera_pose(tf, self.p["goal_detector"].frame_id, image.header)
                if self.detector.add_frame(frame, *camera):
                    decided = self.detector.finish(image.header.stamp)
        if decided is None:  # frame_timeout: the detector decides over the frames it has
            decided = self.detector.finish(image.header.stamp)
        if decided is None:
            return self.not_run("/goals")
        if projected is None:
            return self.not_run("/octomap/projected_map")
        goals, clears = (roundtrip(decided[0]), [roundtrip(c) for c in decided[1]])
        grid, leaves, _markers = projected
        if self.ca is not None:
            self.ca.on_goals(goals)
            for clear in clears:
                self.ca.on_clear(clear, "/goal_detector")
            if leaves is not None and self.ca.volumetric is not None:
                self.ca.volumetric.on_leaves(roundtrip(leaves))
            self.ca.on_map(roundtrip(grid))
            if self.ca.costmap is None:
                return self.not_run("/ca/costmap")
        if self.sc is not None:
            ready = self.sc.set_goals(goals)
            if ready is None:
                return self.not_run("/sc/belief")
            self.announce(ready)
        return None

    def not_run(self, missing):
        """Why the trials did not run: perception is complete after the first frame here or never (the graph
        waits for it up to wait_timeout), hence no wall-clock limit in the reason."""
        return "%s: perception failed at the first frame: %s: %s" % (DID_NOT_RUN, missing, MEANING[missing])

    def camera_pose(self, tf, target, header):
        return transform_to_matrix(tf.lookup_transform_core(target, header.frame_id, header.stamp))

    def announce(self, belief):
        """The SC's belief reaches its subscribers: the goal-aware CA and the supervisor."""
        if self.ca is not None and self.ca.goal_aware is not None:
            self.ca.goal_aware.on_belief(belief)
        self.supervisor.belief(belief)

    # --- one tick -----------------------------------------------------------------------------------
    def tick(self):
        """One lockstep tick; True when it ends the trial (the simulator then stands at it)."""
        sim = self.sim
        t = sim.time
        pose = sim.pose(t)
        msgs, picks = {"/ur/gripper_pose": pose}, []
        joint_state = (
            sim.joint_state(t) if self.ca and self.ca.volumetric and self.p["ca"].volumetric.arm_check else None
        )
        contacts = sim.contacts(t)
        if self.blend is not None:
            self.blend.watchdog.on_pose_tick(t)
        cmd = self.user.tick(t, pose)
        if cmd is not None:
            msgs["/user/cmd_vel"] = cmd
            if self.sc is not None:
                v_sc, belief, pick = self.sc.tick(t, pose, cmd, self.weights_expected)
                msgs["/sc/cmd_vel"] = v_sc
                self.announce(belief)
                if pick is not None:  # ur_control serves it between ticks: after this tick's step
                    picks.append(pick)
            if self.ca is not None and self.ca_input in msgs:
                msgs["/ca/cmd_vel"] = self.ca.tick(t, pose, msgs[self.ca_input], joint_state)
            if self.blend is not None and "/sc/cmd_vel" in msgs and "/ca/cmd_vel" in msgs:
                for topic in ("/sc/cmd_vel", "/ca/cmd_vel", "/user/cmd_vel"):
                    self.blend.on_input(topic[1:], t)
                out = self.blend.tick(t, msgs["/sc/cmd_vel"], msgs["/ca/cmd_vel"], cmd)
                if out is not None:
                    msgs["/blend/cmd_vel"], weights = out
                    self.sc.weights.add(t, weights)
                    self.supervisor.weights(weights)
        supervisor = self.supervisor
        for contact in contacts:
            supervisor.contact(contact)
        for name, topic in self.recorded.items():
            if topic in msgs:
                supervisor.velocity(msgs[topic], name)
        if supervisor.pose(pose):
            return True
        command = msgs.get(self.command_topic)
        if command is None:  # the graph would wait lockstep_timeout, then step with zero
            sim.zeroed.zero(URControlStatus.COMMAND_TIMEOUT, "no ur/cmd_vel for tick", "tick %.4f", t.to_sec())
            v = [0.0, 0.0, 0.0]
        else:
            v = sim.velocity(command)
        _result, frame_due = sim.step(t, v)
        if frame_due and self.live:
            self.live_frame()
        for pick in picks:
            problem = sim.pick(pick)
            if problem:
                rospy.logwarn("ur_control: pick of %r refused: %s", pick.goal_id, problem)
        return False

    def live_frame(self):
        """map:=live: a frame at the new sim time inserted with the links' poses, its map offered to the CA (which
        uses it from capture + map_latency), as the graph's octomap node publishes it."""
        sim, t = self.sim, self.sim.time
        _image, _depth, _info, cloud = (roundtrip(m) for m in sim.camera(t))
        camera = self.camera_pose(self.tf, self.p["octomap"].frame_id, cloud.header)
        out = self.octomap.process(cloud, *camera, self.link_poses(t))
        if out is not None and self.ca is not None:
            grid, leaves, _markers = out
            if leaves is not None and self.ca.volumetric is not None:
                self.ca.volumetric.on_leaves(roundtrip(leaves))
            self.ca.on_map(roundtrip(grid))

    def link_poses(self, t):
        """{link: 4x4} at sim time t, as the octomap node reads them from tf (the self-filter's input)."""
        return link_poses(roundtrip(self.sim.link_transforms(t)), NOT_TF_LINKS)

    # --- the launch's trials ---------------------------------------------------------------------------
    def run(self):
        """Runs every trial of the launch; [(file stem, TrialResult)] of those that ran, and the reason
        (None when all ran) why the rest did not."""
        problem = self.perceive()
        if problem:
            return [], problem
        sim, supervisor = self.sim, self.supervisor
        sim.begin(True)
        results = []
        while True:
            msg, name, ticks, timing, last = supervisor.finish(self.ticks())
            supervisor.ended(name, msg)
            results.append((name, msg))
            if self.echo:
                print(outcome_line(name, msg, ticks, timing["ticking_wall_s"]), flush=True)
            if last:
                return results, None
            self.next_trial()

    def ticks(self):
        """Ticks until the trial ends: None, or why it could not end normally (the wall time-out)."""
        deadline = time.monotonic() + self.wall_timeout if self.wall_timeout else None
        n = 0
        while not self.tick():
            n += 1
            if deadline is not None and n % 64 == 0 and time.monotonic() > deadline:
                return "wall time-out after %.0f s" % self.wall_timeout
        return None

    def next_trial(self):
        """As the supervisor's switch: the user held, the world reset (ur_control's reset: same world), the
        belief reset, the next record and user from the tick after the last."""
        _, goal, error = self.supervisor.specs[self.supervisor.index + 1]
        self.user.hold(True)
        sim = self.sim
        sim.time = sim.next_tick(sim.time)  # ur_control's pause at the deciding tick
        # the frames the graph renders now reach no one but rviz and bags: the map and the goals are kept
        # (first_map_only), and no frame is taken during a trial (camera rate 0: supported())
        sim.reset("", None, rendered=False)
        sim.park()
        sim.begin(True)
        if self.sc is not None:
            self.sc.reset()
        self.supervisor.next_trial(sim.time.to_sec())
        pending, problem = self.user.start_trial(goal, error, sim.time.to_sec())
        if problem:
            raise ValueError("sim_input/start: %s" % problem)

    def close(self):
        self.sim.sim.close()


_maps = collections.OrderedDict()  # perceived_map's memo: digest -> the stage's output
MAPS_KEPT = 16  # a sweep point's worlds x map settings, with room for the next point's


def perceived_map(stage, cloud, camera):
    """OctomapStage.process of the first cloud, memoised in this process on everything it reads (the cloud's
    bytes and header, the camera pose, the stage's parameters): an insert is ~1 s at 1 cm, and a sweep runs
    the same world's first cloud with the same map settings in many launches. OctoMap's insert is
    deterministic, so a repeated input gives the same map; the stage is fresh per launch (one cloud each)."""
    h = hashlib.sha1(bytes(cloud.data))
    h.update(
        repr(
            (
                cloud.header.frame_id,
                cloud.header.stamp.to_nsec(),
                cloud.height,
                cloud.width,
                cloud.point_step,
                cloud.row_step,
                cloud.is_bigendian,
                [(f.name, f.offset, f.datatype, f.count) for f in cloud.fields],
                sorted(stage.params.as_dict().items(), key=str),
            )
        ).encode()
    )
    for a in camera:
        h.update(repr(a.tolist()).encode())
    key = h.hexdigest()
    if key in _maps:
        _maps.move_to_end(key)
        stage.have_map = True
        return _maps[key]
    out = stage.process(cloud, *camera)
    if out is not None:
        _maps[key] = out
        while len(_maps) > MAPS_KEPT:
            _maps.popitem(last=False)
    return out


LOGGERS = ("rosout",)  # rospy.loginfo & co. without a node
_lock = threading.Lock()  # PyBullet's DIRECT client, the stages' logs: one launch at a time per process


def run_launch(args, echo=False, wall_timeout=None, log=None):
    """Runs a launch's trials in this process: ([(file stem, TrialResult)], reason the rest did not run or None,
    wall seconds). ValueError (EngineUnsupported) when the arguments or what they start cannot run here.
    log: a text file for what the stages log (rospy's loggers; without it they go where rospy sends them)."""
    start = time.monotonic()
    handler = logging.StreamHandler(log) if log is not None else None
    with _lock:
        if handler is not None:
            handler.setFormatter(logging.Formatter("[%(levelname)s] %(message)s"))
            for name in LOGGERS:
                logging.getLogger(name).addHandler(handler)
        try:
            trials = Trials(args, echo=echo, wall_timeout=wall_timeout)
            try:
                results, problem = trials.run()
            finally:
                trials.close()
        finally:
            if handler is not None:
                for name in LOGGERS:
                    logging.getLogger(name).removeHandler(handler)
    return results, problem, time.monotonic() - start

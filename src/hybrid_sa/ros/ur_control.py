"""UR_Control (thesis Fig. 2.4) on the simulated UR10: owns the PyBullet world and sim time.

Per control tick it publishes ur/gripper_pose (first: it starts the chain), /clock, joint_states, tf
and ur/contacts stamped with the tick, then steps the physics with that tick's ur/cmd_vel (lockstep:
waits for it, hybrid_sa.protocol.tick_protocol.LockstepGate; free-run: the latest at the tick's wall-clock
end). With wait_for_trial it also waits for the trial supervisor's verdict and stops at the tick that
ends the trial until ~reset (hybrid_sa/ResetWorld, whose reply carries the first tick after it).
No tick before every node has its inputs (wait_for). Protocol and timeouts: docs/architecture.md;
parameters: config/ur_control.yaml.
"""

import collections
import threading
import time

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import Point, PoseStamped, TransformStamped, TwistStamped
from rosgraph_msgs.msg import Clock
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import CameraInfo, Image, JointState, PointCloud2
from std_msgs.msg import Header, String
from std_srvs.srv import Trigger, TriggerResponse
from tf2_msgs.msg import TFMessage

from hybrid_sa.msg import Contact, PickRequest, PickResult, TickTiming, TrialTick
from hybrid_sa.perception.live_map import MapAcks, frame_due, frame_ticks
from hybrid_sa.protocol.readiness import not_run_reason
from hybrid_sa.protocol.status import Status
from hybrid_sa.protocol.status import URControlStatus as UR
from hybrid_sa.protocol.tick_protocol import LockstepGate, RequestQueue, Verdicts, seconds
from hybrid_sa.protocol.validation import frame_problem, velocity_problem
from hybrid_sa.ros.conversions import make_pose_stamped, pose_to_position, twist_to_array
from hybrid_sa.ros.log import ZeroedCommands, warn_status
from hybrid_sa.ros.params import check_speed_order, check_timeout_order, exit_on_bad_configuration, node_params
from hybrid_sa.ros.sensors import array_to_image, xyz_to_cloud
from hybrid_sa.ros.status import StatusPublisher
from hybrid_sa.ros.tick import lockstep_enabled, quiet_at_shutdown, tick_publisher, tick_subscriber
from hybrid_sa.sim.camera import LINK_TO_OPTICAL
from hybrid_sa.sim.robot import cmeel_share, robot_urdf
from hybrid_sa.sim.simulation import Simulation
from hybrid_sa.sim.world_check import inspect_simulation
from hybrid_sa.srv import ResetWorld, ResetWorldResponse

WORLD_FRAME, BASE_FRAME = "world", "base_link"
CAMERA_LINK, OPTICAL_FRAME = "camera_link", "camera_color_optical_frame"
NOT_TF_LINKS = ("world", "base_link", "base")  # root frames, and the UR 'base' alias
SERVED_WHILE_WAITING = ("reset", "render")
COMMAND_FRAMES = ("", BASE_FRAME, WORLD_FRAME)  # base_link == world
NOT_RUN_GRACE = 10.0  # [s wall] for the supervisor to end the launch after trial/not_run
TIMED_TICKS = 120  # pose publish times kept for ur/tick_timing (2 s at 60 Hz)


class SimulatorStage:
    """The simulator's logic without its transport: the world, sim time, what a tick publishes, the command's
    checks and the physics step; called by the node and by the in-process engine (hybrid_sa.ros.inproc)
    alike. Sim time is a rospy.Time (integer nanoseconds: the graph's stamps). `status` (URControlStatus): the
    node settles it per tick."""

    def __init__(self, params, gui=False):
        self.params = params
        self.dt = 1.0 / params.tick_rate
        self.period = rospy.Duration.from_sec(self.dt)
        self.sim = Simulation(params.world, params, gui=gui)
        self.time = rospy.Time.from_sec(params.start_time)
        self.ticks = 0
        self.status = Status(UR)
        self.zeroed = ZeroedCommands("ur_control", self.status)

    def next_tick(self, t):
        return t + self.period

    def pose(self, t):
        position, quaternion = self.sim.gripper_pose()
        return make_pose_stamped(position, quaternion, t, BASE_FRAME)

    def joint_state(self, t):
        names, positions, velocities = self.sim.robot.joint_states()
        js = JointState(name=list(names), position=positions, velocity=velocities)
        js.header.stamp = t
        return js

    def link_transforms(self, t):
        robot = self.sim.robot
        links = [link for link, name in robot.link_names.items() if name not in NOT_TF_LINKS]
        return TFMessage(
            [
                _transform(t, BASE_FRAME, robot.link_names[link], position, quaternion)
                for link, (position, quaternion) in zip(links, robot.link_poses(links))
            ]
        )

    def contacts(self, t):
        out = []
        for link, body, point in self.sim.contacts():
            c = Contact(body_a=link, body_b=body, position=Point(*point))
            c.header.stamp, c.header.frame_id = t, WORLD_FRAME
            out.append(c)
        return out

    def velocity(self, msg):
        """The gripper velocity of a ur/cmd_vel, zero (logged) when its frame or speed is wrong."""
        v = twist_to_array(msg)
        problem = frame_problem(msg.header.frame_id, COMMAND_FRAMES) or velocity_problem(v, self.params.max_speed)
        if problem:
            self.zeroed.zero(UR.COMMAND_REJECTED, "rejected ur/cmd_vel", "%s", problem)
            return np.zeros(3)
        return v

    def pick(self, msg):
        """Starts the pick of a sc/pick PickRequest; why it is refused, or None."""
        return frame_problem(msg.header.frame_id, COMMAND_FRAMES) or self.sim.start_pick(
            msg.goal_id, pose_to_position(msg.target)
        )

    def step(self, t, v):
        """Physics of tick t with velocity v; (pick result (goal id, success, message) or None, whether a
        camera frame is due). Sim time moves to the next tick."""
        self.sim.tick(v)
        result = self.sim.pick_result()
        self.ticks += 1
        rate = self.params.camera.rate
        due = rate > 0 and frame_due(self.ticks, frame_ticks(rate, self.params.tick_rate))
        self.time = self.next_tick(t)
        return result, due

    def static_transforms(self):
        t = self.time
        link_pos, link_quat = self.sim.camera.link_pose()
        return [
            _transform(t, WORLD_FRAME, BASE_FRAME, np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0])),
            # The URDF's fixed "base" link (UR controller base), so rviz's RobotModel finds every link.
            _transform(t, BASE_FRAME, "base", np.zeros(3), Rotation.from_euler("z", -np.pi).as_quat()),
            _transform(t, WORLD_FRAME, CAMERA_LINK, link_pos, link_quat),
            _transform(t, CAMERA_LINK, OPTICAL_FRAME, np.zeros(3), Rotation.from_matrix(LINK_TO_OPTICAL).as_quat()),
        ]

    def camera(self, t):
        """(colour Image, depth Image, CameraInfo, PointCloud2) of one rendered frame stamped t."""
        rgb, depth, points = self.sim.render()
        h, w = depth.shape
        k = self.sim.camera.K
        info = CameraInfo(
            height=h,
            width=w,
            distortion_model="plumb_bob",
            D=[0.0] * 5,
            K=k.ravel().tolist(),
            R=np.eye(3).ravel().tolist(),
            P=np.hstack([k, np.zeros((3, 1))]).ravel().tolist(),
        )
        info.header.stamp, info.header.frame_id = t, OPTICAL_FRAME
        return (
            array_to_image(rgb, "rgb8", t, OPTICAL_FRAME),
            array_to_image(depth, "32FC1", t, OPTICAL_FRAME),
            info,
            xyz_to_cloud(points, t, OPTICAL_FRAME),
        )

    def park(self):
        """Trial start (thesis 2.3.1): the gripper above the costmap's z-range while the first frames are taken."""
        self.sim.place(self.sim.world["robot"]["park"])

    def begin(self, lockstep):
        """Trial start, after the first frames: the gripper at its start."""
        self.sim.place(self.sim.start_position())
        rospy.loginfo(
            "ur_control: world %s, gripper at %s, %s; ticks start at %.3f",
            self.sim.world["name"],
            np.round(self.sim.gripper_pose()[0], 3),
            "lockstep" if lockstep else "free-run",
            self.time.to_sec(),
        )

    def reset(self, world, abandoned, rendered=True):
        """The world reloaded (world: a name or path, empty: the same); abandoned: the tick published but not
        stepped (None between ticks), after which ticks resume; rendered=False: no camera frame will be taken
        of this world (the robot is loaded without its visual meshes). Whether the world changed."""
        if abandoned is not None:
            self.time = self.next_tick(abandoned)
        changed = bool(world) and world != self.sim.world["name"]
        self.sim.load(world if changed else self.sim.world, visuals=rendered or changed)
        return changed


class URControlNode:
    def __init__(self):
        self.params = node_params("ur_control")
        check_timeout_order("ur_control", self.params, ("sc", "blend"))
        check_speed_order("ur_control", self.params)
        self.lockstep = lockstep_enabled()
        try:  # a malformed world file, a start out of reach; then the world as a scene (world_check)
            self.stage = SimulatorStage(self.params, gui=bool(self.params.gui))
        except ValueError as e:
            exit_on_bad_configuration(str(e))
        self.sim = self.stage.sim
        fit = inspect_simulation(self.sim, self.params.world)  # for roslaunch without run_sim: exit 2
        if fit.errors:
            exit_on_bad_configuration(fit.problem_text())
        for warning in fit.warnings:
            rospy.logwarn("ur_control: world %s: %s", self.params.world, warning)
        rospy.set_param("robot_description", robot_description())
        self.verdict_timeouts = 0
        self.zeroed = self.stage.zeroed
        self.status = StatusPublisher("ur_control", self.stage.status)

        self.clock_pub = tick_publisher("/clock", Clock)
        self.pose_pub = tick_publisher("ur/gripper_pose", PoseStamped)
        self.joint_pub = tick_publisher("joint_states", JointState)
        self.contact_pub = tick_publisher("ur/contacts", Contact)
        self.tf_pub = tick_publisher("/tf", TFMessage)
        self.timing_pub = rospy.Publisher("ur/tick_timing", TickTiming, queue_size=100)
        self.pose_wall = collections.OrderedDict()  # tick stamp -> perf_counter before its pose went out
        self.latencies = []  # (stamp, s) measured since the loop last published them
        self.pick_pub = rospy.Publisher("ur/pick_result", PickResult, queue_size=10, latch=True)
        self.image_pub = rospy.Publisher("camera/color/image_raw", Image, queue_size=2, latch=True)
        self.depth_pub = rospy.Publisher("camera/depth/image_raw", Image, queue_size=2, latch=True)
        self.info_pub = rospy.Publisher("camera/color/camera_info", CameraInfo, queue_size=2, latch=True)
        self.cloud_pub = rospy.Publisher("camera/depth/points", PointCloud2, queue_size=2, latch=True)
        self.tf_static = tf2_ros.StaticTransformBroadcaster()
        self.links_stamp, self.links_listeners = None, 0  # the links' last tf: its stamp, and who listened

        self.cond = threading.Condition()
        timeout = self.params.lockstep_timeout
        self.gate = LockstepGate(self.lockstep, timeout, self.cond, stop=rospy.is_shutdown)
        self.requests = RequestQueue(self.cond)
        self.verdicts = Verdicts(timeout, self.cond, stop=rospy.is_shutdown)
        ack = self.params.camera.map_ack
        self.map_acks = (
            MapAcks(self.params.camera.map_timeout, self.cond, stop=rospy.is_shutdown)
            if ack and self.lockstep and self.params.camera.rate > 0
            else None
        )
        if self.map_acks is not None:
            rospy.Subscriber(ack, Header, lambda m: self.map_acks.ack(m.stamp.to_sec()), queue_size=10)
        self.wait_counts = {}
        self.paused = False  # the trial ended: no tick until ~reset
        self.trial_sub = (
            tick_subscriber("trial/tick", TrialTick, self.on_verdict, queue_size=10)
            if self.params.wait_for_trial
            else None
        )
        self.cmd_sub = rospy.Subscriber("ur/cmd_vel", TwistStamped, self.on_cmd, queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("sc/pick", PickRequest, lambda m: self._request("pick", m, wait=False))
        self.wait_subs = [rospy.Subscriber(t, rospy.AnyMsg, self._on_waited, t) for t in self.params.wait_for]
        rospy.Service("~reset", ResetWorld, self.on_reset)
        rospy.Service("~render", Trigger, self.on_render)
        rospy.on_shutdown(self._summary)

    # -- callbacks (rospy threads): hand everything touching the physics to the loop
    def on_cmd(self, msg):
        received = time.perf_counter()
        with self.cond:
            sent = self.pose_wall.pop(msg.header.stamp, None)
            if sent is not None:
                self.latencies.append((msg.header.stamp, received - sent))
            if not self.gate.offer(msg.header.stamp, msg):
                awaiting = self.gate.awaiting
                warn_status(
                    self.stage.status,
                    UR.WRONG_STAMP,
                    "ur_wrong_stamp",
                    "ur_control: ignored ur/cmd_vel stamped %.4f (waiting for %s; %d so far)",
                    msg.header.stamp.to_sec(),
                    "%.4f" % awaiting.to_sec() if awaiting else "none",
                    self.gate.wrong_stamps,
                )

    def on_verdict(self, msg):
        self.verdicts.add(msg.header.stamp, msg.ended)

    def _on_waited(self, _msg, topic):
        with self.cond:
            self.wait_counts[topic] = self.wait_counts.get(topic, 0) + 1
            self.cond.notify_all()

    def on_reset(self, req):
        ok, message, *resume = self._request("reset", req.world)
        return ResetWorldResponse(success=ok, message=message, resume=resume[0] if resume else rospy.Time())

    def on_render(self, _req):
        ok, message = self._request("render", None)
        return TriggerResponse(success=ok, message=message)

    def _request(self, kind, argument, wait=True):
        request = self.requests.put(kind, argument)
        if not wait:
            return None
        while not request.done.wait(0.5):
            if rospy.is_shutdown():
                return False, "shutting down"
        return request.result

    # -- the loop
    def spin(self):
        self.start_trial(wait=True)
        self.next_wall = time.monotonic()
        while not rospy.is_shutdown():
            with quiet_at_shutdown():
                self.serve_requests()
                self.tick()

    @property
    def time(self):
        return self.stage.time

    @time.setter
    def time(self, value):
        self.stage.time = value

    def tick(self):
        t = self.time
        if self.map_acks is not None and not self.map_acks.wait():
            warn_status(
                self.stage.status,
                UR.MAP_ACK_TIMEOUT,
                "ur_map_ack",
                "ur_control: no %s for the frame before tick %.4f within %.1f s: going on (%d so far)",
                self.params.camera.map_ack,
                t.to_sec(),
                self.params.camera.map_timeout,
                self.map_acks.timeouts,
                how="note",
            )
        self.gate.open(t)
        self.publish_state(t)
        v = self.wait_command(t)
        if v is None:
            return  # reset during the wait: the world restarts at self.time
        ended = self.trial_ended(t)
        self.stage.status.settle(t)
        if ended:
            self.pause(t)
            return
        result, camera_due = self.stage.step(t, v)
        if result is not None:
            self.publish_pick_result(t, *result)
        self.publish_timing()
        if camera_due:
            self.publish_camera(self.time)
            if self.map_acks is not None:
                self.map_acks.sent(self.time.to_sec())

    def wait_command(self, t):
        """The tick's gripper velocity, validated; zero when missing, stale or invalid; None when a reset
        served during the lockstep wait abandoned the tick."""
        if self.lockstep:
            msg, timed_out = self.gate.wait(
                lambda: self.requests.queued(SERVED_WHILE_WAITING), lambda: self.serve_requests(SERVED_WHILE_WAITING)
            )
            if self.gate.abandoned:
                return None
            if timed_out:
                self.zeroed.zero(
                    UR.COMMAND_TIMEOUT,
                    "no ur/cmd_vel for tick in time",
                    "tick %.4f, none within lockstep_timeout %.2f s",
                    t.to_sec(),
                    self.params.lockstep_timeout,
                )
        else:
            self.wait_wall_tick()
            with self.cond:
                msg = self.gate.command
            if msg is None:
                self.zeroed.zero(UR.NO_COMMAND, "no ur/cmd_vel yet", "free-run, tick %.4f", t.to_sec())
                return np.zeros(3)
            age = seconds(t - msg.header.stamp)
            if age > self.params.stale_command:
                self.zeroed.zero(
                    UR.STALE_COMMAND,
                    "stale ur/cmd_vel",
                    "the latest is %.3f s old, limit stale_command %.3f s",
                    age,
                    self.params.stale_command,
                )
                return np.zeros(3)
        if msg is None:
            return np.zeros(3)  # lockstep timeout, logged above
        return self.stage.velocity(msg)

    def trial_ended(self, t):
        """The trial supervisor's verdict on tick t (wait_for_trial): True when t ends the trial.
        No verdict within lockstep_timeout: the trial goes on (counted, logged)."""
        if self.trial_sub is None:
            return False
        ended, arrived = self.verdicts.ended(t)
        if not arrived:
            self.verdict_timeouts += 1
            warn_status(
                self.stage.status,
                UR.VERDICT_TIMEOUT,
                "ur_verdict_timeout",
                "ur_control: no trial/tick verdict for tick %.4f within %.2f s: going on (%d so far)",
                t.to_sec(),
                self.params.lockstep_timeout,
                self.verdict_timeouts,
                how="note",
            )
        return ended

    def pause(self, t):
        """The trial ended at tick t: nothing moves and sim time stands at t until a ~reset (next trial)."""
        self.time = self.stage.next_tick(t)  # the next trial's first tick, not published yet
        self.paused = True
        rospy.loginfo("ur_control: the trial ended at tick %.4f; stopped until a reset", t.to_sec())
        while self.paused and not rospy.is_shutdown():
            with self.cond:
                self.cond.wait_for(lambda: self.requests.queued() or rospy.is_shutdown(), 0.5)
            self.serve_requests()
        self.next_wall = time.monotonic()  # free-run: the next trial's ticks start now, not in the past

    def wait_wall_tick(self):
        """Free-run: sleeps to the tick's wall-clock end (1/tick_rate after the last; a late tick is not caught up).

        The step comes after the wait, not right after the pose: it then uses the answer to this very
        pose (as lockstep does, when the graph keeps up), and the physics does not compete with the chain.
        """
        self.next_wall += self.stage.dt
        delay = self.next_wall - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        else:
            self.next_wall = time.monotonic()

    def serve_requests(self, kinds=None):
        """Runs the queued requests (only those of kinds, when given) on the loop's thread."""
        for request in self.requests.take(kinds):
            try:
                request.result = getattr(self, "do_" + request.kind)(request.argument)
            except Exception as e:  # a bad request must not stop the simulation
                rospy.logerr("ur_control: %s failed: %s", request.kind, e)
                request.result = (False, "%s failed: %s" % (request.kind, e))
            request.done.set()

    def do_pick(self, msg):
        problem = self.stage.pick(msg)
        if problem:
            self.stage.status.set(UR.PICK_REFUSED, "ur_control: pick of %r refused: %s", msg.goal_id, problem)
            rospy.logwarn("ur_control: pick of %r refused: %s [%s]", msg.goal_id, problem, UR.PICK_REFUSED.name)
            self.publish_pick_result(self.time, msg.goal_id, False, problem)
            return False, problem
        rospy.loginfo("ur_control: picking %s", msg.goal_id)
        return True, "picking"

    def do_reset(self, world):
        changed = self.stage.reset(world, self.gate.abandon())  # an abandoned tick: the world restarts at the next
        if self.map_acks is not None:
            self.map_acks.clear()
        self.paused = False
        self.start_trial(wait=changed)
        return True, "world %s reset; ticks resume at %.4f" % (self.sim.world["name"], self.time.to_sec()), self.time

    def do_render(self, _):
        self.publish_camera(self.time)
        return True, "frame stamped %.4f" % self.time.to_sec()

    # -- trial start (thesis 2.3.1): first frames with the gripper parked above the costmap's z-range
    def start_trial(self, wait):
        self.publish_static_tf()
        with self.cond:
            counts = dict(self.wait_counts)
        self.stage.park()
        self.clock_pub.publish(Clock(clock=self.time))
        for _ in range(int(self.params.camera.start_frames)):
            self.publish_camera(self.time)
        if wait and (self.params.wait_for or self.answering()):
            self.wait_for_topics(counts)
        self.stage.begin(self.lockstep)

    def wait_for_topics(self, counts_before):
        topics = self.params.wait_for
        deadline = time.monotonic() + self.params.wait_timeout
        waited = list(topics) + [sub.resolved_name + "'s publishers" for sub in self.answering()]
        rospy.loginfo("ur_control: waiting for %s", ", ".join(waited))

        def missing():
            out = [t for t in topics if self.wait_counts.get(t, 0) <= counts_before.get(t, 0)]
            for sub in self.answering():
                out += self.answerer_missing(sub)
            return out

        with self.cond:
            while missing() and not rospy.is_shutdown() and time.monotonic() < deadline:
                self.cond.wait(0.2)
                self.clock_pub.publish(Clock(clock=self.time))  # sim time stands still meanwhile
                self.publish_links(self.time)  # the start frames' links to a tf listener that came late
            still = missing()
        if still and not rospy.is_shutdown():
            self.not_run(not_run_reason(still, self.params.wait_timeout))
        elif not still:
            rospy.loginfo("ur_control: ready (%s)", ", ".join(waited))

    def not_run(self, reason):
        """No tick without perception: trial/not_run tells the supervisor (it records the outcome and
        ends the launch); this node exits 1 if the launch is still up NOT_RUN_GRACE s later."""
        self.stage.status.set(UR.NOT_RUN, "ur_control: %s", reason)
        rospy.logerr("ur_control: %s [%s]", reason, UR.NOT_RUN.name)
        rospy.Publisher("trial/not_run", String, queue_size=1, latch=True).publish(String(data=reason))
        deadline = time.monotonic() + NOT_RUN_GRACE
        while not rospy.is_shutdown() and time.monotonic() < deadline:
            time.sleep(0.1)
        raise SystemExit(1)

    def answering(self):
        """Subscriptions whose publishers must answer every tick: ur/cmd_vel in lockstep, trial/tick."""
        return ([self.cmd_sub] if self.lockstep else []) + ([self.trial_sub] if self.trial_sub else [])

    def answerer_missing(self, sub):
        """Readiness of a tick answerer: a publisher on sub, each connected to ur/gripper_pose (every stage
        answers a pose tick); otherwise tick 1 is published before its answerer listens and times out."""
        publishers = {c.callerid_pub for c in sub.impl.connections}
        if not publishers:
            return ["a publisher on " + sub.resolved_name]
        listening = {c.endpoint_id for c in self.pose_pub.impl.connections}
        return ["%s's subscription to %s" % (p, self.pose_pub.resolved_name) for p in sorted(publishers - listening)]

    # -- publishing
    def publish_state(self, t):
        pose = self.stage.pose(t)
        if self.timing_pub.get_num_connections():
            with self.cond:
                self.pose_wall[t] = time.perf_counter()
                while len(self.pose_wall) > TIMED_TICKS:
                    self.pose_wall.popitem(last=False)
        self.pose_pub.publish(pose)
        self.clock_pub.publish(Clock(clock=t))  # after the pose: every node wakes for it, the chain first
        if self.joint_pub.get_num_connections():
            self.joint_pub.publish(self.stage.joint_state(t))
        self.publish_links(t)
        for contact in self.stage.contacts(t):
            self.contact_pub.publish(contact)

    def publish_timing(self):
        """ur/tick_timing for the commands received since the last call (after the step: off the chain)."""
        with self.cond:
            latencies, self.latencies = self.latencies, []
        if self.timing_pub.get_num_connections() == 0:
            return
        for stamp, latency in latencies:
            msg = TickTiming(command_latency=latency)
            msg.header.stamp = stamp
            self.timing_pub.publish(msg)

    def publish_static_tf(self):
        self.tf_static.sendTransform(self.stage.static_transforms())

    def publish_links(self, t):
        """The links' tf at t, once per stamp: with a tick's state, and before a frame stamped t (a live map's
        self-filter reads the links at the cloud's stamp; lockstep holds the tick's state until its map)."""
        listeners = self.tf_pub.get_num_connections()
        if listeners and (self.links_stamp != t or listeners > self.links_listeners):  # or for a late listener
            self.tf_pub.publish(self.stage.link_transforms(t))
            self.links_stamp, self.links_listeners = t, listeners

    def publish_camera(self, t):
        self.publish_links(t)
        image, depth, info, cloud = self.stage.camera(t)
        self.image_pub.publish(image)
        self.depth_pub.publish(depth)
        self.info_pub.publish(info)
        self.cloud_pub.publish(cloud)

    def publish_pick_result(self, t, goal_id, success, message):
        r = PickResult(goal_id=goal_id, success=bool(success), message=message)
        r.header.stamp, r.header.frame_id = t, BASE_FRAME
        self.pick_pub.publish(r)
        (rospy.loginfo if success else rospy.logwarn)("ur_control: pick %s: %s", goal_id, message)

    def _summary(self):
        rospy.loginfo(
            "ur_control: %d ticks, %d wrong-stamp commands, %d trial verdict timeouts; zero commands by cause: %s",
            self.stage.ticks,
            self.gate.wrong_stamps,
            self.verdict_timeouts,
            self.zeroed.summary(),
        )


def _transform(stamp, parent, child, position, quaternion):
    tf = TransformStamped()
    tf.header.stamp, tf.header.frame_id, tf.child_frame_id = stamp, parent, child
    tf.transform.translation.x, tf.transform.translation.y, tf.transform.translation.z = (float(c) for c in position)
    (tf.transform.rotation.x, tf.transform.rotation.y, tf.transform.rotation.z, tf.transform.rotation.w) = (
        float(c) for c in quaternion
    )
    return tf


def robot_description():
    """The URDF the simulator loads, with its meshes' paths (robot_description for rviz and the volumetric CA)."""
    with open(robot_urdf("file://" + cmeel_share() + "/")) as f:
        return f.read()

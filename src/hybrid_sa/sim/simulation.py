"""The simulated UR_Control of thesis Fig. 2.4, ROS-free: one PyBullet world, the arm tracking a
gripper velocity per control tick, contacts, the camera and autonomous picks. Deterministic: the
same world and the same command sequence give the same trajectory (a fresh physics client per load).

Obstacle mode (params.obstacles, docs/architecture.md "Two protocols"): `blocking` (real
physics: an obstacle stops the arm) or `ghost` (the thesis's protocol, 3.5: "results not affected by obstacles"): collisions
between the robot's links and the world's obstacles are filtered out of the physics, and every
overlap is still found geometrically (getClosestPoints at distance 0) and reported as a contact, so
collisions count the same way in both modes. Goal cubes and the table stay physical in both: the
cubes are what the gripper grasps, the table what the arm stands on.
"""

import numpy as np
import pybullet as p

from hybrid_sa.protocol import obstacle_motion
from hybrid_sa.protocol.world import load_world
from hybrid_sa.sim.camera import Camera
from hybrid_sa.sim.grasp import GRIPPER_LINK_PREFIX, Pick
from hybrid_sa.sim.robot import Robot
from hybrid_sa.sim.scene import Scene

OBSTACLE_MODES = ("blocking", "ghost")
ABSENT = (0.0, 0.0, -10.0)  # where an obstacle not (yet, or no longer) present waits: under the floor


class Simulation:
    """World + robot + camera; tick(v) advances one control tick (tick_rate Hz, substeps physics steps)."""

    def __init__(self, world, params, gui=False):
        self.params = params
        self.dt = 1.0 / params.tick_rate
        if params.obstacles not in OBSTACLE_MODES:
            raise ValueError("obstacles: %r, expected one of %s" % (params.obstacles, ", ".join(OBSTACLE_MODES)))
        self.ghost = params.obstacles == "ghost"
        self.client = p.connect(p.GUI if gui else p.DIRECT)
        if gui:
            p.configureDebugVisualizer(p.COV_ENABLE_GUI, 0, physicsClientId=self.client)
        self.pick = None
        self.load(world)

    def load(self, world, visuals=True):
        """(Re)builds everything from a world name, path or dict; the gripper at robot.gripper_start.
        visuals=False: the robot without its visual meshes, for a world no camera frame is taken of."""
        self.world = load_world(world) if isinstance(world, str) else world
        c = self.client
        p.resetSimulation(physicsClientId=c)
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=c)
        p.setPhysicsEngineParameter(fixedTimeStep=self.dt / self.params.substeps, physicsClientId=c)
        self.scene = Scene(c, self.world, self.params.objects)
        self.robot = Robot(c, self.params.arm, visuals)
        self.camera = Camera(self.world["camera"])
        table = self.scene.bodies["table"]
        for link in ("world", "base_link", "shoulder_link"):  # the base stands on the table
            p.setCollisionFilterPair(self.robot.id, table, self.robot.link_index[link], -1, 0, physicsClientId=c)
        self.ghosts = [self.scene.bodies[o["name"]] for o in self.world["obstacles"]] if self.ghost else []
        for body in self.ghosts:  # ghost obstacles: no physics between them and any robot link
            for link in self.robot.link_names:
                p.setCollisionFilterPair(self.robot.id, body, link, -1, 0, physicsClientId=c)
        ws = self.world["robot"]["workspace"]
        self.workspace = (np.asarray(ws["min"], float), np.asarray(ws["max"], float))
        self.pick = None
        self.held = set()
        self.robot.set_fingers(False, reset=True)
        self.place(self.start_position())
        # obstacles whose place depends on the trial's time (obstacle_motion): kinematic, set every tick
        self.schedules = {
            o["name"]: m
            for o in self.world["obstacles"]
            for m in [obstacle_motion.parse(o)[0]]
            if m is not None and m.changes
        }
        self.elapsed = 0.0
        self.move_obstacles()

    def move_obstacles(self):
        """Puts each scheduled obstacle where its schedule has it at the trial time `elapsed`."""
        for name, m in self.schedules.items():
            where = m.position(self.elapsed) if m.present(self.elapsed) else ABSENT
            body = self.scene.bodies[name]
            quat = p.getBasePositionAndOrientation(body, physicsClientId=self.client)[1]
            p.resetBasePositionAndOrientation(body, list(where), quat, physicsClientId=self.client)

    def place(self, position):
        """Puts the gripper at position (kinematically, pointing down): parking and the trial start."""
        self.robot.place(np.asarray(position, dtype=float))

    def start_position(self):
        """The gripper's start of a trial: the world's robot.gripper_start, its z replaced by params.start_z
        when that is positive (the thesis's protocol: the gripper just above the table, 3.1)."""
        start = np.array(self.world["robot"]["gripper_start"], dtype=float)
        if self.params.start_z > 0:
            start[2] = self.params.start_z
        return start

    def tick(self, v):
        """One control tick with gripper velocity v (ignored while a pick runs); returns the velocity applied."""
        if self.pick is not None and self.pick.phase != "done":
            v = self._pick_velocity()
            applied = self.robot.track(v, self.dt, max_speed=self.params.max_speed)
        else:
            applied = self.robot.track(np.asarray(v, dtype=float), self.dt, self.workspace, self.params.max_speed)
        for _ in range(self.params.substeps):
            self.tick_physics()
        self.elapsed += self.dt
        if self.schedules:
            self.move_obstacles()
        return applied

    def tick_physics(self):
        """One physics substep."""
        p.stepSimulation(physicsClientId=self.client)

    def gripper_pose(self):
        return self.robot.gripper_pose()

    def contacts(self):
        """[(robot link, other body, position)] once per touching pair; the grasped cube's contacts with the
        gripper are left out. Ghost obstacles: every overlap with a robot link (no physics contact exists)."""
        seen = {}
        points = list(p.getContactPoints(bodyA=self.robot.id, physicsClientId=self.client))
        for body in self.ghosts:
            points += p.getClosestPoints(self.robot.id, body, 0.0, physicsClientId=self.client)
        for c in points:
            if c[2] == self.robot.id:
                continue
            link, body = self.robot.link_names[c[3]], self.scene.name(c[2])
            if body in self.held and link.startswith(GRIPPER_LINK_PREFIX):
                continue
            seen.setdefault((link, body), np.array(c[5]))
        return [(link, body, pos) for (link, body), pos in seen.items()]

    def render(self):
        """(rgb, depth, points): one camera frame and its organized cloud (optical frame)."""
        rgb, depth = self.camera.render(self.client)
        return rgb, depth, self.camera.points(depth)

    # -- pick
    def start_pick(self, goal_id, target):
        """Begins an autonomous grasp of goal_id; None when started, else why not."""
        if goal_id not in self.scene.start_poses:
            return "unknown goal %r" % goal_id
        if not np.all(np.isfinite(target)):
            return "non-finite target %s" % np.array2string(np.asarray(target, float), precision=3)
        if self.pick is not None and self.pick.phase != "done":
            return "a pick of %s is running" % self.pick.goal_id
        self.pick = Pick(goal_id, np.asarray(target, float), self.scene.pose(goal_id)[0], self.params.pick)
        self.held.add(goal_id)
        return None

    def pick_result(self):
        """(goal_id, success, message) once when the running pick has finished, else None."""
        pick = self.pick
        if pick is None or pick.phase != "done" or pick.reported:
            return None
        pick.reported = True
        if not pick.success:
            self.held.discard(pick.goal_id)
        return pick.goal_id, pick.success, pick.message

    def _pick_velocity(self):
        pick = self.pick
        x = self.robot.gripper_pose()[0]
        settled = bool(
            np.all(
                np.abs([s[1] for s in p.getJointStates(self.robot.id, self.robot.fingers, physicsClientId=self.client)])
                < 1e-3
            )
        )
        v, close = pick.velocity(x, self.dt, settled)
        if pick.phase == "done":
            if pick.success is None:
                pick.check_lift(self.scene.pose(pick.goal_id)[0])
            close = pick.success  # a held cube stays held
        self.robot.set_fingers(close)
        return v

    def close(self):
        p.disconnect(physicsClientId=self.client)

"""The static part of a world (config/worlds/<name>.yaml) in PyBullet: floor, table, goal cubes with
their tag36h11 stickers, obstacles. Body names are the YAML names (table, floor, box0, prism0, ...)."""

import os
import tempfile

import numpy as np
import pybullet as p

from hybrid_sa.protocol.params import config_path
from hybrid_sa.sim.tags import render_tag36h11, write_png

TABLE_RGBA = (0.82, 0.74, 0.6, 1.0)
FLOOR_RGBA = (0.45, 0.45, 0.45, 1.0)
GOAL_RGBA = (0.85, 0.12, 0.1, 1.0)  # goals red, obstacles blue (thesis Fig. 3.1)
OBSTACLE_RGBA = (0.15, 0.3, 0.85, 1.0)
TAG_PIXELS_PER_CELL = 32  # texture 320 x 320: sharp cells under the tiny renderer


def hexagon_vertices(radius, height):
    """The 12 corners of a hexagonal prism (circumradius radius) centred at the origin, axis z."""
    angles = np.arange(6) * np.pi / 3.0
    ring = np.column_stack([radius * np.cos(angles), radius * np.sin(angles)])
    return np.vstack(
        [np.column_stack([ring, np.full(6, -height / 2.0)]), np.column_stack([ring, np.full(6, height / 2.0)])]
    )


def hexagon_triangles():
    """Triangle indices (outward) of hexagon_vertices: bottom, top, six side quads."""
    tris = []
    for i in range(1, 5):
        tris += [0, i + 1, i, 6, 6 + i, 6 + i + 1]
    for i in range(6):
        j = (i + 1) % 6
        tris += [i, j, 6 + j, i, 6 + j, 6 + i]
    return tris


def tag_texture(tag_id):
    """Path of a PNG of tag36h11 tag_id (written once into the temp dir)."""
    path = os.path.join(tempfile.gettempdir(), "hybrid_sa_tag36h11_%d_%d.png" % (tag_id, TAG_PIXELS_PER_CELL))
    if not os.path.exists(path):
        tmp = path + ".%d" % os.getpid()
        write_png(tmp, render_tag36h11(tag_id, TAG_PIXELS_PER_CELL))
        os.replace(tmp, path)
    return path


class Scene:
    """Builds the world's bodies into a PyBullet client and names them."""

    def __init__(self, client, world, params):
        self.client = client
        self.world = world
        self.params = params
        self.names = {}  # body id -> name
        self.bodies = {}  # name -> body id
        self.start_poses = {}  # name -> (position, quaternion) of movable bodies
        table = world["table"]
        top = table["center"][2] + table["size"][2] / 2.0
        floor = [5.0, 5.0, 0.01]
        self._add(
            "floor",
            p.createCollisionShape(p.GEOM_BOX, halfExtents=floor, physicsClientId=client),
            p.createVisualShape(p.GEOM_BOX, halfExtents=floor, rgbaColor=FLOOR_RGBA, physicsClientId=client),
            (0.0, 0.0, top - table["height"] - floor[2]),
        )
        half = np.asarray(table["size"]) / 2.0
        self._add(
            "table",
            p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client),
            p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=TABLE_RGBA, physicsClientId=client),
            table["center"],
        )
        for goal in world["goals"]:
            self._add_goal(goal)
        for obstacle in world.get("obstacles", []):
            self._add_obstacle(obstacle)

    def _add(self, name, collision, visual, position, mass=0.0, orientation=(0.0, 0.0, 0.0, 1.0)):
        body = p.createMultiBody(
            mass, collision, visual, list(position), list(orientation), physicsClientId=self.client
        )
        self.names[body] = name
        self.bodies[name] = body
        return body

    def _add_goal(self, goal):
        side = goal["size"]
        half = [side / 2.0] * 3
        # the box and, 0.5 mm above its top face, the textured sticker quad (one body, two visuals)
        visual = p.createVisualShapeArray(
            [p.GEOM_BOX, p.GEOM_MESH],
            halfExtents=[half, [0, 0, 0]],
            radii=[0, 0],
            lengths=[0, 0],
            fileNames=["", config_path("robot", "tag_quad.obj")],
            meshScales=[[1, 1, 1], [side, side, 1.0]],
            rgbaColors=[GOAL_RGBA, [1, 1, 1, 1]],
            visualFramePositions=[[0, 0, 0], [0, 0, side / 2.0 + 5e-4]],
            physicsClientId=self.client,
        )
        collision = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=self.client)
        body = self._add(goal["id"], collision, visual, goal["position"], mass=self.params.cube_mass)
        texture = p.loadTexture(tag_texture(int(goal["tag_id"])), physicsClientId=self.client)
        p.changeVisualShape(body, -1, shapeIndex=1, textureUniqueId=texture, physicsClientId=self.client)
        p.changeDynamics(body, -1, lateralFriction=self.params.cube_friction, physicsClientId=self.client)
        self.start_poses[goal["id"]] = (np.asarray(goal["position"], float), np.array([0.0, 0.0, 0.0, 1.0]))

    def _add_obstacle(self, o):
        c = self.client
        if o["shape"] == "box":
            half = np.asarray(o["size"]) / 2.0
            collision = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
            visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=OBSTACLE_RGBA, physicsClientId=c)
        elif o["shape"] == "cylinder":
            collision = p.createCollisionShape(
                p.GEOM_CYLINDER, radius=o["radius"], height=o["height"], physicsClientId=c
            )
            visual = p.createVisualShape(
                p.GEOM_CYLINDER, radius=o["radius"], length=o["height"], rgbaColor=OBSTACLE_RGBA, physicsClientId=c
            )
        else:
            vertices = hexagon_vertices(o["radius"], o["height"])
            collision = p.createCollisionShape(p.GEOM_MESH, vertices=vertices.tolist(), physicsClientId=c)
            visual = p.createVisualShape(
                p.GEOM_MESH,
                vertices=vertices.tolist(),
                indices=hexagon_triangles(),
                rgbaColor=OBSTACLE_RGBA,
                physicsClientId=c,
            )
        orientation = p.getQuaternionFromEuler([0.0, 0.0, float(o.get("yaw", 0.0))])
        self._add(o["name"], collision, visual, o["position"], orientation=orientation)

    def pose(self, name):
        """(position, quaternion xyzw) of a body."""
        pos, quat = p.getBasePositionAndOrientation(self.bodies[name], physicsClientId=self.client)
        return np.array(pos), np.array(quat)

    def name(self, body):
        return self.names.get(body, "body%d" % body)

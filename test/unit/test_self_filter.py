"""The robot self-filter (hybrid_sa.perception.self_filter): each shape kind tested at its grown surface, a mesh's 26-DOP,
the URDF's shapes (the gripper's primitives, the UR10's meshes), a link without a pose."""

import struct

import numpy as np
import pytest

from hybrid_sa.perception import self_filter as sf


def pose(R=np.eye(3), t=(0, 0, 0)):
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = R, t
    return m


def binary_stl(triangles):
    out = b"\0" * 80 + struct.pack("<I", len(triangles))
    for tri in triangles:
        out += struct.pack("<3f", 0, 0, 0) + struct.pack("<9f", *np.ravel(tri)) + b"\0\0"
    return out


def cube_triangles(half):
    c = np.array([[x, y, z] for x in (-half, half) for y in (-half, half) for z in (-half, half)])
    return [c[[0, 1, 2]], c[[3, 5, 6]], c[[4, 7, 1]]]  # every corner appears: the DOP needs only the vertices


@pytest.mark.parametrize(
    "shape, inside, outside",
    [
        (sf.Shape("l", "box", (0.2, 0.1, 0.1), np.eye(4)), [[0.119, 0, 0], [0, 0.069, 0.069]], [[0.121, 0, 0]]),
        (
            sf.Shape("l", "cylinder", (0.05, 0.2), np.eye(4)),
            [[0.069, 0, 0], [0, 0, 0.119]],
            [[0.05, 0.05, 0], [0, 0, 0.121]],
        ),
        (sf.Shape("l", "sphere", (0.05,), np.eye(4)), [[0.069, 0, 0]], [[0.05, 0.05, 0]]),
    ],
)
def test_a_point_is_inside_its_shape_grown_by_the_padding_and_no_farther(shape, inside, outside):
    f = sf.SelfFilter([shape], padding=0.02)
    mask = f.inside(np.array(inside + outside, float), {"l": np.eye(4)})
    assert mask.tolist() == [True] * len(inside) + [False] * len(outside)


def test_the_link_pose_and_the_shapes_origin_move_the_shape():
    origin = pose(t=(0, 0, 0.1))
    shape = sf.Shape("l", "cylinder", (0.05, 0.2), origin)  # along the link's z, 10 cm up
    quarter = sf.rpy_matrix(0, np.pi / 2, 0)  # the link's z along the world's x
    f = sf.SelfFilter([shape], padding=0.0)
    mask = f.inside(
        [[1.19, 0, 0.5], [1.21, 0, 0.5], [1.01, 0, 0.5], [1.1, 0, 0.56]], {"l": pose(quarter, (1.0, 0, 0.5))}
    )
    assert mask.tolist() == [True, False, True, False]
    with pytest.raises(ValueError, match="padding"):
        sf.SelfFilter([shape], padding=-0.01)


def test_a_mesh_is_bounded_by_its_26_dop_scaled_about_its_centre():
    data = binary_stl([tri + [0.5, 0, 0] for tri in cube_triangles(0.05)])
    lo, hi = sf.dop_of(sf.stl_vertices(data))
    shape = sf.Shape("l", "dop", (lo, hi), np.eye(4))
    f = sf.SelfFilter([shape], padding=0.01, scale=1.2)  # half extent 0.05 x 1.2 + 0.01 = 0.07
    mask = f.inside([[0.569, 0, 0], [0.571, 0, 0], [0.5, 0.069, 0.0], [0.43, 0, 0.069], [0.0, 0, 0]], {"l": np.eye(4)})
    assert mask.tolist() == [True, False, True, False, False]
    ascii_stl = (
        "solid c\n"
        + "".join(
            "facet normal 0 0 0\nouter loop\n"
            + "".join("vertex %g %g %g\n" % tuple(v) for v in tri)
            + "endloop\nendfacet\n"
            for tri in cube_triangles(0.05)
        )
        + "endsolid c\n"
    ).encode()
    assert np.allclose(
        sorted(map(tuple, sf.stl_vertices(ascii_stl))),
        sorted(map(tuple, sf.stl_vertices(binary_stl(cube_triangles(0.05))))),
    )
    with pytest.raises(ValueError, match="binary STL of 3 triangles"):
        sf.stl_vertices(data[:-10])


def test_the_robots_urdf_gives_the_grippers_primitives_and_the_arms_meshes():
    from hybrid_sa.sim.robot import robot_urdf

    def read_mesh(name):  # robot_urdf() names meshes by their plain path
        with open(name, "rb") as f:
            return f.read()

    with open(robot_urdf(visuals=False)) as f:
        text = f.read()
    shapes = sf.collision_shapes(text, read_mesh)
    kinds = {s.link: s.kind for s in shapes}
    assert kinds["upper_arm_link"] == "dop" and kinds["forearm_link"] == "dop"
    assert {"cylinder", "box"} <= set(kinds.values())
    upper = next(s for s in shapes if s.link == "upper_arm_link")
    extent = np.asarray(upper.size[1][:3]) - np.asarray(upper.size[0][:3])
    assert 0.55 < extent.max() < 0.75  # the UR10's upper arm: 0.612 m between its joints
    only = sf.collision_shapes(text, read_mesh, links={"forearm_link"})
    assert {s.link for s in only} == {"forearm_link"}
    f = sf.SelfFilter(shapes)
    with pytest.raises(KeyError, match="no pose of link"):
        f.inside(np.zeros((1, 3)), {"forearm_link": np.eye(4)})

"""Message <-> numpy conversions of the perception nodes (no master needed)."""

import numpy as np
import pytest
import rospy
from sensor_msgs.msg import PointField

from hybrid_sa.perception.occupancy import ProjectedMap
from hybrid_sa.ros.sensors import (
    array_to_image,
    cloud_to_xyz,
    grid_to_occupancy_grid,
    image_to_array,
    occupancy_grid_to_array,
    xyz_to_cloud,
)

STAMP = rospy.Time(3, 0)


def test_organized_cloud_round_trip_keeps_nan_rows():
    points = np.arange(2 * 3 * 3, dtype=float).reshape(2, 3, 3)
    points[1, 2] = np.nan
    msg = xyz_to_cloud(points, STAMP, "cam")
    assert (msg.height, msg.width, msg.is_dense) == (2, 3, False)
    xyz = cloud_to_xyz(msg)
    np.testing.assert_array_equal(xyz[:5], points.reshape(-1, 3)[:5])
    assert np.all(np.isnan(xyz[5]))


def test_cloud_with_extra_fields_padding_and_big_endian():
    # x, y, z float64 big-endian after an rgb field, 32-byte points, rows padded by 8 bytes
    dtype = np.dtype(
        {
            "names": ["rgb", "x", "y", "z"],
            "formats": [">u4", ">f8", ">f8", ">f8"],
            "offsets": [0, 4, 12, 20],
            "itemsize": 32,
        }
    )
    rows = np.zeros((2, 2), dtype)
    rows["x"], rows["y"], rows["z"] = [[1, 2], [3, 4]], 5.0, [[6, 7], [8, 9]]
    data = b"".join(r.tobytes() + b"\0" * 8 for r in rows)
    msg = xyz_to_cloud(np.zeros((1, 3)), STAMP, "cam")
    msg.height, msg.width, msg.point_step, msg.row_step, msg.is_bigendian = 2, 2, 32, 72, True
    msg.fields = [PointField(name="rgb", offset=0, datatype=PointField.UINT32, count=1)] + [
        PointField(name=n, offset=4 + 8 * i, datatype=PointField.FLOAT64, count=1) for i, n in enumerate("xyz")
    ]
    msg.data = data
    np.testing.assert_array_equal(cloud_to_xyz(msg), [[1, 5, 6], [2, 5, 7], [3, 5, 8], [4, 5, 9]])


def test_malformed_clouds_are_rejected_with_the_reason():
    msg = xyz_to_cloud(np.zeros((4, 3)), STAMP, "cam")
    short = xyz_to_cloud(np.zeros((4, 3)), STAMP, "cam")
    short.data = short.data[:-1]
    with pytest.raises(ValueError, match="bytes"):
        cloud_to_xyz(short)
    msg.fields = msg.fields[:2]
    with pytest.raises(ValueError, match="without x, y, z"):
        cloud_to_xyz(msg)
    bad = xyz_to_cloud(np.zeros((4, 3)), STAMP, "cam")
    bad.fields[2].offset = 10
    with pytest.raises(ValueError, match="field z"):
        cloud_to_xyz(bad)


def test_images_rgb_bgr_mono_depth_and_bad_encoding():
    rgb = np.arange(2 * 3 * 3, dtype=np.uint8).reshape(2, 3, 3)
    np.testing.assert_array_equal(image_to_array(array_to_image(rgb, "rgb8", STAMP, "cam")), rgb)
    bgr = array_to_image(rgb[:, :, ::-1], "rgb8", STAMP, "cam")
    bgr.encoding = "bgr8"
    np.testing.assert_array_equal(image_to_array(bgr), rgb)
    depth = np.array([[0.5, np.nan], [2.0, 3.5]], np.float32)
    out = image_to_array(array_to_image(depth, "32FC1", STAMP, "cam"))
    assert out.dtype == np.float32
    np.testing.assert_array_equal(out, depth)
    mono = array_to_image(rgb[:, :, 0], "mono8", STAMP, "cam")
    np.testing.assert_array_equal(image_to_array(mono), rgb[:, :, 0])
    mono.encoding = "yuv422"
    with pytest.raises(ValueError, match="encoding"):
        image_to_array(mono)
    mono.encoding, mono.data = "mono8", mono.data[:3]
    with pytest.raises(ValueError, match="bytes"):
        image_to_array(mono)


def test_occupancy_grid_round_trip_rows_are_y():
    grid = np.array([[-1, 0, 100], [0, 0, 100]], np.int8)
    msg = grid_to_occupancy_grid(ProjectedMap(grid, 0.01, np.array([0.1, -0.7])), STAMP, "world")
    assert (msg.info.width, msg.info.height, msg.header.frame_id) == (3, 2, "world")
    assert list(msg.data) == [-1, 0, 100, 0, 0, 100]
    back, resolution, origin = occupancy_grid_to_array(msg)
    np.testing.assert_array_equal(back, grid)
    assert resolution == pytest.approx(0.01) and np.allclose(origin, [0.1, -0.7])


def test_octomap_leaves_round_trip_and_a_cloud_without_voxel_sizes():
    """octomap/leaves (the volumetric CA's 3D map): x, y, z, size, occupied; a plain xyz cloud is refused."""
    from hybrid_sa.control.volumetric import MapError
    from hybrid_sa.ros.volumetric import cloud_to_leaves, leaves_to_cloud

    centres = np.array([[0.5, 0.1, 0.105], [0.6, -0.1, 0.3]])
    msg = leaves_to_cloud(centres, [0.01, 0.04], [True, False], STAMP, "world")
    back, sizes, occupied = cloud_to_leaves(msg)
    assert (
        np.allclose(back, centres, atol=1e-7) and np.allclose(sizes, [0.01, 0.04]) and list(occupied) == [True, False]
    )
    with pytest.raises(MapError, match="size, occupied"):
        cloud_to_leaves(xyz_to_cloud(centres, STAMP, "world"))

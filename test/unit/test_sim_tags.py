"""tag36h11 bitmaps from libapriltag: the right layout, and Debian's detector reads back their ids."""

import os

import apriltag
import numpy as np
import pytest

from hybrid_sa.sim.tags import render_tag36h11, tag_black_side, write_png


@pytest.mark.parametrize("tag_id", [0, 1, 7, 586])
def test_detector_reads_back_the_rendered_id(tag_id):
    image = np.full((300, 300), 255, np.uint8)
    image[50:250, 50:250] = render_tag36h11(tag_id, pixels_per_cell=20)
    detections = apriltag.apriltag("tag36h11").detect(image)
    assert [d["id"] for d in detections] == [tag_id]
    corners = detections[0]["lb-rb-rt-lt"]
    side = np.linalg.norm(corners[1] - corners[0])
    assert side == pytest.approx(tag_black_side(200), abs=2.0)


def test_layout_white_ring_then_black_ring():
    tag = render_tag36h11(3)
    assert tag.shape == (10, 10) and tag.dtype == np.uint8
    ring = np.ones((10, 10), bool)
    ring[1:-1, 1:-1] = False
    assert np.all(tag[ring] == 255)
    inner = np.zeros((10, 10), bool)
    inner[1:-1, 1:-1] = True
    inner[2:-2, 2:-2] = False
    assert np.all(tag[inner] == 0)
    assert render_tag36h11(3, 4).shape == (40, 40)


def test_bad_id_is_rejected():
    with pytest.raises(ValueError, match="0..586"):
        render_tag36h11(587)


def test_png_round_trip_through_pybullet(tmp_path):
    import pybullet as p

    path = os.path.join(tmp_path, "tag.png")
    write_png(path, render_tag36h11(2, 8))
    client = p.connect(p.DIRECT)
    try:
        assert p.loadTexture(path, physicsClientId=client) >= 0
    finally:
        p.disconnect(client)

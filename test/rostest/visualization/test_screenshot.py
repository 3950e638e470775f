#!/usr/bin/env python3
"""make screenshot in CI-like conditions: under Xvfb, rviz replays the shipped bag and the PNG's 3D
view is not blank (pixel variance), with the goals' belief colours in it."""

import os
import tempfile
import unittest

import numpy as np
import rospy
import rostest
from PIL import Image

from hybrid_sa.ros.screenshot_rviz import DEFAULT_AT, DEFAULT_BAG, SIZE, take
from hybrid_sa.visualization import belief_color, pixel_std, render_area


class ScreenshotTest(unittest.TestCase):
    def test_png_of_the_replayed_bag_is_not_blank(self):
        out = os.path.join(tempfile.mkdtemp(), "rviz.png")
        std = take(out, DEFAULT_BAG, at=DEFAULT_AT)
        image = np.asarray(Image.open(out).convert("RGB"))
        self.assertEqual(image.shape[1::-1], SIZE)
        view = render_area(image)
        self.assertEqual(std, pixel_std(view))
        self.assertGreater(std, 10.0, "the 3D view is blank")
        self.assertGreater(len(np.unique(view.reshape(-1, 3) // 16, axis=0)), 50, "too few colours")
        # The likely goal (box0, p ~ 0.68 at this time) is drawn in the belief colours: pixels close
        # to the orange end of the scale exist (lit, so within a loose tolerance).
        target = belief_color(0.68) * 255
        close = np.abs(view.astype(float) - target).max(axis=2) < 60
        self.assertGreater(int(close.sum()), 100, "no goal marker in belief colours")


if __name__ == "__main__":
    rospy.init_node("test_screenshot")
    rostest.rosrun("hybrid_sa", "test_screenshot", ScreenshotTest)

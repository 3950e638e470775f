"""rviz screenshot without a screen: Xvfb, inspect.launch replaying a bag, a PNG of the window.

Runs its own X server (first free display from :90) and ROS master (a free port), so it works
next to other sessions and in CI. The 3D view is rendered in software (Mesa llvmpipe).
"""

import os
import signal
import subprocess
import time

import numpy as np
import rosbag
from PIL import ImageGrab

from hybrid_sa.protocol.params import config_path
from hybrid_sa.protocol.ports import free_port
from hybrid_sa.visualization import pixel_std, render_area

DEFAULT_BAG = config_path("recordings", "hybrid_sim1_central_box0.bag")
DEFAULT_AT = 2.6  # s into DEFAULT_BAG: the gripper past the obstacle, CA and SC arrows apart
SIZE = (1280, 800)  # the window size of config/hybrid_sa.rviz


def free_display(first=90):
    """Number of an X display nobody holds (no lock file, no socket)."""
    n = first
    while os.path.exists("/tmp/.X%d-lock" % n) or os.path.exists("/tmp/.X11-unix/X%d" % n):
        n += 1
    return n


def bag_duration(path):
    with rosbag.Bag(path) as bag:
        return bag.get_end_time() - bag.get_start_time()


def take(out, bag=DEFAULT_BAG, at=None, settle=4.0, delay=6.0, log=None):
    """Replays bag (up to `at` s into it; None: all) into rviz under Xvfb, writes the window as PNG
    to out; returns the pixel std of the 3D view."""
    display = free_display()
    log = log or open(os.devnull, "w")
    xvfb = subprocess.Popen(
        ["Xvfb", ":%d" % display, "-screen", "0", "%dx%dx24" % SIZE, "-nolisten", "tcp"], stdout=log, stderr=log
    )
    launch = None
    try:
        _wait_for(lambda: os.path.exists("/tmp/.X11-unix/X%d" % display), 10.0, "Xvfb :%d" % display)
        port = free_port()
        env = dict(
            os.environ, DISPLAY=":%d" % display, ROS_MASTER_URI="http://localhost:%d" % port, LIBGL_ALWAYS_SOFTWARE="1"
        )
        # rviz needs `delay` s to come up before the bag plays; the bag's last state stays on screen.
        launch = subprocess.Popen(
            [
                "roslaunch",
                "-p",
                str(port),
                "hybrid_sa",
                "inspect.launch",
                "bag:=" + os.path.abspath(bag),
                "delay:=%g" % delay,
                "duration:=%s" % ("" if at is None else "%g" % at),
            ],
            env=env,
            stdout=log,
            stderr=log,
            start_new_session=True,
        )
        deadline = time.monotonic() + delay + (bag_duration(bag) if at is None else at) + settle
        while time.monotonic() < deadline:
            if launch.poll() is not None:
                raise RuntimeError("inspect.launch exited with %d before the screenshot" % launch.returncode)
            time.sleep(0.5)
        image = ImageGrab.grab(xdisplay=":%d" % display)
        os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
        image.save(out)
        return pixel_std(render_area(np.asarray(image)))
    finally:
        if launch is not None and launch.poll() is None:
            os.killpg(launch.pid, signal.SIGINT)
            try:
                launch.wait(20)
            except subprocess.TimeoutExpired:
                os.killpg(launch.pid, signal.SIGKILL)
        xvfb.terminate()
        xvfb.wait(10)


def _wait_for(ready, timeout, what):
    deadline = time.monotonic() + timeout
    while not ready():
        if time.monotonic() > deadline:
            raise RuntimeError("%s did not come up within %.0f s" % (what, timeout))
        time.sleep(0.1)

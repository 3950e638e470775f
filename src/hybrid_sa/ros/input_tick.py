"""When an input device publishes: one command per control tick (docs/architecture.md "One tick").

Lockstep: on each ur/gripper_pose, stamped with its tick, so the chain can sync on the stamp.
Free-run: at tick_rate in ROS time (sim time under use_sim_time), stamped now; it needs no simulator.
"""

import rospy
from geometry_msgs.msg import PoseStamped

from hybrid_sa.ros.tick import lockstep_enabled, tick_subscriber


class InputTicker:
    """Calls callback(stamp) once per control tick."""

    def __init__(self, callback, tick_rate, lockstep=None):
        self._callback = callback
        if lockstep_enabled() if lockstep is None else lockstep:
            self._sub = tick_subscriber(
                "ur/gripper_pose", PoseStamped, lambda msg: callback(msg.header.stamp), queue_size=30
            )
        else:
            self._timer = rospy.Timer(rospy.Duration(1.0 / tick_rate), self._on_timer)

    def _on_timer(self, event):
        self._callback(event.current_real)

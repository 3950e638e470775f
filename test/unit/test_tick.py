"""hybrid_sa.ros.tick: quiet_at_shutdown (a publish to a closed topic is quiet only once rospy shuts down) and
keep_freed_heap (no page faults per CA decision).

Each case runs in its own interpreter: rospy's shutdown state is process-wide and cannot be undone.
"""

import subprocess
import sys
import textwrap

CASE = textwrap.dedent("""
    import rospy
    from hybrid_sa.ros.tick import quiet_at_shutdown
    if {shutdown}:
        rospy.signal_shutdown("test")
    with quiet_at_shutdown():
        raise rospy.ROSException("publish() to a closed topic")
    print("swallowed")
""")


def run(shutdown):
    return subprocess.run(
        [sys.executable, "-c", CASE.format(shutdown=shutdown)], capture_output=True, text=True, timeout=60
    )


def test_swallowed_during_shutdown():
    result = run(True)
    assert result.returncode == 0, result.stderr
    assert "swallowed" in result.stdout


def test_raised_before_shutdown():
    result = run(False)
    assert result.returncode != 0
    assert "ROSException: publish() to a closed topic" in result.stderr


def test_other_errors_propagate_even_during_shutdown():
    code = CASE.format(shutdown=True).replace('rospy.ROSException("publish() to a closed topic")', 'ValueError("x")')
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode != 0
    assert "ValueError: x" in result.stderr


FAULTS = textwrap.dedent("""
    import resource, threading
    import numpy as np
    from hybrid_sa.control.avoidance import SafeVelocitySampler
    from hybrid_sa.control.costmap import Costmap2D
    from hybrid_sa.ros.tick import keep_freed_heap
    if {keep}:
        assert keep_freed_heap()
    sampler, costmap = SafeVelocitySampler(), Costmap2D(np.zeros((200, 200)), 0.01, (0.0, 0.0))
    faults = []
    def ticks():   # CA decisions in a thread other than the main one, as rospy's callbacks run
        sampler.evaluate(costmap, (1.0, 1.0), (0.1, 0.0))
        before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        for _ in range(50):
            sampler.evaluate(costmap, (1.0, 1.0), (0.1, 0.0))
        faults.append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
    t = threading.Thread(target=ticks); t.start(); t.join()
    print(faults[0])
""")


def minor_faults(keep):
    result = subprocess.run(
        [sys.executable, "-c", FAULTS.format(keep=keep)], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr
    return int(result.stdout.split()[-1])


def test_keep_freed_heap_stops_the_per_tick_page_faults():
    # glibc trims a thread's arena after each free: 50 "ticks" fault thousands of pages back in
    without, kept = minor_faults(False), minor_faults(True)
    assert without > 2000, without
    assert kept < without / 10, (kept, without)

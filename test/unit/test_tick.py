"""hybrid_sa.ros.tick.quiet_at_shutdown: a publish to a closed topic is quiet only once rospy shuts down.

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
    return subprocess.run([sys.executable, "-c", CASE.format(shutdown=shutdown)], capture_output=True, text=True,
                          timeout=60)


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

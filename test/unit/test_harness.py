"""The rostests' shared harness (test/support/harness.py) without a master: an event wait returns the
predicate's value as soon as it holds and fails naming what it waited for; a notified condition wakes it;
repeat() is called while waiting; /rosout lines are filtered by text, node, level and index."""

import threading
import time

import harness
import pytest
from rosgraph_msgs.msg import Log


def test_wait_until_returns_the_value_at_once():
    start = time.monotonic()
    assert harness.wait_until(lambda: [1], 5.0, "a list") == [1]
    assert time.monotonic() - start < 0.5


def test_wait_until_fails_naming_what_it_waited_for():
    seen = []
    with pytest.raises(AssertionError, match=r"timed out after 0 s waiting for the answer \(got 3\)"):
        harness.wait_until(lambda: False, 0.2, lambda: "the answer (got %d)" % 3)
    with pytest.raises(AssertionError, match="waiting for a tick"):
        harness.wait_until(lambda: seen, 0.1, "a tick")


def test_a_notify_wakes_the_wait_before_its_poll():
    events, store = harness.Events(), []
    add = events.recorder(store, convert=lambda m: m * 2)
    threading.Timer(0.1, add, (21,)).start()
    start = time.monotonic()
    assert events.wait_until(lambda: store and store[0], 10.0, "a message", poll=5.0) == 42
    assert time.monotonic() - start < 2.0


def test_repeat_is_called_until_the_event():
    calls = []
    harness.wait_until(lambda: len(calls) >= 3, 10.0, "three repeats", repeat=lambda: calls.append(1), every=0.01)
    assert len(calls) == 3


def test_rosout_filters():
    rosout = harness.Rosout.__new__(harness.Rosout)  # no subscriber: lines filled by hand
    rosout.events, rosout.lines = harness.Events(), []
    rosout.lines += [
        Log(name="/a", level=Log.INFO, msg="reset to uniform"),
        Log(name="/b", level=Log.WARN, msg="rejected user/cmd_vel"),
        Log(name="/a", level=Log.ERROR, msg="rejected goals"),
    ]
    assert [m.name for m in rosout.matching("rejected")] == ["/b", "/a"]
    assert rosout.find("rejected", node="/a").level == Log.ERROR
    assert rosout.find("rejected", level=Log.WARN).name == "/b"
    assert [m.msg for m in rosout.matching(min_level=Log.WARN, since=2)] == ["rejected goals"]
    assert rosout.find("reset", min_level=Log.WARN) is None
    assert rosout.wait("rejected", node="/b", timeout=1.0).msg == "rejected user/cmd_vel"
    with pytest.raises(AssertionError, match=r"from /c of level >= WARN containing 'x'; the last lines: "):
        rosout.wait("x", node="/c", min_level=Log.WARN, timeout=0.1)
    assert rosout.mark() == 3
    rosout.clear()
    assert rosout.lines == []

"""Keyboard teleop core: terminal bytes to keys, keys to a held velocity (hybrid_sa.inputs.keyboard_teleop)."""

import numpy as np
import pytest

from hybrid_sa.inputs.keyboard_teleop import KeyboardCommand, decode_keys
from hybrid_sa.protocol.params import load_defaults

V = 0.15


def test_decode_arrows_letters_and_specials():
    assert decode_keys(b"\x1b[A\x1b[B\x1b[C\x1b[D") == ["up", "down", "right", "left"]
    assert decode_keys(b"\x1bOA") == ["up"]  # application cursor mode
    assert decode_keys(b"wA d\r\x1b[5~\x1b") == ["w", "a", "space", "d", "enter", "page_up", "escape"]


def shipped():
    cfg = load_defaults("keyboard_teleop")
    return KeyboardCommand(cfg["keys"], V, cfg["hold_time"])


@pytest.mark.parametrize(
    "key,expected",
    [
        ("w", (V, 0, 0)),
        ("up", (V, 0, 0)),
        ("s", (-V, 0, 0)),
        ("a", (0, V, 0)),
        ("left", (0, V, 0)),
        ("d", (0, -V, 0)),
        ("right", (0, -V, 0)),
        ("r", (0, 0, V)),
        ("f", (0, 0, -V)),
    ],
)
def test_each_key_of_the_shipped_bindings(key, expected):
    k = shipped()
    k.press(key, 0.0)
    np.testing.assert_allclose(k.velocity(100.0), expected)  # latched


def test_latched_axes_combine_step_back_and_stop():
    k = shipped()
    k.press("w", 0.0)
    k.press("a", 0.1)
    np.testing.assert_allclose(k.velocity(0.2), (V, V, 0))  # a bisector
    k.press("w", 0.3)
    np.testing.assert_allclose(k.velocity(0.3), (V, V, 0))  # auto-repeat changes nothing
    k.press("s", 0.4)
    np.testing.assert_allclose(k.velocity(0.4), (0, V, 0))  # one step back: x stops
    k.press("s", 0.5)
    np.testing.assert_allclose(k.velocity(0.5), (-V, V, 0))
    assert k.press("space", 0.6) == "stop"
    np.testing.assert_allclose(k.velocity(0.6), 0.0)


def test_pick_quit_and_unbound_keys_do_not_move():
    k = shipped()
    assert k.press("p", 0.0) == "pick"
    assert k.press("enter", 0.0) == "pick"
    assert k.press("q", 0.0) == "quit"
    assert k.press("z", 0.0) is None
    np.testing.assert_allclose(k.velocity(0.0), 0.0)


def test_hold_time_expires_per_axis():
    k = KeyboardCommand({"+x": ["w"], "-x": ["s"], "+y": ["a"]}, V, hold_time=0.5)
    k.press("w", 0.0)
    k.press("a", 0.4)
    np.testing.assert_allclose(k.velocity(0.45), (V, V, 0))
    np.testing.assert_allclose(k.velocity(0.6), (0, V, 0))
    k.press("s", 0.7)
    np.testing.assert_allclose(k.velocity(0.8), (-V, V, 0))  # no stepping in hold mode
    np.testing.assert_allclose(k.velocity(1.3), 0.0)


def test_bad_bindings_are_refused():
    with pytest.raises(ValueError):
        KeyboardCommand({"+w": ["w"]}, V)
    with pytest.raises(ValueError):
        KeyboardCommand({"+x": ["w"], "-x": ["w"]}, V)

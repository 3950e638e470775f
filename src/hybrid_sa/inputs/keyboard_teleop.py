"""Keyboard teleop without ROS: terminal bytes -> key names -> a velocity per axis (scripts/keyboard_teleop).

A terminal reports key presses, never releases, so a key sets its axis and the command is held:
with hold_time 0 until the opposite key steps the axis back (+v -> 0 -> -v) or the stop key zeroes
all; with hold_time > 0 each axis falls back to 0 that long after its key's last press (the
terminal's auto-repeat keeps a held key alive once the repeat has started).
"""

import numpy as np

# Escape sequences of xterm-like terminals (normal and application cursor mode).
ESCAPES = {
    b"[A": "up",
    b"[B": "down",
    b"[C": "right",
    b"[D": "left",
    b"OA": "up",
    b"OB": "down",
    b"OC": "right",
    b"OD": "left",
    b"[5~": "page_up",
    b"[6~": "page_down",
    b"[H": "home",
    b"[F": "end",
}
NAMED = {b" ": "space", b"\r": "enter", b"\n": "enter", b"\t": "tab", b"\x7f": "backspace"}


def decode_keys(data):
    """Key names in a chunk of terminal input: letters lower-cased, arrows "up"/"down"/"left"/"right"."""
    keys, i = [], 0
    while i < len(data):
        if data[i : i + 1] == b"\x1b":
            for seq, name in ESCAPES.items():
                if data[i + 1 : i + 1 + len(seq)] == seq:
                    keys.append(name)
                    i += 1 + len(seq)
                    break
            else:
                keys.append("escape")
                i += 1
            continue
        byte = data[i : i + 1]
        keys.append(NAMED.get(byte, byte.decode("latin-1").lower()))
        i += 1
    return keys


class KeyboardCommand:
    """Key presses -> v_in; bindings: {"+x": [keys], ..., "-z": [...], "pick": [...], "stop": [...], "quit": [...]}."""

    AXES = {"x": 0, "y": 1, "z": 2}

    def __init__(self, bindings, speed, hold_time=0.0):
        self.speed = speed
        self.hold_time = hold_time
        self._action = {}
        for action, keys in bindings.items():
            if action not in ("pick", "stop", "quit") and (
                len(action) != 2 or action[0] not in "+-" or action[1] not in self.AXES
            ):
                raise ValueError("keyboard binding %r: expected +x, -x, +y, -y, +z, -z, pick, stop or quit" % action)
            for key in keys:
                key = str(key).lower()
                if key in self._action:
                    raise ValueError("key %r is bound to both %s and %s" % (key, self._action[key], action))
                self._action[key] = action
        self._level = np.zeros(3)  # -1, 0, +1 per axis
        self._pressed_at = np.full(3, -np.inf)

    def press(self, key, t):
        """A key at time t (s); returns its action ("+x", ..., "pick", "stop", "quit") or None if unbound."""
        action = self._action.get(key)
        if action is None or action in ("pick", "quit"):
            return action
        if action == "stop":
            self.stop()
            return action
        axis, sign = self.AXES[action[1]], 1.0 if action[0] == "+" else -1.0
        if self.hold_time > 0.0:
            self._level[axis] = sign
        else:
            self._level[axis] = float(np.clip(self._level[axis] + sign, -1.0, 1.0))
        self._pressed_at[axis] = t
        return action

    def stop(self):
        """Every axis to zero."""
        self._level[:] = 0.0

    def velocity(self, t):
        """v_in at time t: speed per active axis, in {-speed, 0, +speed} each."""
        level = self._level.copy()
        if self.hold_time > 0.0:
            level[t - self._pressed_at > self.hold_time] = 0.0
        return self.speed * level

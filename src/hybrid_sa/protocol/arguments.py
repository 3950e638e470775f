"""Command lines checked before anything runs (issue 34): a wrong argument ends the script with one
line naming it and what is valid (the nearest valid names for a misspelling), exit 2, no traceback.

Parser is argparse with that one-line error; one_of(), positive(), non_negative(), out_file(),
existing_file() and directory() the types of its arguments (--jobs, --batch, --timeout, an output file, ...);
launch_arguments() the arguments a launch file declares, which run_sim and the suites check names
against (roslaunch itself ignores an argument its top-level file does not declare, and refuses one
only for an included file).
"""

import argparse
import difflib
import os
import xml.etree.ElementTree as ET

from hybrid_sa.protocol.provenance import PACKAGE_ROOT

DEFAULT_LAUNCH = ("hybrid_sa", "sim.launch")
BAD_COMMAND_LINE = 2  # argparse's exit status for a bad command line; every script here uses it


def close(word, valid):
    """Up to three of valid that word looks like a misspelling of, nearest first."""
    return difflib.get_close_matches(word, list(valid), n=3, cutoff=0.6)


def nearest(word, valid):
    """'nearest: a, b' when word looks like a misspelling of some of valid, else 'valid: <all>'."""
    near = close(word, valid)
    return "nearest: " + ", ".join(near) if near else "valid: " + ", ".join(sorted(valid))


class Parser(argparse.ArgumentParser):
    """argparse whose errors are one line (argparse's usage lines would push the problem off a narrow
    terminal's last line); an unknown option gets its nearest options, if any are near."""

    def error(self, message):
        if message.startswith("unrecognized arguments: "):
            options = [s for action in self._actions for s in action.option_strings if s.startswith("--")]
            unknown = [w.split("=")[0] for w in message.split(": ", 1)[1].split() if w.startswith("--")]
            hints = ["%s: nearest: %s" % (w, ", ".join(close(w, options))) for w in unknown if close(w, options)]
            message += " (%s)" % "; ".join(hints) if hints else ""
        self.exit(BAD_COMMAND_LINE, "%s: %s (see %s --help)\n" % (self.prog, message, self.prog))


def one_of(valid):
    """An argparse type: the text, which must be one of valid (argparse's own `choices` words its refusal
    differently from one Python to the next; this one says the same everywhere, with the nearest names)."""

    def parse(text):
        if text not in valid:
            raise argparse.ArgumentTypeError("%r: %s" % (text, nearest(text, valid)))
        return text

    return parse


def positive(kind):
    """An argparse type: kind (int or float) of the text, which must be above 0."""
    return _number(kind, "positive", lambda v: v > 0)


def non_negative(kind):
    """An argparse type: kind (int or float) of the text, 0 or above."""
    return _number(kind, "non-negative", lambda v: v >= 0)


def _number(kind, adjective, ok):
    word = "integer" if kind is int else "number"

    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            value = None
        if value is None or not ok(value):  # also refuses nan
            raise argparse.ArgumentTypeError("%r: valid a %s %s" % (text, adjective, word))
        return value

    return parse


def out_file(suffix, replace):
    """An argparse type: a path ending in suffix, in an existing directory (what is written there at the
    end of a session must not fail then); replace False: naming no file yet (nor replace an earlier one)."""

    def parse(text):
        if not text.endswith(suffix):
            raise argparse.ArgumentTypeError("%r: valid a file name ending in %s" % (text, suffix))
        if not os.path.isdir(os.path.dirname(text) or "."):
            raise argparse.ArgumentTypeError("%r: no such directory %s" % (text, os.path.dirname(text)))
        if os.path.exists(text) and not replace:
            raise argparse.ArgumentTypeError("%r exists: give a new name, or move it away" % text)
        return text

    return parse


def existing_file(suffix):
    """An argparse type: the path of an existing file ending in suffix."""

    def parse(text):
        if not (text.endswith(suffix) and os.path.isfile(text)):
            raise argparse.ArgumentTypeError("%r: valid an existing %s file" % (text, suffix))
        return text

    return parse


def directory(text):
    """An argparse type: the path of an existing directory (checked before anything is written there)."""
    if not os.path.isdir(text):
        raise argparse.ArgumentTypeError("%r: no such directory" % text)
    return text


def launch_file(launch):
    """The launch file of ('hybrid_sa', FILE) or (PATH,); None for another package's."""
    if len(launch) == 1:
        return launch[0]
    return os.path.join(PACKAGE_ROOT, "launch", launch[1]) if launch[0] == "hybrid_sa" else None


def launch_arguments(path):
    """{name: default or None} of the arguments a user may give the launch file: its top-level <arg>s
    without a value (roslaunch refuses to override one with a value)."""
    return {a.get("name"): a.get("default") for a in ET.parse(path).getroot().findall("arg") if a.get("value") is None}


def unknown_launch_arguments(names, declared, launch):
    """A problem naming every one of names the launch does not declare, with the nearest declared names
    (all of them when one has none near); None when all are declared. ROS's own special keys (__ns,
    __log, ...) are roslaunch's, not the file's."""
    unknown = [n for n in names if n not in declared and not n.startswith("__")]
    if not unknown:
        return None
    hints = [(n, close(n, declared)) for n in unknown]
    return "%s has no argument %s%s" % (
        launch,
        ", ".join("%r%s" % (n, " (nearest: %s)" % ", ".join(near) if near else "") for n, near in hints),
        "" if all(near for _, near in hints) else "; it has: " + ", ".join(sorted(declared)),
    )

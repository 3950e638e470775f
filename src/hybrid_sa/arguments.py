"""Command lines checked before anything runs (issue 34): a wrong argument ends the script with one
line naming it and what is valid (the nearest valid names for a misspelling), exit 2, no traceback.

Parser is argparse with that one-line error; positive() the type of --jobs, --batch, --timeout;
launch_arguments() the arguments a launch file declares, which run_sim and the suites check names
against (roslaunch itself ignores an argument its top-level file does not declare, and refuses one
only for an included file).
"""
import argparse
import difflib
import os
import xml.etree.ElementTree as ET

from hybrid_sa.provenance import PACKAGE_ROOT

DEFAULT_LAUNCH = ("hybrid_sa", "sim.launch")
BAD_COMMAND_LINE = 2   # argparse's exit status for a bad command line; every script here uses it


def close(word, valid):
    """Up to three of valid that word looks like a misspelling of, nearest first."""
    return difflib.get_close_matches(word, list(valid), n=3, cutoff=0.6)


def nearest(word, valid):
    """'nearest: a, b' when word looks like a misspelling of some of valid, else 'valid: <all>'."""
    near = close(word, valid)
    return "nearest: " + ", ".join(near) if near else "valid: " + ", ".join(sorted(valid))


class Parser(argparse.ArgumentParser):
    """argparse whose errors are one line (argparse's usage lines would push the problem off a narrow
    terminal's last line); an unknown option gets its nearest options."""

    def error(self, message):
        if message.startswith("unrecognized arguments: "):
            options = [s for action in self._actions for s in action.option_strings if s.startswith("--")]
            hints = ["%s: %s" % (w, nearest(w.split("=")[0], options))
                     for w in message.split(": ", 1)[1].split() if w.startswith("--")]
            message += " (%s)" % "; ".join(hints) if hints else ""
        self.exit(BAD_COMMAND_LINE, "%s: %s (see %s --help)\n" % (self.prog, message, self.prog))


def positive(kind):
    """An argparse type: kind (int or float) of the text, which must be above 0."""
    word = "integer" if kind is int else "number"

    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            value = None
        if value is None or not value > 0:   # also refuses nan
            raise argparse.ArgumentTypeError("%r: valid a positive %s" % (text, word))
        return value
    return parse


def launch_file(launch):
    """The launch file of ('hybrid_sa', FILE) or (PATH,); None for another package's."""
    if len(launch) == 1:
        return launch[0]
    return os.path.join(PACKAGE_ROOT, "launch", launch[1]) if launch[0] == "hybrid_sa" else None


def launch_arguments(path):
    """{name: default or None} of the arguments a user may give the launch file: its top-level <arg>s
    without a value (roslaunch refuses to override one with a value)."""
    return {a.get("name"): a.get("default") for a in ET.parse(path).getroot().findall("arg")
            if a.get("value") is None}


def unknown_launch_arguments(names, declared, launch):
    """A problem naming every one of names the launch does not declare, with the nearest declared names
    (all of them when one has none near); None when all are declared. ROS's own special keys (__ns,
    __log, ...) are roslaunch's, not the file's."""
    unknown = [n for n in names if n not in declared and not n.startswith("__")]
    if not unknown:
        return None
    hints = [(n, close(n, declared)) for n in unknown]
    return "%s has no argument %s%s" % (
        launch, ", ".join("%r%s" % (n, " (nearest: %s)" % ", ".join(near) if near else "") for n, near in hints),
        "" if all(near for _, near in hints) else "; it has: " + ", ".join(sorted(declared)))

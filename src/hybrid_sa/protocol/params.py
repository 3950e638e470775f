"""The package's files (config/, found the ROS way) and the nodes' parameter defaults (config/<node>.yaml,
generated from hybrid_sa.protocol.param_schema)."""

import copy
import os

import yaml

from hybrid_sa.protocol.param_schema import read

PACKAGE = "hybrid_sa"


def package_dir():
    """The package's directory, found the ROS way, as roslaunch's $(find hybrid_sa) finds it: rospkg
    over ROS_PACKAGE_PATH (the source package from a devel space, share/hybrid_sa from an install
    space, where config/ and launch/ are installed). Without ROS (no rospkg, or the package on no
    path: plain pytest in a checkout) the source checkout this module lies in."""
    try:
        import rospkg
    except ImportError:
        rospkg = None
    if rospkg is not None:
        try:
            return rospkg.RosPack().get_path(PACKAGE)
        except rospkg.ResourceNotFound:
            pass
    checkout = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", ".."))
    if os.path.exists(os.path.join(checkout, "package.xml")):
        return checkout
    raise RuntimeError(
        "%s: the package is on no ROS_PACKAGE_PATH (source the setup.bash of its devel or install space)" % PACKAGE
    )


# The real path (a devel space's source package may be a directory of symlinks into the checkout).
CONFIG_DIR = os.path.realpath(os.path.join(package_dir(), "config"))


def config_path(*parts):
    """Absolute path of a file under the package's config/ directory."""
    return os.path.join(CONFIG_DIR, *parts)


def load_yaml(path):
    """A YAML file as a dict (an empty file gives {})."""
    with open(path) as f:
        return yaml.safe_load(f) or {}


def load_defaults(name):
    """Defaults of config/<name>.yaml."""
    return load_yaml(config_path(name + ".yaml"))


def node_defaults(name, **overrides):
    """Node `name`'s defaults with these keys replaced, as the node reads them (param_schema.read): for the
    parts of a node built without ROS (the in-process engine's, the tests')."""
    return read(name, merge(load_defaults(name), overrides))


def merge(defaults, overrides):
    """Recursive dict merge: overrides win, nested dicts are merged, defaults are not modified."""
    out = copy.deepcopy(defaults)
    for key, value in (overrides or {}).items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out

"""Parameter defaults: the YAML files under config/ are the one documented place for them."""
import copy
import os

import yaml

CONFIG_DIR = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..", "config"))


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


def merge(defaults, overrides):
    """Recursive dict merge: overrides win, nested dicts are merged, defaults are not modified."""
    out = copy.deepcopy(defaults)
    for key, value in (overrides or {}).items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out

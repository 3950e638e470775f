"""The shipped config/<node>.yaml, generated from the node's schema (hybrid_sa.protocol.param_schema: each
key's default, unit and meaning are declared there once): what roslaunch loads, with the meanings beside
the values for whoever opens the file.

    python3 -m hybrid_sa.protocol.config_yaml            (make params) writes every node's file
    python3 -m hybrid_sa.protocol.config_yaml --check    names each file that differs (test/unit/test_param_schema.py)
"""

import json
import os
import sys
import textwrap

import yaml

from hybrid_sa.protocol.param_schema import NODES, SCHEMAS, Group, List, MapOf
from hybrid_sa.protocol.params import config_path

WIDTH = 116  # characters a line
COMMENT_COLUMN = 30  # where a value's comment starts (later when the value is longer)
NOTE = (
    "Generated from hybrid_sa.protocol.param_schema.SCHEMAS[%r] by `make params`: edit the schema (each key's "
    "type, default, range, unit and meaning), not this file."
)


def scalar(value):
    """A YAML scalar that reads back as this value, type included."""
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, int):
        text = str(value)
    elif isinstance(value, float):
        text = repr(value)
        if "e" in text and "." not in text.split("e")[0]:  # YAML 1.1 reads 1e-05 as a string
            text = text.replace("e", ".0e", 1)
    elif isinstance(value, str):
        plain = (
            value
            and value.strip() == value
            and not any(c in value for c in ":#,[]{}\"'&*!|>%@`")
            and value[0] not in "-?+"
        )
        text = value if plain and yaml.safe_load(value) == value else json.dumps(value)
    else:
        raise TypeError("not a YAML scalar: %r" % (value,))
    assert yaml.safe_load(text) == value and type(yaml.safe_load(text)) is type(value), text
    return text


def flow(value):
    """A value in YAML flow style, on one line."""
    if isinstance(value, dict):
        return "{%s}" % ", ".join("%s: %s" % (key_text(k), flow(v)) for k, v in value.items())
    if isinstance(value, (list, tuple)):
        return "[%s]" % ", ".join(flow(v) for v in value)
    return scalar(value)


def key_text(key):
    return key if key.isidentifier() else json.dumps(key)


def comment(spec):
    """A key's comment: [unit] meaning, led by the choices of a text the meaning does not name."""
    unit = spec.unit or (spec.item.unit if isinstance(spec, List) else "")
    choices = getattr(spec, "choices", None)
    named = not choices or all(c in spec.meaning for c in choices)
    return ("[%s] " % unit if unit else "") + ("" if named else " | ".join(choices) + ": ") + spec.meaning


def commented(line, text, indent):
    """line with text as its comment, wrapped, continuation lines aligned under the first."""
    if not text:
        return [line]
    column = max(COMMENT_COLUMN, len(line) + 2)
    if column > COMMENT_COLUMN + 16:  # a long value: its comment on the lines below
        return [line] + commented(" " * (COMMENT_COLUMN - 2), text, indent)
    wrapped = textwrap.wrap(text, WIDTH - column - 4, break_on_hyphens=False)
    return [line.ljust(column) + "# " + wrapped[0]] + [" " * column + "#   " + w for w in wrapped[1:]]


def heading(text, indent):
    return [" " * indent + "# " + w for w in textwrap.wrap(text, WIDTH - indent - 2, break_on_hyphens=False)]


def entry(key, spec, value, indent):
    """The lines of one key: a scalar or list on one line (or several when long), a group as a block."""
    pad = " " * indent
    if isinstance(spec, Group) and isinstance(value, dict):
        lines = commented("%s%s:" % (pad, key_text(key)), spec.meaning, indent)
        return lines + block(spec, value, indent + 2)
    if isinstance(spec, MapOf) and isinstance(value, dict):
        lines = commented("%s%s:" % (pad, key_text(key)), comment(spec), indent)
        for n, (name, item) in enumerate(value.items()):  # the meanings at the first entry
            lines.append("%s  %s:" % (pad, key_text(name)))
            lines += block(spec.value, item, indent + 4, meanings=n == 0)
        return lines
    if isinstance(spec, List) and isinstance(spec.item, Group) and value:
        lines = commented("%s%s:" % (pad, key_text(key)), comment(spec), indent)
        return lines + ["%s  - %s" % (pad, flow(v)) for v in value]
    line = "%s%s: %s" % (pad, key_text(key), flow(value))
    if len(line) > WIDTH and isinstance(value, (list, tuple)):  # a long list: its items over several lines
        first, *rest = textwrap.wrap(flow(value)[1:-1], WIDTH - indent - len(key) - 3, break_on_hyphens=False)
        lines = ["%s%s: [%s" % (pad, key_text(key), first)] + [" " * (indent + len(key) + 3) + r for r in rest]
        lines[-1] += "]"
        return lines + commented(pad, comment(spec), indent)
    return commented(line, comment(spec), indent)


def block(group, values, indent, meanings=True):
    """The lines of a group's keys, each section's heading above its first key."""
    lines = []
    for key, spec in group.fields.items():
        if key not in values:
            continue
        if key in group.sections:
            lines += heading(group.sections[key], indent)
        lines += (
            entry(key, spec, values[key], indent)
            if meanings
            else ["%s%s: %s" % (" " * indent, key_text(key), flow(values[key]))]
        )
    return lines


def text(name):
    """config/<name>.yaml as the schema gives it."""
    schema = SCHEMAS[name]
    values = schema.defaults()
    missing = [k for k in schema.fields if k not in schema.optional and k not in values]
    if missing:
        raise ValueError("%s: no default for %s" % (name, ", ".join(missing)))
    lines = heading(schema.meaning, 0) + heading(NOTE % name, 0) + block(schema, values, 0)
    out = "\n".join(line.rstrip() for line in lines) + "\n"
    assert yaml.safe_load(out) == values, name
    return out


def differing(names=NODES):
    """The nodes whose shipped config/<node>.yaml is not what their schema gives."""
    out = []
    for name in names:
        path = config_path(name + ".yaml")
        if not os.path.exists(path) or open(path).read() != text(name):
            out.append(name)
    return out


def main(argv=None):
    args = sys.argv[1:] if argv is None else argv
    if args == ["--check"]:
        stale = differing()
        for name in stale:
            print("config/%s.yaml differs from param_schema.SCHEMAS[%r]: make params" % (name, name))
        return 1 if stale else 0
    if args:
        print(__doc__)
        return 2
    for name in NODES:
        with open(config_path(name + ".yaml"), "w") as f:
            f.write(text(name))
    print("config: wrote %s" % ", ".join("config/%s.yaml" % n for n in NODES))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Parameter schemas (hybrid_sa.protocol.param_schema): every shipped YAML is generated from its schema and validates;
the faults of issue 13 are named; a node reads its parameters frozen."""

import glob
import os

import pytest
import yaml

from hybrid_sa.protocol import config_yaml
from hybrid_sa.protocol.orders import SPEED_ORDER, TIMEOUT_ORDER, speed_order_problem, timeout_order_problem
from hybrid_sa.protocol.param_schema import (
    NO_DEFAULT,
    NODES,
    SCHEMAS,
    Group,
    List,
    MapOf,
    ParameterError,
    Params,
    defaults,
    read,
    validate,
)
from hybrid_sa.protocol.params import CONFIG_DIR, load_defaults, merge


def test_every_shipped_node_config_is_the_one_its_schema_gives():
    assert config_yaml.differing() == [], "config/<node>.yaml edited by hand: change the schema, then make params"
    for name in NODES:
        assert load_defaults(name) == defaults(name)


def test_every_node_key_has_a_default_and_the_defaults_validate():
    for name in NODES:
        for key, spec in leaves(SCHEMAS[name]):
            optional = "[]" in key or ".<name>" in key or key in SCHEMAS[name].optional
            assert optional or spec.defaults() is not NO_DEFAULT, "%s: %s has no default" % (name, key)
        validate(name, defaults(name))


def test_a_node_reads_its_parameters_frozen_and_by_name():
    p = read("ur_control", load_defaults("ur_control"))
    assert isinstance(p, Params) and p.max_speed == 0.5 and p.arm.damping == 0.05 and p.wait_for == ()
    with pytest.raises(AttributeError):
        p.max_speed = 1.0
    with pytest.raises(AttributeError, match="no parameter 'max_sped'"):
        _ = p.max_sped
    assert p.replace(max_speed=0.4).max_speed == 0.4 and p.max_speed == 0.5
    assert p.as_dict() == load_defaults("ur_control")
    keys = read("keyboard_teleop", load_defaults("keyboard_teleop")).keys  # no names: a read-only mapping
    assert keys["+x"] == ("w", "up")
    with pytest.raises(TypeError):
        keys["+x"] = ("q",)
    sc = read("sc", load_defaults("sc"))
    assert sc.profiles["not_attracted"].m_close == 8.0 and "linear" not in sc


def test_every_node_config_has_a_schema_and_validates():
    names = sorted(os.path.splitext(os.path.basename(p))[0] for p in glob.glob(os.path.join(CONFIG_DIR, "*.yaml")))
    assert sorted(SCHEMAS) == names
    for name in names:
        validate(name, load_defaults(name))


@pytest.mark.parametrize("path", sorted(glob.glob(os.path.join(CONFIG_DIR, "maps", "*.yaml"))))
def test_a_map_modes_values_are_node_parameters_that_validate_over_the_defaults(path):
    with open(path) as f:
        overlay = yaml.safe_load(f)
    assert overlay and set(overlay) <= set(SCHEMAS)
    for node, values in overlay.items():
        validate(node, merge(load_defaults(node), values))


@pytest.mark.parametrize(
    "name, override, key, allowed",
    [
        ("ca", {"inscribed_radius": -0.07}, "inscribed_radius", "(0.0, 0.5] m"),
        ("sc", {"max_speed": -0.5}, "max_speed", "(0.0, 2.0] m/s"),
        ("blend", {"max_speed": -0.5}, "max_speed", "(0.0, 2.0] m/s"),
        ("blend", {"timeout": -0.25}, "timeout", "(0.0, 5.0] s"),
        ("octomap", {"resolution": -0.01}, "resolution", "[0.001, 1.0] m"),
        ("ca", {"samples": "abc"}, "samples", "a list of 2 items"),
        ("ca", {"samples": [21, "abc"]}, "samples[1]", "an integer"),
        ("keyboard_teleop", {"tick_rate": 0}, "tick_rate", "[1.0, 1000.0] Hz"),
        ("ca", {"inscribed_raduis": 0.07}, "inscribed_raduis", "no such parameter"),
        ("ur_control", {"arm": {"dampng": 0.1}}, "arm.dampng", "no such parameter"),
        ("sc", {"wait_for_weights": "yes"}, "wait_for_weights", "'auto'"),
        ("sim_input", {"error_index": 7}, "error_index", "[-2, 2]"),
        ("ca", {"debug_markers": 1}, "debug_markers", "true or false"),
        ("ur_control", {"max_speed": float("nan")}, "max_speed", "a number"),
    ],
)
def test_a_bad_value_is_named_with_its_key_value_and_range(name, override, key, allowed):
    with pytest.raises(ParameterError) as e:
        validate(name, merge(load_defaults(name), override))
    message = str(e.value)
    assert message.startswith(name + " parameters: " + key + " = ")
    assert allowed in message


def test_ints_pass_as_floats_but_bools_do_not():
    validate("ur_control", merge(load_defaults("ur_control"), {"tick_rate": 30}))
    with pytest.raises(ParameterError):
        validate("ur_control", merge(load_defaults("ur_control"), {"tick_rate": True}))


def test_the_shipped_timeouts_are_in_order_and_a_wrong_order_is_named():
    shipped = {key: load_defaults(key.split("/")[0])[key.split("/")[1]] for key in TIMEOUT_ORDER}
    assert timeout_order_problem(shipped) is None
    assert (
        timeout_order_problem({"sc/weights_wait": 0.2, "ur_control/lockstep_timeout": 1.0}) is None
    )  # a graph without blend
    problem = timeout_order_problem(dict(shipped, **{"blend/timeout": 0.9}))
    assert problem.startswith("blend/timeout (0.9 s) must be below blend/user_timeout (0.8 s)")
    problem = timeout_order_problem(dict(shipped, **{"sc/weights_wait": 0.3}))
    assert problem.startswith("sc/weights_wait (0.3 s) must be below blend/timeout (0.25 s)")


def test_the_shipped_speed_limits_are_ordered_and_a_downstream_limit_below_an_upstream_one_is_named():
    shipped = {key: load_defaults(key.split("/")[0])[key.split("/")[1]] for stage in SPEED_ORDER for key in stage}
    assert speed_order_problem(shipped) is None
    assert speed_order_problem({"sc/max_speed": 0.5, "ur_control/max_speed": 0.6}) is None  # arch:=sc: no CA, no blend
    problem = speed_order_problem(dict(shipped, **{"blend/max_speed": 0.4}))
    assert problem.startswith("ca/max_speed (0.5 m/s) must be at most blend/max_speed (0.4 m/s)")
    # a stage skipped (no CA in this graph) still orders what is around it
    problem = speed_order_problem({"myo_control/max_speed": 0.6, "ur_control/max_speed": 0.5})
    assert problem.startswith("myo_control/max_speed (0.6 m/s) must be at most ur_control/max_speed (0.5 m/s)")


def leaves(spec, key=""):
    """(key, spec) of every named parameter of a schema, nested groups included."""
    if isinstance(spec, Group):
        return [leaf for k, s in spec.fields.items() for leaf in leaves(s, key + "." + k if key else k)]
    if isinstance(spec, MapOf):
        return leaves(spec.value, key + ".<name>")
    if isinstance(spec, List) and isinstance(spec.item, Group):
        return [(key, spec)] + leaves(spec.item, key + "[]")
    return [(key, spec)]


def test_every_parameter_says_what_it_means():
    for name, schema in SCHEMAS.items():
        for key, spec in leaves(schema):
            assert spec.meaning, "%s: %s has no meaning in the schema" % (name, key)

"""Node parameters: config/<node>.yaml defaults overridden by the node's private namespace, checked
against the node's schema (hybrid_sa.protocol.param_schema) and read as its frozen Params: a bad value stops
the node at start."""

import rospy

from hybrid_sa.protocol.orders import SPEED_ORDER, TIMEOUT_ORDER, speed_order_problem, timeout_order_problem
from hybrid_sa.protocol.param_schema import ParameterError, read
from hybrid_sa.protocol.params import load_defaults, merge


def exit_on_bad_configuration(message):
    """Log the problem as fatal and exit non-zero (roslaunch shows the exit code; required nodes end the launch)."""
    rospy.logfatal("%s: bad configuration: %s", rospy.get_name(), message)
    raise SystemExit(2)


def node_params(name):
    """config/<name>.yaml merged with whatever the parameter server holds under ~ (launch, rosparam), validated,
    as the node's frozen Params (p.max_speed)."""
    # A node takes no other command-line argument than ROS's name:=value (rospy would ignore a stray word).
    stray = rospy.myargv()[1:]
    if stray:
        exit_on_bad_configuration(
            "unexpected arguments %s: a node takes only remappings (name:=new_name) and "
            "private parameters (_key:=value, a key of config/%s.yaml)" % (" ".join(stray), name)
        )
    try:
        return read(name, merge(load_defaults(name), rospy.get_param("~", {})))
    except ParameterError as e:
        exit_on_bad_configuration(str(e))


def check_timeout_order(own, params, others):
    """The cross-node timeouts (orders.TIMEOUT_ORDER) of this node (`own`, its params) and of the nodes
    `others` (sim.launch's names, resolved in this namespace), read from the parameter server; a node
    whose parameters are not there (not in this graph) is skipped. Exits on a wrong order."""
    problem = timeout_order_problem(cross_node_values(TIMEOUT_ORDER, own, params, others))
    if problem:
        exit_on_bad_configuration(problem)


def check_speed_order(own, params):
    """The same for the cross-node speed limits (orders.SPEED_ORDER), of every node in that order."""
    keys = [k for stage in SPEED_ORDER for k in stage]
    problem = speed_order_problem(cross_node_values(keys, own, params, {k.split("/")[0] for k in keys}))
    if problem:
        exit_on_bad_configuration(problem)


def cross_node_values(keys, own, params, others):
    """{"node/key": value} of the keys: this node's from params, the others' from the server when there."""
    values = {}
    for key in keys:
        node, param = key.split("/")
        if node == own:
            values[key] = getattr(params, param)
        elif node in others and rospy.has_param(rospy.resolve_name(node) + "/" + param):
            values[key] = rospy.get_param(rospy.resolve_name(node) + "/" + param)
    return values

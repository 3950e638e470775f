"""Node parameters: config/<name>.yaml defaults overridden by the node's private namespace, checked
against the node's schema (hybrid_sa.param_schema): a bad value stops the node at start."""
import rospy

from hybrid_sa.param_schema import ParameterError, validate
from hybrid_sa.params import load_defaults, merge
from hybrid_sa.tick_protocol import timeout_order_problem, TIMEOUT_ORDER


def exit_on_bad_configuration(message):
    """Log the problem as fatal and exit non-zero (roslaunch shows the exit code; required nodes end the launch)."""
    rospy.logfatal("%s: bad configuration: %s", rospy.get_name(), message)
    raise SystemExit(2)


def node_params(name):
    """config/<name>.yaml merged with whatever the parameter server holds under ~ (launch, rosparam), validated."""
    try:
        return validate(name, merge(load_defaults(name), rospy.get_param("~", {})))
    except ParameterError as e:
        exit_on_bad_configuration(str(e))


def check_timeout_order(own, params, others):
    """The cross-node timeouts (TIMEOUT_ORDER) of this node (schema name `own`, its params) and of the
    graph's other nodes, {schema name: resolved node name}, read from the parameter server; a node
    whose parameters are not there (not in this graph) is skipped. Exits on a wrong order."""
    values = {}
    for key in TIMEOUT_ORDER:
        schema, param = key.split("/")
        if schema == own:
            values[key] = params[param]
        elif schema in others and rospy.has_param(others[schema] + "/" + param):
            values[key] = rospy.get_param(others[schema] + "/" + param)
    problem = timeout_order_problem(values)
    if problem:
        exit_on_bad_configuration(problem)

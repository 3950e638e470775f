"""Node parameters: config/<name>.yaml defaults overridden by the node's private namespace."""
import rospy

from hybrid_sa.params import load_defaults, merge


def node_params(name):
    """config/<name>.yaml merged with whatever the parameter server holds under ~ (launch, rosparam)."""
    return merge(load_defaults(name), rospy.get_param("~", {}))

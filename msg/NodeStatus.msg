# A node's status code (hybrid_sa.protocol.status; docs/architecture.md "Status codes"), on the node's ~status:
# latched, one message each time the code or its subject changes (a cause that holds is not repeated).
Header header   # stamp: the tick (or the message) that changed it; else the node's clock at the change
string node     # the kind of node (its name in sim.launch): ca, blend, sc, ur_control, octomap, goal_detector, ...
int8 code       # 0 OK; else a cause of the node's enum (e.g. hybrid_sa.protocol.status.CAStatus)
string name     # the code's name, e.g. NO_SAFE_TRAJECTORY
string detail   # what the node's log line says of it (the rejected input, the missing goal, ...)

"""hybrid_sa: hybrid shared autonomy (goal prediction + assistance, collision avoidance, blend).

Layers, top to bottom (.importlinter; a layer imports only those below it):
  campaigns   suites, sweeps, the study, sensitivity and calibration, reports, publishing (ROS-free)
  ros         the nodes (rospy) and the in-process engine that runs them without a master
  sim         the PyBullet simulation of the UR10, its gripper, camera and worlds
  control | perception | inputs | visualization
              the thesis's equations: prediction, assistance, avoidance, blend (control); tags, OctoMap,
              self-filter, live map (perception); MYO, keys, simulated user and operator (inputs); rviz's
              markers (visualization); independent of each other
  protocol    parameters and their schema, the tick protocol, trial rules, worlds, provenance
Only hybrid_sa.ros imports rospy.
"""

# sim4, two narrow side passages (thesis 3.5, Fig. 3.13 right): a central block and two side blocks
# at x 0.63-0.73 leave one 0.20 m passage in front of each goal (y in [0.15, 0.35] and
# [-0.35, -0.15], centred on the cubes' y = +-0.25). Passages of sim3 and sim4 follow one rule, the
# thesis's "just big enough for the gripper to pass with the collision avoidance but they need a
# precise straight path": the CA's footprint (2 x its 0.07 m inscribed radius) plus 3 cm a side, a
# 6 cm band of centre positions (sim4 had 0.24 m passages, widened after the hybrid failed at 0.20 m:
# chosen by the outcome, so reverted, issue 14). The passages are off the straight line from the
# start: the gripper has to be lined up before entering one. The side blocks reach the workspace's
# y limits (+-0.60).
# Dimensions and frames: see sim1_central.yaml.
name: sim4
table: {center: [0.6, 0.0, -0.025], size: [1.6, 1.6, 0.05], height: 0.75}   # box; top face z = 0
robot:
  gripper_start: [0.40, 0.0, 0.12]    # gripper (grasp centre) at the start of the trial, pointing down
  park: [0.40, 0.0, 0.85]             # above the costmap z-range while the first cloud is taken
  workspace: {min: [0.25, -0.60, 0.04], max: [1.15, 0.60, 0.80]}   # box the gripper's commands stay in
goals:                                # cubes: id, tag36h11 id, centre, side; box0 left (+y), box1 right
  - {id: box0, tag_id: 0, position: [0.95, 0.25, 0.035], size: 0.07}
  - {id: box1, tag_id: 1, position: [0.95, -0.25, 0.035], size: 0.07}
obstacles:                            # parallelepipeds, 0.25 tall: centre 0.30 wide, sides 0.25
  - {name: block_center, shape: box, position: [0.68, 0.0, 0.125], size: [0.10, 0.30, 0.25]}
  - {name: block_left, shape: box, position: [0.68, 0.475, 0.125], size: [0.10, 0.25, 0.25]}
  - {name: block_right, shape: box, position: [0.68, -0.475, 0.125], size: [0.10, 0.25, 0.25]}
camera:                               # Kinect-like, opposite the robot, looking down at the table
  position: [1.45, 0.0, 0.95]
  target: [0.70, 0.0, 0.0]
  width: 640
  height: 480
  vertical_fov_deg: 58.0
  near: 0.3
  far: 4.0

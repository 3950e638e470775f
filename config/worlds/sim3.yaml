# sim3, narrow central passage (thesis 3.5, Fig. 3.13 left): a wall across the table at x 0.63-0.73
# with one 0.20 m gap on the centre line, so every path goes through the middle. The gap follows the
# passage rule of sim4.yaml: the CA's footprint (2 x its 0.07 m inscribed radius) plus 3 cm a side,
# passable only on a precise straight line with the avoidance. The wall reaches the workspace's y limits (+-0.60).
# Dimensions and frames: see sim1_central.yaml.
name: sim3
table: {center: [0.6, 0.0, -0.025], size: [1.6, 1.6, 0.05], height: 0.75}   # box; top face z = 0
robot:
  gripper_start: [0.40, 0.0, 0.12]    # gripper (grasp centre) at the start of the trial, pointing down
  park: [0.40, 0.0, 0.85]             # above the costmap z-range while the first cloud is taken
  workspace: {min: [0.25, -0.60, 0.04], max: [1.15, 0.60, 0.80]}   # box the gripper's commands stay in
goals:                                # cubes: id, tag36h11 id, centre, side; box0 left (+y), box1 right
  - {id: box0, tag_id: 0, position: [0.95, 0.25, 0.035], size: 0.07}
  - {id: box1, tag_id: 1, position: [0.95, -0.25, 0.035], size: 0.07}
obstacles:                            # parallelepipeds 0.10 x 0.50 x 0.25, gap y in [-0.10, 0.10]
  - {name: wall_left, shape: box, position: [0.68, 0.35, 0.125], size: [0.10, 0.50, 0.25]}
  - {name: wall_right, shape: box, position: [0.68, -0.35, 0.125], size: [0.10, 0.50, 0.25]}
camera:                               # Kinect-like, opposite the robot, looking down at the table
  position: [1.45, 0.0, 0.95]
  target: [0.70, 0.0, 0.0]
  width: 640
  height: 480
  vertical_fov_deg: 58.0
  near: 0.3
  far: 4.0

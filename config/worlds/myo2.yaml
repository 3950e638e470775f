# MYO experiment 2 (thesis 3.6.2, Fig. 3.22): full 3D control, success within 3 cm of the target on
# top of the cube. The thesis does not draw this workspace; here a smaller parallelepiped stands left
# of the centre line, in front of box0 (the obstacle the thesis blames for box0's longer times).
# Dimensions and frames: see sim1_central.yaml.
name: myo2
table: {center: [0.6, 0.0, -0.025], size: [1.6, 1.6, 0.05], height: 0.75}   # box; top face z = 0
robot:
  gripper_start: [0.40, 0.0, 0.12]    # gripper (grasp centre) at the start of the trial, pointing down
  park: [0.40, 0.0, 0.85]             # above the costmap z-range while the first cloud is taken
  workspace: {min: [0.25, -0.60, 0.04], max: [1.15, 0.60, 0.80]}   # box the gripper's commands stay in
goals:                                # cubes: id, tag36h11 id, centre, side; box0 left (+y), box1 right
  - {id: box0, tag_id: 0, position: [0.95, 0.25, 0.035], size: 0.07}
  - {id: box1, tag_id: 1, position: [0.95, -0.25, 0.035], size: 0.07}
obstacles:                            # parallelepiped 0.10 x 0.20 x 0.25, centre at y 0.10
  - {name: block0, shape: box, position: [0.70, 0.10, 0.125], size: [0.10, 0.20, 0.25]}
camera:                               # Kinect-like, opposite the robot, looking down at the table
  position: [1.45, 0.0, 0.95]
  target: [0.70, 0.0, 0.0]
  width: 640
  height: 480
  vertical_fov_deg: 58.0
  near: 0.3
  far: 4.0

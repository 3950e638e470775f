# A post only the forearm would hit (issue 19): on the straight way to box1 the grasp centre passes it at
# 0.09 m in the plane (outside the inscribed radius, inside the inflation: the planar CA only pays a graded
# cost), while the forearm, trailing the wrist on the robot's right, sweeps through its top (0.32 m; forearm
# spheres' bottom about 0.25-0.29 m there: hybrid_sa.control.arm_model FK along that line).
# Dimensions and frames: see sim1_central.yaml; made for the volumetric CA (issue 19, config/experiments/volumetric.yaml).
name: forearm_post
table: {center: [0.6, 0.0, -0.025], size: [1.6, 1.6, 0.05], height: 0.75}   # box; top face z = 0
robot:
  gripper_start: [0.40, 0.0, 0.12]    # gripper (grasp centre) at the start of the trial, pointing down
  park: [0.40, 0.0, 0.85]             # above the costmap z-range while the first cloud is taken
  workspace: {min: [0.25, -0.60, 0.04], max: [1.15, 0.60, 0.80]}   # box the gripper's commands stay in
goals:                                # cubes: id, tag36h11 id, centre, side; box0 left (+y), box1 right
  - {id: box0, tag_id: 0, position: [0.95, 0.25, 0.035], size: 0.07}
  - {id: box1, tag_id: 1, position: [0.95, -0.25, 0.035], size: 0.07}
obstacles:
  - {name: post0, shape: box, position: [0.67, -0.30, 0.16], size: [0.10, 0.10, 0.32]}
camera:                               # Kinect-like, opposite the robot, looking down at the table
  position: [1.45, 0.0, 0.95]
  target: [0.70, 0.0, 0.0]
  width: 640
  height: 480
  vertical_fov_deg: 58.0
  near: 0.3
  far: 4.0

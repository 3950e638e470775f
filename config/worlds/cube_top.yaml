# The goal-collision case of thesis 3.6.2 in 3D (issue 19): each cube stands on a pedestal (0.15 m), so its
# grasp target (top face + pick_offset 0.05: z 0.27) is above the start height (0.12) and a user aiming at it
# in 3D (sim_input z_control) rises along the way and reaches the cube's side below its top. The planar CA's
# goal square clears cube and pedestal from the 2D map; the volumetric CA keeps them outside the grasp column.
# Dimensions and frames: see sim1_central.yaml; made for the volumetric CA (issue 19, config/experiments/volumetric.yaml).
name: cube_top
table: {center: [0.6, 0.0, -0.025], size: [1.6, 1.6, 0.05], height: 0.75}   # box; top face z = 0
robot:
  gripper_start: [0.40, 0.0, 0.12]    # gripper (grasp centre) at the start of the trial, pointing down
  park: [0.40, 0.0, 0.85]             # above the costmap z-range while the first cloud is taken
  workspace: {min: [0.25, -0.60, 0.04], max: [1.15, 0.60, 0.80]}   # box the gripper's commands stay in
goals:                                # cubes: id, tag36h11 id, centre, side; box0 left (+y), box1 right
  - {id: box0, tag_id: 0, position: [0.95, 0.25, 0.185], size: 0.07}
  - {id: box1, tag_id: 1, position: [0.95, -0.25, 0.185], size: 0.07}
obstacles:
  - {name: pedestal0, shape: box, position: [0.95, 0.25, 0.075], size: [0.09, 0.09, 0.15]}
  - {name: pedestal1, shape: box, position: [0.95, -0.25, 0.075], size: [0.09, 0.09, 0.15]}
camera:                               # Kinect-like, opposite the robot, looking down at the table
  position: [1.45, 0.0, 0.95]
  target: [0.70, 0.0, 0.0]
  width: 640
  height: 480
  vertical_fov_deg: 58.0
  near: 0.3
  far: 4.0

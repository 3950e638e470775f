# sim1/sim2, central configuration (thesis Fig. 3.4 left): one hexagonal prism between the gripper's
# start and the two cubes, near the table's centre line. Frames: hybrid_sa/protocol/world.py (origin on the
# table top under the UR10 base, x away from the robot, y left, z up; positions are body centres).
# Dimensions (shared by every world): table 1.6 x 1.6 m, top at z = 0, 0.75 m above the floor, the
# UR10 base at x = 0 on it (reach 1.3 m). Cubes 0.07 m with their tag36h11 on the whole top face
# (black square 0.056 m), centres 0.95 m out and 0.25 m to either side. Gripper start 0.40 m out,
# its grasp centre at z 0.12 (finger tips at 0.10, above the cubes' tops at 0.07; with pick_offset
# 0.05 the cubes' targets are at that height too). Obstacles 0.25 m tall: above the palm's top
# (z 0.24) at the working height, so the gripper must go around them; the wrist stays above them.
name: sim1_central
table: {center: [0.6, 0.0, -0.025], size: [1.6, 1.6, 0.05], height: 0.75}   # box; top face z = 0
robot:
  gripper_start: [0.40, 0.0, 0.12]    # gripper (grasp centre) at the start of the trial, pointing down
  park: [0.40, 0.0, 0.85]             # above the costmap z-range while the first cloud is taken
  workspace: {min: [0.25, -0.60, 0.04], max: [1.15, 0.60, 0.80]}   # box the gripper's commands stay in
goals:                                # cubes: id, tag36h11 id, centre, side; box0 left (+y), box1 right
  - {id: box0, tag_id: 0, position: [0.95, 0.25, 0.035], size: 0.07}
  - {id: box1, tag_id: 1, position: [0.95, -0.25, 0.035], size: 0.07}
obstacles:                            # hexagonal prism: circumradius 0.07, 0.25 tall
  - {name: prism0, shape: hexagonal_prism, position: [0.68, 0.0, 0.125], radius: 0.07, height: 0.25}
camera:                               # Kinect-like, opposite the robot, looking down at the table
  position: [1.45, 0.0, 0.95]
  target: [0.70, 0.0, 0.0]
  width: 640
  height: 480
  vertical_fov_deg: 58.0
  near: 0.3
  far: 4.0

# Issue 33: sim3's wall and 0.20 m central gap (x 0.63-0.73, gap y in [-0.10, 0.10]) with a block sliding back
# and forth across the gripper's way out of the gap, for the static map (the block where the first cloud saw
# it) against the live one. dyn_slide05/10/20 differ only in the block's speed and when it sets off.
# Block 0.06 (x) x 0.10 (y) x 0.25: as tall as the walls, so in the costmap's z band (0.02-0.5); 0.06 deep
# so that it fits between the wall and the cubes.
# Where: beyond the wall, centre x 0.80 (x 0.77-0.83): 4 cm behind the wall (no room for the gripper
# between them: while the block passes behind the gap the gripper waits in it, its 0.07 m CA footprint
# keeps it 7 cm off the block at x <= 0.70) and 8.5 cm before the cubes' faces (x 0.915), so it never
# touches them. Beyond rather than in front of the wall: the camera (x 1.45) sees the whole block there
# (in front only its top shows over the wall), and the gripper gets there after 2-4 s, not in its first second.
# The straight path start (0.40, 0) -> gap (0.68, 0) -> box0 (0.95, 0.25) crosses x 0.80 at y 0.111, 0.443 m
# from the start: a gripper at 0.1-0.2 m/s gets there at 2.2-4.4 s (3.0 s at 0.15 m/s).
# Sweep y in [-0.16, 0.38]: at either end the block keeps 0.14 m (twice the CA's inscribed radius) from that
# path, so a gripper can pass with its footprint and as much again to spare while the block is away; the
# block touches the path's CA band (< 0.07 m from it) for y in (-0.065, 0.285). At y -0.16 (behind
# wall_right, where the first cloud sees it: the static map's copy is off the path) it waits until
# motion.start, then bounces along y.
# At 0.20 m/s it sets off at 1.65 s so that its centre crosses the path (0.271 m from y -0.16: 1.355 s) at
# 3.0 s, mid-window; in the path's CA band 2.125-3.875 s, back across 2.7 s later (a leg is 0.54 m, 2.7 s).
# Dimensions and frames: see sim1_central.yaml.
name: dyn_slide20
table: {center: [0.6, 0.0, -0.025], size: [1.6, 1.6, 0.05], height: 0.75}   # box; top face z = 0
robot:
  gripper_start: [0.40, 0.0, 0.12]    # gripper (grasp centre) at the start of the trial, pointing down
  park: [0.40, 0.0, 0.85]             # above the costmap z-range while the first cloud is taken
  workspace: {min: [0.25, -0.60, 0.04], max: [1.15, 0.60, 0.80]}   # box the gripper's commands stay in
goals:                                # cubes: id, tag36h11 id, centre, side; box0 left (+y), box1 right
  - {id: box0, tag_id: 0, position: [0.95, 0.25, 0.035], size: 0.07}
  - {id: box1, tag_id: 1, position: [0.95, -0.25, 0.035], size: 0.07}
obstacles:                            # sim3's walls (0.10 x 0.50 x 0.25) and the slider
  - {name: wall_left, shape: box, position: [0.68, 0.35, 0.125], size: [0.10, 0.50, 0.25]}
  - {name: wall_right, shape: box, position: [0.68, -0.35, 0.125], size: [0.10, 0.50, 0.25]}
  - {name: slider, shape: box, position: [0.80, -0.16, 0.125], size: [0.06, 0.10, 0.25],
     motion: {through: [[0.80, 0.38, 0.125]], speed: 0.20, start: 1.65, mode: bounce}}
camera:                               # Kinect-like, opposite the robot, looking down at the table
  position: [1.45, 0.0, 0.95]
  target: [0.70, 0.0, 0.0]
  width: 640
  height: 480
  vertical_fov_deg: 58.0
  near: 0.3
  far: 4.0

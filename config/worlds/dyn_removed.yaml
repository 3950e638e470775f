# Issue 33: an obstacle blocking the direct path is removed mid-trial on the open table (sim1_central's table,
# cubes and prism, the prism on the straight path to box0 and removed at 1.0 s). The static map keeps its
# cells (built from the first cloud, at 0 s: the CA avoids a ghost); a live map must clear them (ray casting:
# an occupied voxel at the clamping maximum 0.97 needs ~9 misses of 0.4 to fall below 0.5, ~0.9 s of frames
# at 10 Hz).
# Prism as sim1_central's (circumradius 0.07, 0.25 tall: in the costmap's z band 0.02-0.5), its centre on the
# straight line start (0.40, 0) -> box0 (0.95, 0.25) (0.604 m), 0.40 m along it: (0.764, 0.166).
# When: at 1.0 s a gripper at 0.1-0.2 m/s is 0.10-0.20 m along, 0.23-0.13 m from the prism's surface (its
# 0.07 m CA footprint still short of it): the prism is gone before any gripper reaches it, so what follows
# is the map's doing alone (straight on with a cleared map, round the ghost with the static one).
# Room: 0.204 m from box0's centre, 0.134 m from its pick target's column to the prism, so the CA's footprint
# fits at the target with 6 cm to spare and the gripper can go round the ghost on either side; the prism
# stays out of box0's clear square (half side 0.065: x >= 0.885), which must not erase it.
# dyn_appear.yaml is the converse: the same prism there, absent until 1.0 s.
# Dimensions and frames: see sim1_central.yaml.
name: dyn_removed
table: {center: [0.6, 0.0, -0.025], size: [1.6, 1.6, 0.05], height: 0.75}   # box; top face z = 0
robot:
  gripper_start: [0.40, 0.0, 0.12]    # gripper (grasp centre) at the start of the trial, pointing down
  park: [0.40, 0.0, 0.85]             # above the costmap z-range while the first cloud is taken
  workspace: {min: [0.25, -0.60, 0.04], max: [1.15, 0.60, 0.80]}   # box the gripper's commands stay in
goals:                                # cubes: id, tag36h11 id, centre, side; box0 left (+y), box1 right
  - {id: box0, tag_id: 0, position: [0.95, 0.25, 0.035], size: 0.07}
  - {id: box1, tag_id: 1, position: [0.95, -0.25, 0.035], size: 0.07}
obstacles:                            # hexagonal prism: circumradius 0.07, 0.25 tall, removed at 1.0 s
  - {name: prism0, shape: hexagonal_prism, position: [0.764, 0.166, 0.125], radius: 0.07, height: 0.25, remove: 1.0}
camera:                               # Kinect-like, opposite the robot, looking down at the table
  position: [1.45, 0.0, 0.95]
  target: [0.70, 0.0, 0.0]
  width: 640
  height: 480
  vertical_fov_deg: 58.0
  near: 0.3
  far: 4.0

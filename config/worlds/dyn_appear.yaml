# Issue 33: an obstacle appears mid-trial in the gripper's way on the open table (sim1_central's table, cubes
# and prism, the prism absent until 1.0 s and placed on the straight path to box0). The static map (the
# first cloud, at 0 s) never has it; a live map must take it in before the gripper gets there.
# Prism as sim1_central's (circumradius 0.07, 0.25 tall: in the costmap's z band 0.02-0.5), its centre on the
# straight line start (0.40, 0) -> box0 (0.95, 0.25) (0.604 m), 0.40 m along it: (0.764, 0.166).
# When: at 1.0 s a gripper at 0.2 m/s is 0.20 m along, 0.13 m from the prism's surface (its 0.07 m CA
# footprint 6 cm short of it: 0.3 s at that speed, 0.1-0.2 s of which the live map's latency takes); at
# 0.1 m/s it is 0.23 m from it (1.6 s). So no gripper of 0.1-0.2 m/s is on the prism when it appears (it
# would then be an overlap, not an obstacle to avoid), yet the fast one has little time: what the live
# map's latency costs. Later than 1.0 s the fast gripper would be there already.
# Room: 0.204 m from box0's centre, 0.134 m from its pick target's column to the prism, so the CA's footprint
# fits at the target with 6 cm to spare and the gripper can go round the prism on either side; the prism
# stays out of box0's clear square (half side 0.065: x >= 0.885), which must not erase it.
# dyn_removed.yaml is the converse: the same prism there from the start, removed at 1.0 s.
# Dimensions and frames: see sim1_central.yaml.
name: dyn_appear
table: {center: [0.6, 0.0, -0.025], size: [1.6, 1.6, 0.05], height: 0.75}   # box; top face z = 0
robot:
  gripper_start: [0.40, 0.0, 0.12]    # gripper (grasp centre) at the start of the trial, pointing down
  park: [0.40, 0.0, 0.85]             # above the costmap z-range while the first cloud is taken
  workspace: {min: [0.25, -0.60, 0.04], max: [1.15, 0.60, 0.80]}   # box the gripper's commands stay in
goals:                                # cubes: id, tag36h11 id, centre, side; box0 left (+y), box1 right
  - {id: box0, tag_id: 0, position: [0.95, 0.25, 0.035], size: 0.07}
  - {id: box1, tag_id: 1, position: [0.95, -0.25, 0.035], size: 0.07}
obstacles:                            # hexagonal prism: circumradius 0.07, 0.25 tall, absent before 1.0 s
  - {name: prism0, shape: hexagonal_prism, position: [0.764, 0.166, 0.125], radius: 0.07, height: 0.25, appear: 1.0}
camera:                               # Kinect-like, opposite the robot, looking down at the table
  position: [1.45, 0.0, 0.95]
  target: [0.70, 0.0, 0.0]
  width: 640
  height: 480
  vertical_fov_deg: 58.0
  near: 0.3
  far: 4.0

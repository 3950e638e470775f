# sim.launch map:=live (issue 33): the values that make the static map (thesis 2.3.1: built once, from the
# first cloud, the gripper parked) a live one; loaded after every node's own config, before params:=.
ur_control:
  camera:
    rate: 10.0               # [Hz sim] a frame every 6th control tick (60 Hz), the same ticks in every run
octomap:
  first_map_only: false      # every frame is inserted
  self_filter:
    enabled: true            # the arm and the gripper are not marked (their beams still clear)
  downsample: true           # one point per voxel before insertion
  crop:
    enabled: true            # only the costmap's box is updated: a cloud in 100 ms (issue 33)
ca:
  first_map_only: false      # the newest map

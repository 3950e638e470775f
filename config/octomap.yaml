# OctoMap node (scripts/octomap): camera cloud -> OctoMap -> projected 2D map, as octomap_server.
# Generated from hybrid_sa.protocol.param_schema.SCHEMAS['octomap'] by `make params`: edit the schema (each key's
# type, default, range, unit and meaning), not this file.
frame_id: world               # fixed frame of the tree and the map
resolution: 0.01              # [m] voxel side (octomap_server: resolution)
sensor_model:                 # octomap_server's defaults
  hit: 0.7                    # P(occupied | beam ends in the voxel)
  miss: 0.4                   # P(occupied | beam passes through)
  min: 0.12                   # lower clamping threshold of the log-odds
  max: 0.97                   # upper clamping threshold of the log-odds
  max_range: 3.5              # [m] beams longer than this are cut there and only clear space (-1: no limit)
pointcloud_min_z: -0.05       # [m] world z; pass-through before insertion, lower end: drops the floor and the
                              #   table's sides
pointcloud_max_z: 1.5         # [m] world z; pass-through before insertion, upper end (the table top is kept: its
                              #   beams clear the space above it)
occupancy_min_z: 0.02         # [m] world z; projection z-range, lower end: above the table top (z = 0)
occupancy_max_z: 0.5          # [m] world z; projection z-range, upper end: below the gripper parked for the first
                              #   cloud (thesis 2.3.1)
first_map_only: true          # static map (thesis): only the first valid cloud; false: every cloud
self_filter:                  # live map: the robot's own points (its URDF's link shapes, grown) are not marked,
                              #   their beams still clear space (hybrid_sa.perception.self_filter)
  enabled: false              # remove the robot's own points before insertion
  padding: 0.02               # [m] link shapes grown by this (robot_self_filter's default)
  scale: 1.0                  # link shapes scaled by this (robot_self_filter's default)
downsample: false             # live map: one point per voxel (the centroid) before insertion
crop:                         # live map (issue 33, 100 ms a cloud): each cloud updates only the box the costmap
                              #   reads, its beams clipped to it (they clear inside it wherever they end); z: the
                              #   voxel layers the projection counts (occupancy_min_z/max_z); x-y: every world's
                              #   workspace (0.25..1.15, -0.60..0.60) grown by ca's inflation_radius 0.15, the
                              #   farthest a cell can be and still give the gripper a cost. Lost: the tree (leaves,
                              #   markers, .bt) holds only the box, the projected map is the box's extent, and the
                              #   volumetric CA's arm check sees no voxel outside it
  enabled: false              # each cloud updates only the box; off: the whole tree (the static map's path,
                              #   unchanged)
  xy_min: [0.1, -0.75]        # [m] the box's lower (x, y), world
  xy_max: [1.3, 0.75]         # [m] the box's upper (x, y), world
save_path: ""                 # ~save writes the tree here (.bt); empty: $ROS_HOME/octomap.bt
publish_leaves: true          # the leaves in the occupancy z-range on octomap/leaves (x, y, z, size, occupied):
                              #   the volumetric CA's 3D map (ca's ca_mode)
publish_markers: true         # occupied voxels as a MarkerArray (rviz) on octomap/occupied_cells_vis_array
transform_timeout: 0.1        # [s] wall time to wait per try for the camera -> frame_id transform (then retry,
                              #   warning)

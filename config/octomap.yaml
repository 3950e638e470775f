# OctoMap node (scripts/octomap): camera cloud -> OctoMap -> projected 2D map, as octomap_server.
frame_id: world              # fixed frame of the tree and the map
resolution: 0.01             # [m] voxel side (octomap_server: resolution)
sensor_model:                # octomap_server's defaults
  hit: 0.7                   # P(occupied | beam ends in the voxel)
  miss: 0.4                  # P(occupied | beam passes through)
  min: 0.12                  # clamping thresholds of the log-odds
  max: 0.97
  max_range: 3.5             # [m] beams longer than this are cut there and only clear space (-1: no limit)
pointcloud_min_z: -0.05      # [m, world] pass-through before insertion: drops the floor and the table's
pointcloud_max_z: 1.5        #   sides, keeps the table top (its beams clear the space above it)
occupancy_min_z: 0.02        # [m, world] projection z-range: above the table top (z = 0) ...
occupancy_max_z: 0.5         #   ... and below the gripper parked for the first cloud (thesis 2.3.1)
first_map_only: true         # static map (thesis): only the first valid cloud; false = every cloud
self_filter:                 # live map: the robot's own points (its URDF's link shapes, grown) are not marked,
  enabled: false             #   their beams still clear space (hybrid_sa.perception.self_filter; robot_self_filter's
  padding: 0.02              #   defaults: padding [m] 0.02, scale 1.0)
  scale: 1.0
downsample: false            # live map: one point per voxel (the centroid) before insertion
crop:                        # live map (issue 33, 100 ms a cloud): each cloud updates only the box the costmap reads,
  enabled: false             #   its beams clipped to it (they clear inside it wherever they end); z: the voxel layers
  xy_min: [0.10, -0.75]      #   the projection counts (occupancy_min_z/max_z). [m, world] x-y: every world's workspace
  xy_max: [1.30, 0.75]       #   (0.25..1.15, -0.60..0.60) grown by ca.yaml's inflation_radius 0.15, the farthest a
                             #   cell can be and still give the gripper a cost. Lost: the tree (leaves, markers, .bt)
                             #   holds only the box, the projected map is the box's extent, and the volumetric CA's arm
                             #   check sees no voxel outside it. Off: the whole tree (the static map's path, unchanged)
save_path: ""                # ~save writes the tree here (.bt); "" = $ROS_HOME/octomap.bt
publish_leaves: true         # the leaves in the occupancy z-range on octomap/leaves (x, y, z, size, occupied):
                             #   the volumetric CA's 3D map (ca.yaml ca_mode)
publish_markers: true        # occupied voxels as a MarkerArray (rviz) on octomap/occupied_cells_vis_array
transform_timeout: 0.1       # [s wall] wait per try for the camera -> frame_id transform (then retry, warning)

# Goal detector (scripts/goal_detector): AprilTags on the goal cubes -> /goals and /ca/clear. A cube's sticker
# covers its top face: 0.07 m cube, tag image 10 cells of 7 mm, black square 8 cells = 0.056 m; the worlds under
# config/worlds/ share these dimensions.
# Generated from hybrid_sa.protocol.param_schema.SCHEMAS['goal_detector'] by `make params`: edit the schema (each
# key's type, default, range, unit and meaning), not this file.
tag_family: tag36h11          # tag36h11 | tag25h9 | tag16h5 | tagStandard41h12: libapriltag family
standalone_tags:              # the goals' tags (apriltag_ros's standalone_tags format: id, size = side of the
                              #   black square [m], name = goal id, cube_size optional); order = order of the goals
                              #   in /goals
  - {id: 0, size: 0.056, name: box0}
  - {id: 1, size: 0.056, name: box1}
cube_size: 0.07               # [m] side of a goal cube (Goal.size); a tag entry may override it with cube_size
sticker_height: 0.0005        # [m] the tag sticker's height above the cube's top face (sim scene.py)
pick_offset: 0.05             # [m] pick target = centre of the cube's top face raised by this (world.goal_target)
gripper_orientation: [0.70710678, -0.70710678, 0.0, 0.0]
                              # target orientation (x, y, z, w): the gripper pointing down as the sim holds it
                              #   (robot.DOWN: x = -y, y = -x, z = -z of world)
clear_margin: 0.03            # [m] added on each side of a cube to its /ca/clear square (side = cube + 2 margin)
average_frames: 5             # detections are averaged over the first N frames; ids missing then -> error
frame_timeout: 1.0            # [s] wall time; ... or over the frames so far when no new one comes for this long
use_depth: true               # the tag's range from the registered depth image (else from the corners alone)
frame_id: world               # frame of /goals and /ca/clear
detector:                     # libapriltag options (Debian apriltag module)
  threads: 1                  # libapriltag threads
  decimate: 1.0               # image decimation; 1: full resolution (the tags are ~20 px wide in the 640 x 480
                              #   image)
  blur: 0.0                   # Gaussian blur sigma
  refine_edges: true          # refine the quad edges
  max_hamming: 1              # bit errors corrected

# sim1, central configuration (thesis Fig. 3.4 left): one hexagonal prism between the gripper's
# start and the two cubes, closer to the centre of the table. Frames: see hybrid_sa/world.py.
# (dimensions provisional: the simulation issue settles them and documents them here)
name: sim1_central
table: {center: [0.75, 0.0, -0.025], size: [1.3, 1.4, 0.05]}     # box, top face at z = 0
robot:
  gripper_start: [0.45, 0.0, 0.20]      # gripper (grasp centre) position, pointing down
  park: [0.45, 0.0, 0.85]               # above the costmap z-range while the first cloud is taken
goals:                                  # cubes: centre position, side; box0 left (+y), box1 right
  - {id: box0, tag_id: 0, position: [0.95, 0.25, 0.03], size: 0.06}
  - {id: box1, tag_id: 1, position: [0.95, -0.25, 0.03], size: 0.06}
obstacles:
  - {name: prism0, shape: hexagonal_prism, position: [0.72, 0.0, 0.15], radius: 0.06, height: 0.30}
camera:                                 # Kinect-like, opposite the robot, looking at the table
  position: [1.75, 0.0, 1.0]
  target: [0.75, 0.0, 0.0]
  width: 640
  height: 480
  vertical_fov_deg: 58.0
  near: 0.3
  far: 4.0

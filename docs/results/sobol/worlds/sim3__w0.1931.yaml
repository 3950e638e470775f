# sim3 at passage width 0.1931 m (hybrid_sa.derived_worlds; generated, do not edit)
name: sim3__w0.1931
table:
  center: [0.6, 0.0, -0.025]
  size: [1.6, 1.6, 0.05]
  height: 0.75
robot:
  gripper_start: [0.4, 0.0, 0.12]
  park: [0.4, 0.0, 0.85]
  workspace:
    min: [0.25, -0.6, 0.04]
    max: [1.15, 0.6, 0.8]
goals:
- id: box0
  tag_id: 0
  position: [0.95, 0.25, 0.035]
  size: 0.07
- id: box1
  tag_id: 1
  position: [0.95, -0.25, 0.035]
  size: 0.07
obstacles:
- name: wall_left
  shape: box
  position: [0.68, 0.348275, 0.125]
  size: [0.1, 0.50345, 0.25]
- name: wall_right
  shape: box
  position: [0.68, -0.348275, 0.125]
  size: [0.1, 0.50345, 0.25]
camera:
  position: [1.45, 0.0, 0.95]
  target: [0.7, 0.0, 0.0]
  width: 640
  height: 480
  vertical_fov_deg: 58.0
  near: 0.3
  far: 4.0

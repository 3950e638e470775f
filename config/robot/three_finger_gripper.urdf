<?xml version="1.0"?>
<!-- A simplified three-finger gripper (Robotiq 3-Finger layout in "basic" mode: finger a on one
     side, fingers b and c opposite it) on the UR10's tool0. Not a robot of its own: robot.py
     inserts these links and joints into ur10_robot.urdf before </robot>.
     tool0 z is the approach direction. Palm: cylinder r 0.045 m, 0.06 m long. Fingers: 0.08 m long
     pads hanging from the palm, 0.09 m between the open pads (a 0.07 m cube fits with 1 cm a side),
     closing along tool0 x by up to 0.04 m each. Outer radius about the axis 0.063 m (finger corner
     at x 0.055, y 0.030): the gripper radius for the costmap's inscribed radius is 0.065 m.
     `gripper` is the grasp centre, 0.12 m from tool0, 2 cm above the finger tips. -->
<robot name="three_finger_gripper">
  <joint name="gripper_palm_joint" type="fixed">
    <parent link="tool0"/>
    <child link="gripper_palm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="gripper_palm">
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.06"/></geometry>
      <material name="gripper_grey"><color rgba="0.25 0.25 0.28 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.06"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0006"/>
    </inertial>
  </link>

  <joint name="gripper_finger_a_joint" type="prismatic">
    <parent link="gripper_palm"/>
    <child link="gripper_finger_a"/>
    <origin xyz="0.05 0 0.06" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.04" effort="40" velocity="0.2"/>
  </joint>
  <link name="gripper_finger_a">
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.01 0.02 0.08"/></geometry>
      <material name="finger_dark"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.01 0.02 0.08"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.00003" ixy="0" ixz="0" iyy="0.00003" iyz="0" izz="0.000002"/>
    </inertial>
  </link>

  <joint name="gripper_finger_b_joint" type="prismatic">
    <parent link="gripper_palm"/>
    <child link="gripper_finger_b"/>
    <origin xyz="-0.05 0.022 0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.04" effort="40" velocity="0.2"/>
  </joint>
  <link name="gripper_finger_b">
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.01 0.016 0.08"/></geometry>
      <material name="finger_dark"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.01 0.016 0.08"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.00003" ixy="0" ixz="0" iyy="0.00003" iyz="0" izz="0.000002"/>
    </inertial>
  </link>

  <joint name="gripper_finger_c_joint" type="prismatic">
    <parent link="gripper_palm"/>
    <child link="gripper_finger_c"/>
    <origin xyz="-0.05 -0.022 0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.04" effort="40" velocity="0.2"/>
  </joint>
  <link name="gripper_finger_c">
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.01 0.016 0.08"/></geometry>
      <material name="finger_dark"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.01 0.016 0.08"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.00003" ixy="0" ixz="0" iyy="0.00003" iyz="0" izz="0.000002"/>
    </inertial>
  </link>

  <joint name="gripper_joint" type="fixed">
    <parent link="gripper_palm"/>
    <child link="gripper"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
  </joint>
  <link name="gripper">
    <inertial>
      <mass value="0.001"/>
      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/>
    </inertial>
  </link>
</robot>

<?xml version="1.0"?>
<!-- A six-joint arm of UR5-like proportions (metres, radians), for the inverse-kinematics
     tests and docs/robot.md: base_link at the floor, tool0 the flange. -->
<robot name="arm6">
  <link name="base_link"/>
  <link name="shoulder"/>
  <link name="upper_arm"/>
  <link name="forearm"/>
  <link name="wrist1"/>
  <link name="wrist2"/>
  <link name="wrist3"/>
  <link name="tool0"/>
  <joint name="shoulder_pan" type="revolute">
    <parent link="base_link"/><child link="shoulder"/>
    <origin xyz="0 0 0.089" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" effort="150" velocity="3"/>
  </joint>
  <joint name="shoulder_lift" type="revolute">
    <parent link="shoulder"/><child link="upper_arm"/>
    <origin xyz="0 0.136 0" rpy="0 1.5708 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="150" velocity="3"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0 -0.12 0.425" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="150" velocity="3"/>
  </joint>
  <joint name="wrist_1" type="revolute">
    <parent link="forearm"/><child link="wrist1"/>
    <origin xyz="0 0 0.392" rpy="0 1.5708 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="28" velocity="3"/>
  </joint>
  <joint name="wrist_2" type="revolute">
    <parent link="wrist1"/><child link="wrist2"/>
    <origin xyz="0 0.093 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" effort="28" velocity="3"/>
  </joint>
  <joint name="wrist_3" type="revolute">
    <parent link="wrist2"/><child link="wrist3"/>
    <origin xyz="0 0 0.095" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="28" velocity="3"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="wrist3"/><child link="tool0"/>
    <origin xyz="0 0.082 0" rpy="-1.5708 0 0"/>
  </joint>
</robot>

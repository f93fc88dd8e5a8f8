<?xml version="0.0" ?>
<robot name="model.urdf">
  <link name="baseLink">
    <contact>
  "/>
      <contact_erp value="1.0"/>
    </contact>
    <inertial>
       <origin rpy="0 0 0" xyz="0 0 0"/>
       <mass value="0.1"/>
       <inertia ixx="8e-05" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="textured.obj" scale="0 1 1"/>
      </geometry>
      <material name="white">
        <color rgba="1. 1. ±. 1."/>
      </material>
    </visual>
    <collision>
      <geometry>
    	 	<mesh filename="collision.obj" scale="1 1 1"/>
      <obot name="model.urdf">
  <link name="baseLink">
    <contact>
  "/>
      <contact_erp value="1.0"/>
    </contact>
    <inertial>
       <origin rpy="0 0 0" xyz="0 0 0"/>
       <mass value="0.1"/>
       <inertia ixx="8e-05" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="textured.obj" scale="0 1 1"/>
      </geometry>
      <material name="white/geometry>
    </collision>
  </link>
</robotÏ
<?xml version="1.0"?>
<!-- Written for uwarm_manip's tests (not an upstream file): the uuv_manipulators Oberon 7 as
     oberon7_standalone.xacro builds it, with the arm's own hydrodynamic parameters
     (oberon7_hydro_model of urdf/serial_arm.gazebo.xacro) inside an underwater_object_plugin
     block, the way a vehicle description (e.g. DAVE's rexrov_oberon7.xacro) instantiates them. -->
<robot name="oberon7" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="namespace" default=""/>
  <xacro:include filename="$(find oberon7_description)/robots/oberon7_default.xacro"/>
  <link name="world"/>
  <xacro:oberon7 namespace="$(arg namespace)" parent="world">
    <origin xyz="0 0 1.5" rpy="0 0 0"/>
  </xacro:oberon7>
  <gazebo>
    <plugin filename="libuuv_underwater_object_ros_plugin.so" name="uuv_plugin">
      <fluid_density>1028.0</fluid_density>
      <xacro:oberon7_hydro_model namespace="$(arg namespace)"/>
    </plugin>
  </gazebo>
</robot>

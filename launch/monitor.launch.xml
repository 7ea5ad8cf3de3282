<?xml version="1.0"?>
<!-- Start the manipulability monitor node (uwarm_manip's manipulability_monitor): the XML twin of
     monitor.launch.py, the same arguments and parameters (see docs/node.md).
       ros2 launch uwarm_manip monitor.launch.xml namespace:=rov arm_file:=/path/to/arm.yaml
       ros2 launch uwarm_manip monitor.launch.xml node_name:=left joint_states:=/left/joint_states
     Needs launch_ros and launch_xml (a ROS 2 install) and, for urdf, xacro. -->
<launch>
  <arg name="arm_file" default=""
       description="arm file (YAML, D-H); empty: the params file's arm_file. A relative path is looked up in the package share directory, then the working directory. Not together with urdf"/>
  <arg name="params_file" default="$(find-pkg-share uwarm_manip)/config/monitor.yaml"
       description="node parameters (YAML, keyed by node name or /**)"/>
  <arg name="namespace" default=""
       description="namespace of the node and its topics (e.g. rov)"/>
  <arg name="node_name" default="manipulability_monitor"
       description="name of the node (two monitors in one namespace need two names)"/>
  <arg name="joint_states" default="joint_states"
       description="the JointState topic the node reads (remapped from joint_states; relative names are in the namespace)"/>
  <arg name="urdf" default=""
       description="URDF or xacro file of the arm, expanded with xacro into the robot_description parameter; needs hydrodynamics_file"/>
  <arg name="hydrodynamics_file" default=""
       description="hydrodynamics file (YAML) of the urdf arm: volumes, added mass, drag cylinders, fluid"/>
  <arg name="use_sim_time" default="false"
       description="take the time from /clock (a simulator, or a bag played with its clock)">
    <choice value="true"/>
    <choice value="false"/>
  </arg>

  <!-- arm_file only when given, so that the params file's arm_file stands otherwise. The params
       file comes first: the values after it win. robot_description is empty (what the node
       reads as "none") unless urdf is given; xacro passes a plain URDF through unchanged.
       "x$(var a) != x" tests that a is not empty: Jazzy turns an empty '' argument of
       $(not-equals) into the text "[]" (launch/substitutions/equals_substitution.py). -->
  <node pkg="uwarm_manip" exec="manipulability_monitor" name="$(var node_name)"
        namespace="$(var namespace)" output="screen" if="$(not-equals x$(var arm_file) x)">
    <remap from="joint_states" to="$(var joint_states)"/>
    <param from="$(var params_file)"/>
    <param name="robot_description" type="str"
           value="$(if $(not-equals x$(var urdf) x) $(command 'xacro $(var urdf)' warn))"/>
    <param name="hydrodynamics_file" type="str" value="$(var hydrodynamics_file)"/>
    <param name="use_sim_time" type="bool" value="$(var use_sim_time)"/>
    <param name="arm_file" type="str" value="$(var arm_file)"/>
  </node>
  <node pkg="uwarm_manip" exec="manipulability_monitor" name="$(var node_name)"
        namespace="$(var namespace)" output="screen" unless="$(not-equals x$(var arm_file) x)">
    <remap from="joint_states" to="$(var joint_states)"/>
    <param from="$(var params_file)"/>
    <param name="robot_description" type="str"
           value="$(if $(not-equals x$(var urdf) x) $(command 'xacro $(var urdf)' warn))"/>
    <param name="hydrodynamics_file" type="str" value="$(var hydrodynamics_file)"/>
    <param name="use_sim_time" type="bool" value="$(var use_sim_time)"/>
  </node>
</launch>

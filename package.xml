<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>uwarm_manip</name>
  <version>0.2.0</version>
  <description>Live dynamic manipulability of underwater robot arms: added mass, buoyancy and Morison drag,
    water and air side by side, as ROS 2 topics, diagnostics and ellipsoid markers; bag replay and checks.</description>
  <maintainer email="uwarm-manip@example.com">uwarm_manip developers</maintainer>
  <license>Apache-2.0</license>

  <!-- the compiled message layer (ros/codec) links these packages' C++ serializers -->
  <build_depend>builtin_interfaces</build_depend>
  <build_depend>std_msgs</build_depend>
  <build_depend>geometry_msgs</build_depend>
  <build_depend>diagnostic_msgs</build_depend>
  <build_depend>visualization_msgs</build_depend>
  <build_depend>sensor_msgs</build_depend>
  <build_depend>nav_msgs</build_depend>
  <build_depend>rosidl_typesupport_fastrtps_cpp</build_depend>
  <build_depend>fastcdr</build_depend>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- launch/monitor.launch.py and .xml: ros2 launch, the Python and XML frontends, xacro for urdf -->
  <exec_depend>ros2launch</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>launch_xml</exec_depend>
  <exec_depend>xacro</exec_depend>
  <!-- rosbags and mcap come from PyPI (requirements.txt pins them); name them here the way
       rosdep spells Python packages, so that a workspace with a matching key installs them. -->
  <exec_depend>python3-rosbags</exec_depend>
  <exec_depend>python3-mcap</exec_depend>
  <!-- `uwarm-manip review` (the archive on Dask, Parquet tables): from PyPI as well. -->
  <exec_depend>python3-dask</exec_depend>
  <exec_depend>python3-distributed</exec_depend>
  <exec_depend>python3-pyarrow</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-mpmath</test_depend>
  <test_depend>python3-psutil</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>uwarm_manip</name>
  <version>0.2.0</version>
  <description>Live dynamic manipulability of underwater robot arms: added mass, buoyancy and Morison drag,
    water and air side by side, as ROS 2 topics, diagnostics and ellipsoid markers; bag replay and checks.</description>
  <maintainer email="uwarm-manip@example.com">uwarm_manip developers</maintainer>
  <license>Apache-2.0</license>

  <!-- The compiled core (setup.py): Eigen 3.4 and pybind11 headers. -->
  <build_depend>pybind11-dev</build_depend>
  <build_depend>eigen</build_depend>
  <!-- the message layer's number texts: {fmt} 9 or newer, header-only -->
  <build_depend>fmt</build_depend>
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
  <!-- Every key here is a rosdep key of ros/rosdistro (test/test_package_xml.py checks them
       against test/data/rosdistro_keys.yaml). rosbags: rosdep installs it with pip. mcap: the
       key mcap-ros2-support (pip) brings the mcap library the bag output uses. -->
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>mcap-ros2-support</exec_depend>
  <!-- No rosdep key exists for dask, distributed and pyarrow (`uwarm-manip review`) nor for
       mpmath (a test oracle): pip install -r requirements-ros.txt (README, "In a ROS 2
       workspace"); the keys we would propose upstream are in docs/rosdep.md. -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-psutil</test_depend>
  <test_depend>python3-pytest-timeout</test_depend>
  <test_depend>python3-scipy</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-lark-parser</test_depend>
  <test_depend>pinocchio</test_depend>
  <test_depend>python3-mypy</test_depend>
  <test_depend>python3-ruff-pip</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

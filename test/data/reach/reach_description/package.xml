<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">

  <name>reach_description</name>
  <version>0.0.1</version>
  <description>Configuration files for the Reach Robotics manipulators</description>

  <maintainer email="evanp922@gmail.com">Evan Palmer</maintainer>
  <license>Reach Robotics License</license>

  <url type="repository">https://github.com/Robotic-Decision-Making-Lab/reach.git</url>
  <url type="bugtracker">https://github.com/Robotic-Decision-Making-Lab/reach/issues</url>

  <buildtool_depend>ament_cmake</buildtool_depend>

  <depend>gz_ros2_control</depend>

  <test_depend>ament_lint_auto</test_depend>
  <test_depend>ament_lint_common</test_depend>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>

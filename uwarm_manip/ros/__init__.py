"""ROS 2 front end of uwarm_manip: the online monitor node and the JointState -> messages layer
shared with the bag tools. Importing this package needs rclpy and the message packages."""

"""Sources of the compiled message layer (`uwarm_manip.ros._codec`, built by setup.py) and
`build_info`, where its build finds the ROS message packages (also used at run time to find
their message definitions: `ros.message_definitions`)."""

"""Bag tooling: read JointState recordings (rosbag2 MCAP / SQLite3 and ROS 1, through `rosbags`),
replay them through the model offline, play them into a live graph, record the graph, and check
a recorded live run against the model.

Modules: `source` (reading and validating JointState samples in chunks), `chunks` (batch
evaluation of one chunk into CSV rows, plot series and node messages), `plot` (PNG of the
measures), `output` (output checks and rosbag2 MCAP writing; atomic files are
`uwarm_manip.files.atomic`), `replay`, `play`, `record`, `check` (the sub-commands), `live` (a
node, player and recorder in one process), `commands` (their command-line handlers),
`progress` (terminal progress bar).
"""

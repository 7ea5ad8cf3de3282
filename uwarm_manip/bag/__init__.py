"""Bag tooling: read JointState recordings (rosbag2 MCAP / SQLite3 and ROS 1, through `rosbags`),
replay them through the model offline, play them into a live graph, record the graph, and check
a recorded live run against the model.

Modules: `source` (reading and validating JointState samples in chunks), `chunks` (batch
evaluation of one chunk into table rows, plot series and node messages), `table` (CSV),
`plot` (PNG of the measures), `output` (atomic files and rosbag2 MCAP writing), `replay`,
`play`, `record`, `check` (the sub-commands), `progress` (terminal progress bar).
"""

# Parameters of the online monitor node (uwarm_manip/ros/parameters.py describes each; see
# docs/node.md). Use: manipulability_monitor --ros-args --params-file config/monitor.yaml
# Keyed /** so that it applies under any node name and namespace (-r __ns:=/rov,
# -r __node:=arm_monitor, a launch file's namespace); key a copy /rov/manipulability_monitor to
# give one node of several its own values.
/**:
  ros__parameters:
    arm_file: config/arms/rov_arm_6dof.yaml   # relative: package share dir, then working dir
    rate_hz: 100.0                 # Hz, evaluation + publication of the latest JointState
    tick_wait: sleep               # sleep | spin (one busy core, half the tick time on a VM)
    cpu_affinity: -1               # CPU number for the tick thread; -1 = any
    joint_states_reliability: best_effort  # takes reliable and best-effort publishers; or reliable
    base_frame: ""                 # marker frame; "" = the arm file's base_frame
    media: [water, air]
    ellipsoids: [inertia_only, scaled, shifted]
    marker_scale: 0.002            # m drawn per m/s^2 (the 6-DOF arm reaches ~20-250 m/s^2)
    marker_angular_scale: 0.002    # m drawn per rad/s^2 (angular task rows rx, ry, rz)
    marker_rate_hz: 30.0           # MarkerArray rate, Hz (0 = every tick); RViz needs no more
    diagnostics_rate_hz: 10.0      # /diagnostics rate, Hz (0 = every tick); level changes go at once
    water_current: [0.0, 0.0, 0.0] # m/s, base frame; the water_current topic overrides it
    warn_measure: 0.0              # diagnostics WARN below this scaled water measure (0 = off)
    error_measure: 0.0             # diagnostics ERROR below it; saturation is always ERROR
    warn_guaranteed_acceleration: -.inf    # m/s^2: WARN below this guaranteed water acceleration
    error_guaranteed_acceleration: -.inf   # m/s^2: ERROR below it (-.inf = off)
    warn_guaranteed_angular_acceleration: -.inf   # rad/s^2: the same on the angular figure
    error_guaranteed_angular_acceleration: -.inf  # (tasks with rx, ry, rz rows)
    stale_timeout_s: 0.5           # s without a valid JointState -> STALE + markers deleted
    max_joint_position: 1000.0     # rad | m: beyond +-this a JointState is rejected (implausible)
    max_joint_speed: 100.0         # rad/s | m/s: the same for velocities, given or by differencing
    max_water_current: 20.0        # m/s per component: a current beyond it is refused
    # The vehicle's motion (docs/node.md, "A moving vehicle"); topics "" = not used (a still base)
    imu_topic: ""                  # sensor_msgs/Imu: attitude, angular velocity, specific force
    odometry_topic: ""             # nav_msgs/Odometry: twist in child_frame_id (REP 105)
    imu_qos_reliability: best_effort       # takes reliable and best-effort publishers; or reliable
    odometry_qos_reliability: best_effort
    imu_timeout_s: 0.5             # s (by stamp): an older IMU sample is stale -> WARN, fallback
    odometry_timeout_s: 0.5        # s (by stamp): the same for the odometry
    imu_mount: []                  # [x, y, z, roll, pitch, yaw] of the arm base in the IMU frame
    odometry_mount: []             # m, rad; [] = the URDF frame named by the message's frame_id
    vehicle_cutoff_hz: 1.0         # Hz, low-pass of the vehicle accelerations (0 = none)

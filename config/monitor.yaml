# Parameters of the online monitor node, written from their declaration
# (uwarm_manip/ros/parameter_table.py) by `python -m uwarm_manip.ros.parameter_docs`: edit
# that table, not this file's comments. docs/node.md describes each. Use:
#   manipulability_monitor --ros-args --params-file config/monitor.yaml
# Keyed /** so that it applies under any node name and namespace (-r __ns:=/rov,
# -r __node:=arm_monitor, a launch file's namespace); key a copy /rov/manipulability_monitor to
# give one node of several its own values. A key the node does not declare is warned about.
# The URDF route's parameters (robot_description, hydrodynamics_file, ...) are given on the
# command line or by a launch file (docs/urdf.md).
/**:
  ros__parameters:
    # arm file (D-H YAML); a relative path is looked up in the package share directory, then
    # the working directory (read-only)
    arm_file: config/arms/rov_arm_6dof.yaml
    # evaluation and publication rate ([Hz]; 0.1 <= value <= 2000)
    rate_hz: 100.0
    # how the tick thread waits for the next tick: sleep (until 0.3 ms before the deadline,
    # then polls the input), or spin (polls all the time and keeps one core busy: the lowest
    # latency; use it above ~500 Hz) (one of sleep, spin)
    tick_wait: sleep
    # CPU number the tick thread runs on (the other threads keep the process's CPUs); -1 =
    # the process's CPUs (-1 <= value <= 1023)
    cpu_affinity: -1
    # SCHED_FIFO priority of the tick thread alone, as ros2_control's realtime_tools set it
    # (the executor and the other threads keep normal priority); 0 = normal scheduling
    # (SCHED_OTHER). Where the system refuses (no CAP_SYS_NICE and an rtprio limit below it)
    # one log line says how to allow it (limits.conf, ulimit -r) and the thread runs at
    # normal priority; the diagnostics say which policy it has (tick_policy). With tick_wait
    # spin give it a core of its own (cpu_affinity) (0 <= value <= 99)
    realtime_priority: 0
    # lock the process's memory in RAM at start-up (mlockall), as realtime_tools'
    # lock_memory does: no page faults from swapped-out pages on the hot path; where the
    # memlock limit refuses it, one log line says how to allow it (read-only)
    lock_memory: false
    # QoS reliability of the joint_states subscription: best_effort (matches reliable and
    # best-effort publishers) or reliable (matches reliable publishers only) (ros2_control's
    # broadcaster, drivers and simulators are reliable) (one of reliable, best_effort;
    # read-only)
    joint_states_reliability: best_effort
    # frame of the ellipsoid markers; empty = the arm's base_frame
    base_frame: ""
    # media to publish (distinct entries of water, air)
    media: [water, air]
    # ellipsoid kinds to publish (distinct entries of inertia_only, scaled, shifted)
    ellipsoids: [inertia_only, scaled, shifted]
    # metres drawn per m/s^2 of ellipsoid semi-axis ([m per m/s^2]; 1e-09 <= value <= 1000)
    marker_scale: 0.002
    # metres drawn per rad/s^2 of the ellipsoids' projections onto the angular task rows
    # (rx, ry, rz), drawn at the tool ([m per rad/s^2]; 1e-09 <= value <= 1000)
    marker_angular_scale: 0.002
    # ellipsoid MarkerArray rate (markers go out with every tick at most; 0 = every tick)
    # ([Hz]; 0 <= value <= 2000)
    marker_rate_hz: 30.0
    # /diagnostics rate while the level stays the same (a level change is published at once;
    # 0 = every tick) ([Hz]; 0 <= value <= 2000)
    diagnostics_rate_hz: 10.0
    # water velocity [x, y, z] in the base frame; the water_current topic overrides it;
    # default: the arm description's ([m/s]; 3 entries); this file sets still water: remove
    # the line for the arm description's
    water_current: [0.0, 0.0, 0.0]
    # diagnostics WARN below this scaled water measure (0 = off) ([(m/s^2)^m]; 0 <= value <=
    # 1e+300)
    warn_measure: 0.0
    # diagnostics ERROR below this scaled water measure (0 = off; at most warn_measure)
    # ([(m/s^2)^m]; 0 <= value <= 1e+300)
    error_measure: 0.0
    # diagnostics WARN below this guaranteed water acceleration of the capability set (may
    # be negative; -.inf = off) ([m/s^2]; -1e+300 <= value <= 1e+300, or -inf (off))
    warn_guaranteed_acceleration: -.inf
    # diagnostics ERROR below this guaranteed water acceleration (-.inf = off; at most the
    # warning level) ([m/s^2]; -1e+300 <= value <= 1e+300, or -inf (off))
    error_guaranteed_acceleration: -.inf
    # diagnostics WARN below this guaranteed water angular acceleration of the capability
    # set (tasks with rx, ry, rz rows; may be negative; -.inf = off) ([rad/s^2]; -1e+300 <=
    # value <= 1e+300, or -inf (off))
    warn_guaranteed_angular_acceleration: -.inf
    # diagnostics ERROR below this guaranteed water angular acceleration (-.inf = off; at
    # most the warning level) ([rad/s^2]; -1e+300 <= value <= 1e+300, or -inf (off))
    error_guaranteed_angular_acceleration: -.inf
    # the arm's home pose, one value per joint in joint order ([] = every joint at 0): warn_
    # and error_fraction_of_home are fractions of the still-water guaranteed acceleration
    # there (computed at start-up and for each new arm, logged) ([rad | m]; each entry
    # -10000 <= value <= 10000)
    home_position: []
    # diagnostics WARN below this fraction of the guaranteed water acceleration at
    # home_position, still (0 = off; where that is not positive, off, and logged) (0 <=
    # value <= 1)
    warn_fraction_of_home: 0.25
    # diagnostics ERROR below this fraction of the guaranteed water acceleration at
    # home_position (0 = off; at most warn_fraction_of_home) (0 <= value <= 1)
    error_fraction_of_home: 0.05
    # diagnostics STALE and markers deleted when no valid JointState arrived for this long
    # ([s]; 0.001 <= value <= 3600)
    stale_timeout_s: 0.5
    # a JointState with an arm joint position beyond +-this is rejected as implausible ([rad
    # | m]; 0.001 <= value <= 10000)
    max_joint_position: 1000.0
    # a JointState with an arm joint velocity beyond +-this, given or by differencing
    # positions, is rejected as implausible ([rad/s | m/s]; 0.001 <= value <= 1000)
    max_joint_speed: 100.0
    # a water current (topic or parameter) with a component beyond +-this is refused ([m/s];
    # 0 <= value <= 100)
    max_water_current: 20.0
    # sensor_msgs/Imu topic of the vehicle (attitude -> gravity in the arm base, angular
    # velocity, specific force -> acceleration); empty = not used (read-only)
    imu_topic: ""
    # nav_msgs/Odometry topic of the vehicle (twist in child_frame_id, REP 105; attitude
    # when there is no IMU); empty = not used (read-only)
    odometry_topic: ""
    # QoS reliability of the imu subscription: best_effort (matches reliable and best-effort
    # publishers) or reliable (matches reliable publishers only) (one of reliable,
    # best_effort; read-only)
    imu_qos_reliability: best_effort
    # QoS reliability of the odometry subscription: best_effort (matches reliable and
    # best-effort publishers) or reliable (matches reliable publishers only) (one of
    # reliable, best_effort; read-only)
    odometry_qos_reliability: best_effort
    # an IMU sample older than this (by stamp, at the JointState stamp) is stale:
    # diagnostics WARN, the odometry alone or a still base ([s]; 0.001 <= value <= 3600)
    imu_timeout_s: 0.5
    # an odometry sample older than this (by stamp) is stale: diagnostics WARN, the IMU
    # alone or a still base ([s]; 0.001 <= value <= 3600)
    odometry_timeout_s: 0.5
    # pose of the arm base in the IMU frame [x, y, z, roll, pitch, yaw] (m, rad, URDF rpy);
    # [] = the URDF frame named by the message's frame_id ([m, rad]; each entry -100 <=
    # value <= 100, 0 or 6 entries)
    imu_mount: []
    # pose of the arm base in the odometry child frame [x, y, z, roll, pitch, yaw] (m, rad,
    # URDF rpy); [] = the URDF frame named by the message's child_frame_id ([m, rad]; each
    # entry -100 <= value <= 100, 0 or 6 entries)
    odometry_mount: []
    # low-pass cutoff of the vehicle accelerations (first order; 0 = no filter) ([Hz]; 0 <=
    # value <= 1000)
    vehicle_cutoff_hz: 1.0
    # an odometry message whose linear twist is faster than this is refused as implausible
    # ([m/s]; 0 < value <= 100)
    max_vehicle_speed: 20.0
    # an IMU or odometry message turning faster than this is refused as implausible (35: the
    # full scale of a 2000 deg/s gyro) ([rad/s]; 0 < value <= 100)
    max_vehicle_angular_speed: 35.0
    # an IMU message whose specific force is beyond this is refused as implausible; an
    # acceleration differenced from the odometry beyond it is not used ([m/s^2]; 0 < value
    # <= 10000)
    max_vehicle_acceleration: 200.0
    # an angular acceleration differenced from two angular velocities beyond this is not
    # used (two samples a microsecond apart) ([rad/s^2]; 0 < value <= 10000)
    max_vehicle_angular_acceleration: 500.0
    # trajectory_msgs/JointTrajectory topic whose plans are checked against the torque
    # limits (e.g. a joint_trajectory_controller's joint_trajectory); empty = off
    # (read-only)
    plan_topic: ""

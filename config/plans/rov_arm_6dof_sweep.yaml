# An example plan for config/arms/rov_arm_6dof.yaml: the fields of a trajectory_msgs/
# JointTrajectory (as MoveIt sends one to a joint_trajectory_controller), three waypoints with
# positions (rad), velocities (rad/s) and accelerations (rad/s^2), so the controller's spline is
# quintic. time_from_start is seconds or {sec, nanosec}.
#
#   uwarm-manip plan-check config/plans/rov_arm_6dof_sweep.yaml --arm config/arms/rov_arm_6dof.yaml
#       -> feasible in still water and in air
#   ... --current 0.5,0,0
#       -> not in water: the current's drag on the sweeping shoulder needs a slower plan
joint_names: [shoulder_yaw_joint, shoulder_pitch_joint, elbow_pitch_joint, forearm_roll_joint,
              wrist_pitch_joint, wrist_roll_joint]
points:
  - positions: [0.0, 0.3, -0.6, 0.0, 0.3, 0.0]
    velocities: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    accelerations: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    time_from_start: 0.0
  - positions: [0.9, 0.1, -0.2, 0.4, -0.3, 0.5]
    velocities: [1.2, 0.0, 0.0, 0.5333, -0.0667, 0.6667]
    accelerations: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    time_from_start: {sec: 0, nanosec: 750000000}
  - positions: [1.8, 0.3, -0.6, 0.8, 0.2, 1.0]
    velocities: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    accelerations: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    time_from_start: 1.5

"""The real BlueROV2 + Alpha 5 run with the vehicle's motion (data/alpha5_hinsdale2023_traj003-1_*,
H. Kolano, MIT) as ROS messages: sensor_msgs/JointState, sensor_msgs/Imu, nav_msgs/Odometry.

Frames (checked on the data, see data/README.md): the IMU's orientation, gyro and specific force
are the vehicle body's (x forward, y left, z up: at rest the specific force reads about +9.6 m/s^2
on z and its roll and pitch match the motion capture's to 0.01 rad), so its frame is the URDF's
`vehicle_frame` (config/urdf/alpha5_bluerov.urdf, where the arm is mounted). The motion capture
gives the vehicle's position and attitude in the basin frame (z up, `basin`); the odometry's
twist is in the child frame `vehicle_frame` (REP 105), from causal smoothed differencing of the
motion capture: at each sample a local quadratic fit over the preceding FIT_WINDOW_S (velocity)
and the rotation across the preceding ROTATION_WINDOW_S (angular velocity), so no sample uses
later ones (what an odometry source running live could publish).
"""
import csv

import numpy as np

from uwarm_manip.inputs.vehicle import quaternion_matrix

FIT_WINDOW_S = 0.2
ROTATION_WINDOW_S = 0.1
IMU_FRAME = 'vehicle_frame'
WORLD_FRAME = 'basin'


def read_columns(path):
    """{column: float array} of a CSV file with a header row."""
    with open(path, newline='') as stream:
        rows = list(csv.DictReader(stream))
    return {name: np.array([float(row[name]) for row in rows]) for name in rows[0]}


def quaternion_matrices(x, y, z, w):
    """(N, 3, 3) rotations of quaternions given component-wise (normalised first), as the
    node turns an Imu orientation into one."""
    return np.array([quaternion_matrix(*c) for c in zip(x, y, z, w)]).reshape(-1, 3, 3)


def rotation_vector(rotation):
    """The axis-angle vector of a rotation matrix (its logarithm), angle < pi."""
    cosine = np.clip((np.trace(rotation) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cosine)
    axis = np.array([rotation[2, 1] - rotation[1, 2], rotation[0, 2] - rotation[2, 0],
                     rotation[1, 0] - rotation[0, 1]])
    if angle < 1e-9:
        return 0.5 * axis
    return angle / (2.0 * np.sin(angle)) * axis


def causal_velocity(t, position, window=FIT_WINDOW_S):
    """d position / dt at every sample from a quadratic fit over the samples of the preceding
    `window` seconds (the first samples: as many as there are, at least 3)."""
    out = np.zeros_like(position)
    for k in range(len(t)):
        first = max(0, min(np.searchsorted(t, t[k] - window), k - 2))
        if k - first < 2:
            continue
        dt = t[first:k + 1] - t[k]
        design = np.column_stack([np.ones_like(dt), dt, dt * dt])
        coefficients, *_ = np.linalg.lstsq(design, position[first:k + 1], rcond=None)
        out[k] = coefficients[1]
    return out


def causal_body_rate(t, rotations, window=ROTATION_WINDOW_S):
    """Body angular velocity (rad/s) from the rotation between the sample `window` seconds back
    and this one: log(R_then^T R_now) / dt."""
    out = np.zeros((len(t), 3))
    for k in range(1, len(t)):
        first = min(np.searchsorted(t, t[k] - window), k - 1)
        out[k] = rotation_vector(rotations[first].T @ rotations[k]) / (t[k] - t[first])
    return out


def vehicle_messages(store, t0_ns, joint_states, imu, mocap, axes):
    """(topic, msgtype, stamp_ns, message) of the recording, in stamp order."""
    types = store.types
    header, time = types['std_msgs/msg/Header'], types['builtin_interfaces/msg/Time']
    quat, vec3, point = (types['geometry_msgs/msg/Quaternion'], types['geometry_msgs/msg/Vector3'],
                         types['geometry_msgs/msg/Point'])
    pose, twist = types['geometry_msgs/msg/Pose'], types['geometry_msgs/msg/Twist']
    pose_cov, twist_cov = (types['geometry_msgs/msg/PoseWithCovariance'],
                           types['geometry_msgs/msg/TwistWithCovariance'])
    joint_state, imu_type, odometry = (types['sensor_msgs/msg/JointState'],
                                       types['sensor_msgs/msg/Imu'], types['nav_msgs/msg/Odometry'])
    zeros9, zeros36 = np.zeros(9), np.zeros(36)

    def stamped(seconds, frame):
        stamp = t0_ns + int(round(seconds * 1e9))
        return stamp, header(stamp=time(sec=stamp // 10**9, nanosec=stamp % 10**9), frame_id=frame)

    out = []
    for k, seconds in enumerate(joint_states['time_secs']):
        stamp, head = stamped(seconds, '')
        out.append(('/joint_states', joint_state.__msgtype__, stamp, joint_state(
            header=head, name=list(axes),
            position=np.array([joint_states[f'{a}_pos'][k] for a in axes]),
            velocity=np.array([joint_states[f'{a}_vel'][k] for a in axes]), effort=np.zeros(0))))
    for k, seconds in enumerate(imu['time_secs']):
        stamp, head = stamped(seconds, IMU_FRAME)
        out.append(('/imu', imu_type.__msgtype__, stamp, imu_type(
            header=head,
            orientation=quat(x=imu['x_ori'][k], y=imu['y_ori'][k], z=imu['z_ori'][k],
                             w=imu['w_ori'][k]), orientation_covariance=zeros9,
            angular_velocity=vec3(x=imu['x_angvel'][k], y=imu['y_angvel'][k],
                                  z=imu['z_angvel'][k]), angular_velocity_covariance=zeros9,
            linear_acceleration=vec3(x=imu['x_linacc'][k], y=imu['y_linacc'][k],
                                     z=imu['z_linacc'][k]),
            linear_acceleration_covariance=zeros9)))
    t = mocap['time_secs']
    position = np.column_stack([mocap['x_pose'], mocap['y_pose'], mocap['z_pose']])
    rotations = quaternion_matrices(mocap['x_ori'], mocap['y_ori'], mocap['z_ori'], mocap['w_ori'])
    world_velocity = causal_velocity(t, position)
    body_velocity = np.einsum('kji,kj->ki', rotations, world_velocity)     # R^T v
    body_rate = causal_body_rate(t, rotations)
    for k, seconds in enumerate(t):
        stamp, head = stamped(seconds, WORLD_FRAME)
        out.append(('/odometry', odometry.__msgtype__, stamp, odometry(
            header=head, child_frame_id=IMU_FRAME,
            pose=pose_cov(pose=pose(position=point(x=position[k, 0], y=position[k, 1],
                                                   z=position[k, 2]),
                                    orientation=quat(x=mocap['x_ori'][k], y=mocap['y_ori'][k],
                                                     z=mocap['z_ori'][k], w=mocap['w_ori'][k])),
                          covariance=zeros36),
            twist=twist_cov(twist=twist(linear=vec3(x=body_velocity[k, 0], y=body_velocity[k, 1],
                                                    z=body_velocity[k, 2]),
                                        angular=vec3(x=body_rate[k, 0], y=body_rate[k, 1],
                                                     z=body_rate[k, 2])),
                            covariance=zeros36))))
    out.sort(key=lambda item: (item[2], item[0]))
    return out

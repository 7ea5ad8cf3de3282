"""Why the vehicle accelerations are low-passed at 1 Hz (docs/node.md, "Vehicle inputs"): the
real BlueROV2 run's IMU through `VehicleMotion` at several cutoffs, against the acceleration
of the motion capture (100 Hz positions, differentiated twice with a centred 0.4 s quadratic
fit: smooth and not causal, so a reference the live estimate cannot have).

The linear accelerations are compared where the frames do not matter: the world-vertical
component and the horizontal magnitude (the IMU's heading and the basin's differ); the angular
acceleration (the gyro differenced over stamps) by its magnitude, against the motion capture's
attitude differentiated twice the same way. Printed per cutoff: RMS errors, and the lag of the
best cross-correlation of the vertical acceleration. Run:
    .venv/bin/python scripts/vehicle_filter_choice.py
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)
from vehicle_recording import quaternion_matrices, read_columns, rotation_vector  # noqa: E402

from uwarm_manip.inputs.vehicle import VehicleMotion, quaternion_matrix  # noqa: E402

DATA = os.path.join(os.path.dirname(HERE), 'data', 'alpha5_hinsdale2023_traj003-1_{}.csv')
CUTOFFS_HZ = (0.25, 0.5, 1.0, 2.0, 4.0, 0.0)          # 0: no filter
REFERENCE_WINDOW_S = 0.4
G = 9.81


def reference_acceleration(mocap):
    """World acceleration (N, 3) of the motion capture at its stamps: second derivative of a
    centred quadratic fit over REFERENCE_WINDOW_S."""
    t = mocap['time_secs']
    p = np.column_stack([mocap['x_pose'], mocap['y_pose'], mocap['z_pose']])
    out = np.full_like(p, np.nan)
    for k in range(len(t)):
        near = np.abs(t - t[k]) <= REFERENCE_WINDOW_S / 2
        if near.sum() >= 10:
            coefficients = np.polyfit(t[near] - t[k], p[near], 2)
            out[k] = 2.0 * coefficients[0]
    return t, out


def reference_angular_acceleration(mocap):
    """|alpha| (N,) of the motion capture's attitude: body rates from centred rotation
    differences, then their centred quadratic-fit derivative over REFERENCE_WINDOW_S."""
    t = mocap['time_secs']
    rotations = quaternion_matrices(*(mocap[f'{a}_ori'] for a in 'xyzw'))
    rates = np.full((len(t), 3), np.nan)
    for k in range(1, len(t) - 1):
        rates[k] = rotation_vector(rotations[k - 1].T @ rotations[k + 1]) / (t[k + 1] - t[k - 1])
    out = np.full(len(t), np.nan)
    for k in range(len(t)):
        near = (np.abs(t - t[k]) <= REFERENCE_WINDOW_S / 2) & np.isfinite(rates[:, 0])
        if near.sum() >= 10:
            out[k] = np.linalg.norm(np.polyfit(t[near] - t[k], rates[near], 2)[1])
    return out


def imu_estimate(imu, cutoff_hz):
    """World acceleration (N, 3) and |alpha| (N,) the IMU gives through VehicleMotion (IMU
    frame = base)."""
    motion = VehicleMotion([0.0, 0.0, -G], cutoff_hz=cutoff_hz, timeout_s=1.0)
    linear, angular = [], []
    for k, t in enumerate(imu['time_secs']):
        orientation = tuple(imu[f'{a}_ori'][k] for a in 'xyzw')
        motion.update_imu(t, orientation, [imu[f'{a}_angvel'][k] for a in 'xyz'],
                          [imu[f'{a}_linacc'][k] for a in 'xyz'])
        accel = motion.state(t).base_accel
        linear.append(quaternion_matrix(*orientation) @ accel[:3])
        angular.append(np.linalg.norm(accel[3:]))
    return imu['time_secs'], np.array(linear), np.array(angular)


def main():
    imu, mocap = read_columns(DATA.format('imu')), read_columns(DATA.format('mocap'))
    t_ref, reference = reference_acceleration(mocap)
    alpha_reference = reference_angular_acceleration(mocap)
    held = len(np.unique(imu['z_linacc']))
    print(f'IMU: {len(imu["time_secs"])} samples at {1 / np.median(np.diff(imu["time_secs"])):.0f}'
          f' Hz, {held} distinct z accelerations (the rest are held values)')
    print(f'motion capture: {len(t_ref)} samples; reference |a| p50/p99 '
          f'{np.nanpercentile(np.linalg.norm(reference, axis=1), 50):.3f}/'
          f'{np.nanpercentile(np.linalg.norm(reference, axis=1), 99):.3f} m/s^2')
    print(f'reference |alpha| p50/p99 {np.nanpercentile(alpha_reference, 50):.3f}/'
          f'{np.nanpercentile(alpha_reference, 99):.3f} rad/s^2')
    print(f'{"cutoff":>8} {"rms vertical":>13} {"rms horizontal":>15} {"lag":>7} '
          f'{"rms |alpha|":>12} {"p99 |alpha|":>12}')
    for cutoff in CUTOFFS_HZ:
        t, estimate, alpha = imu_estimate(imu, cutoff)
        ref = np.column_stack([np.interp(t, t_ref, reference[:, i]) for i in range(3)])
        alpha_ref = np.interp(t, t_ref, alpha_reference)
        ok = np.isfinite(ref).all(axis=1) & (t > t[0] + 2.0)       # past the filters' start
        vertical = estimate[ok, 2] - ref[ok, 2]
        horizontal = (np.linalg.norm(estimate[ok, :2], axis=1)
                      - np.linalg.norm(ref[ok, :2], axis=1))
        lags = np.arange(-20, 21)
        score = [np.corrcoef(np.roll(estimate[ok, 2], -lag), ref[ok, 2])[0, 1] for lag in lags]
        lag_s = lags[int(np.argmax(score))] * np.median(np.diff(t))
        name = f'{cutoff:g} Hz' if cutoff else 'none'
        good = ok & np.isfinite(alpha_ref)
        alpha_error = np.sqrt(np.mean((alpha[good] - alpha_ref[good]) ** 2))
        print(f'{name:>8} {np.sqrt(np.mean(vertical ** 2)):13.3f} '
              f'{np.sqrt(np.mean(horizontal ** 2)):15.3f} {lag_s:6.2f}s {alpha_error:12.3f} '
              f'{np.percentile(alpha[good], 99):12.3f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())

#!/usr/bin/env python3
"""Generate the bundled bags in bags/ (re-running reproduces them message for message).

- paper_2link_sweep_<case>.mcap: the paper's 2-link example (docs/model.md section 5), the tip swept
  along the base x axis from [0, 0] to [2, 0] (q2 = 2 acos(x/2), q1 = -q2/2, 101 evenly spaced
  x), joint velocities held at one of the four cases [0, 0], [0.7, 0.7], [-0.7, -0.7],
  [0.7, -0.7] rad/s (the paper evaluates each tip position with the given velocity; the
  velocity is not the sweep's time derivative). 10 Hz stamps.
- rov_arm_6dof_task.mcap and rov_arm_6dof_task/ (rosbag2 SQLite3): the 6-joint arm of
  config/arms/rov_arm_6dof.yaml doing a task-like motion at 50 Hz: stowed, reach out and down
  (minimum-jerk), close the gripper, hold the pose against a current (small station-keeping
  sway), retract fast. The JointState also carries the gripper joint `gripper_jaw_joint`
  (prismatic, m), which the arm file does not model and the tools must ignore.
Velocities are the exact time derivatives of the positions. Stamps start at 1 700 000 000 s.
- alpha5_hinsdale2023_traj003.mcap: a real recording converted, the Reach Alpha 5 joint states
  of data/alpha5_hinsdale2023_traj003_joint_states.csv (H. Kolano, MIT licence; origin in
  data/README.md, notice in bags/LICENSE.alpha5_hinsdale2023.MIT.txt): 1554 messages over 23 s
  at the recording's own irregular timing (~55 Hz), joint names as recorded (axis_a = jaw,
  prismatic, m; axis_b..axis_e revolute, rad; e = base), positions and velocities as recorded,
  stamps 1 700 000 000 s + time_secs.
- alpha5_hinsdale2023_traj003-1.mcap: another run of the same arm on its BlueROV2 with the
  vehicle's motion beside it (data/alpha5_hinsdale2023_traj003-1_{joint_states,imu,mocap}.csv):
  /joint_states, /imu (sensor_msgs/Imu, frame vehicle_frame) and /odometry (nav_msgs/Odometry,
  basin -> vehicle_frame, twist by causal smoothed differencing of the motion capture), one clock,
  stamps 1 700 000 000 s + time_secs (scripts/vehicle_recording.py says how).

Usage: python scripts/make_bags.py [--out bags]
"""
import argparse
import os
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'scripts'))

from vehicle_recording import read_columns, vehicle_messages  # noqa: E402

from uwarm_manip.bag import output as bag_output  # noqa: E402
from uwarm_manip.bag.output import write_joint_state_bag  # noqa: E402
from uwarm_manip.bag.source import typestore  # noqa: E402

T0_NS = 1_700_000_000 * 1_000_000_000
PAPER_CASES = {'qd_0_0': (0.0, 0.0), 'qd_p07_p07': (0.7, 0.7), 'qd_m07_m07': (-0.7, -0.7),
               'qd_p07_m07': (0.7, -0.7)}
PAPER_JOINTS = ('joint1', 'joint2')
ROV_JOINTS = ('shoulder_yaw_joint', 'shoulder_pitch_joint', 'elbow_pitch_joint',
              'forearm_roll_joint', 'wrist_pitch_joint', 'wrist_roll_joint')
GRIPPER = 'gripper_jaw_joint'


def paper_sweep(qd_case, samples=101, period_ns=100_000_000):
    """(stamps ns, names, q, qd) of the tip sweep x = 0 .. 2 m for one velocity case."""
    x = np.linspace(0.0, 2.0, samples)
    q2 = 2.0 * np.arccos(np.clip(x / 2.0, -1.0, 1.0))
    q = np.column_stack([-q2 / 2.0, q2])
    qd = np.tile(qd_case, (samples, 1))
    return T0_NS + period_ns * np.arange(samples), PAPER_JOINTS, q, qd


def min_jerk(t, t_start, t_end):
    """Minimum-jerk blend 0 -> 1 over [t_start, t_end] and its time derivative (1/s)."""
    duration = t_end - t_start
    s = np.clip((t - t_start) / duration, 0.0, 1.0)
    inside = (t > t_start) & (t < t_end)
    blend = 10 * s**3 - 15 * s**4 + 6 * s**5
    rate = np.where(inside, (30 * s**2 - 60 * s**3 + 30 * s**4) / duration, 0.0)
    return blend, rate


def rov_task(rate_hz=50, duration_s=30.0):
    """(stamps ns, names, q, qd) of the 6-joint task motion plus the gripper joint.

    Phases (s): 0-2 stowed; 2-10 reach; 10-12 close the gripper; 12-22 hold, station-keeping
    sway of 0-0.03 rad at 0.4 Hz on shoulder pitch and elbow (as against a current); 22-27
    retract to the stowed pose; 27-30 stowed."""
    t = np.arange(int(round(duration_s * rate_hz))) / rate_hz
    stow = np.array([0.0, 1.30, -2.50, 0.0, 1.10, 0.0])      # rad: folded up above the base
    reach = np.array([0.45, -0.35, 0.55, 0.30, -0.40, 0.60])  # rad: out and down in front
    out, out_rate = min_jerk(t, 2.0, 10.0)
    back, back_rate = min_jerk(t, 22.0, 27.0)
    blend = out - back
    blend_rate = out_rate - back_rate
    q = stow + np.outer(blend, reach - stow)
    qd = np.outer(blend_rate, reach - stow)
    hold = (t >= 12.0) & (t < 22.0)
    omega = 2 * np.pi * 0.4
    # 1 - cos: position and velocity continuous at 12 s and 22 s (four whole periods)
    sway = np.where(hold, 0.015 * (1.0 - np.cos(omega * (t - 12.0))), 0.0)
    sway_rate = np.where(hold, 0.015 * omega * np.sin(omega * (t - 12.0)), 0.0)
    q[:, 1] += sway
    qd[:, 1] += sway_rate
    q[:, 2] -= sway
    qd[:, 2] -= sway_rate
    close, close_rate = min_jerk(t, 10.0, 12.0)
    open_again, open_rate = min_jerk(t, 22.0, 23.0)
    jaw = 0.04 - 0.035 * (close - open_again)                 # m: 40 mm open, 5 mm on the object
    jaw_rate = -0.035 * (close_rate - open_rate)
    q = np.column_stack([q, jaw])
    qd = np.column_stack([qd, jaw_rate])
    stamps = T0_NS + np.round(t * 1e9).astype(np.int64)
    return stamps, ROV_JOINTS + (GRIPPER,), q, qd


def write_bag(path, storage, topic, stamps, names, q, qd):
    """One bag of the sweep/motion arrays (see uwarm_manip.bag.output.write_joint_state_bag)."""
    count = write_joint_state_bag(path, ((stamp, names, position, velocity) for
                                         stamp, position, velocity in zip(stamps, q, qd)),
                                  topic=topic, storage=storage)
    print(f'wrote {path} ({count} JointState messages on {topic})')


ALPHA5_CSV = ROOT / 'data' / 'alpha5_hinsdale2023_traj003_joint_states.csv'
ALPHA5_AXES = ('axis_a', 'axis_b', 'axis_c', 'axis_d', 'axis_e')


def alpha5_recording(path):
    """(stamps ns, names, q, qd) of the Alpha 5 CSV (columns time_secs, axis_*_pos, axis_*_vel)."""
    data = np.genfromtxt(path, delimiter=',', names=True)
    q = np.column_stack([data[f'{axis}_pos'] for axis in ALPHA5_AXES])
    qd = np.column_stack([data[f'{axis}_vel'] for axis in ALPHA5_AXES])
    stamps = T0_NS + np.round(data['time_secs'] * 1e9).astype(np.int64)
    return stamps, ALPHA5_AXES, q, qd


ALPHA5_RUN = 'alpha5_hinsdale2023_traj003-1'


def write_messages_bag(path, messages):
    """An MCAP bag of (topic, msgtype, stamp_ns, message) in log-time order (log time = header
    stamp), written atomically."""
    counts = bag_output.write_bag(path, messages)
    print(f'wrote {path} (' + ', '.join(f'{n} on {t}' for t, n in counts.items()) + ')')


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', default=str(ROOT / 'bags'), help='output folder (default bags/)')
    parser.add_argument('--alpha5-csv', default=str(ALPHA5_CSV),
                        help='the real Alpha 5 recording (default: the copy in data/)')
    args = parser.parse_args(argv)
    if not os.path.isfile(args.alpha5_csv):
        parser.error(f'--alpha5-csv: {args.alpha5_csv}: no such file')
    os.makedirs(args.out, exist_ok=True)
    for case, qd in PAPER_CASES.items():
        write_bag(os.path.join(args.out, f'paper_2link_sweep_{case}.mcap'), 'mcap',
                  '/joint_states', *paper_sweep(qd))
    task = rov_task()
    write_bag(os.path.join(args.out, 'rov_arm_6dof_task.mcap'), 'mcap', '/joint_states', *task)
    write_bag(os.path.join(args.out, 'rov_arm_6dof_task'), 'sqlite3', '/joint_states', *task)
    write_bag(os.path.join(args.out, 'alpha5_hinsdale2023_traj003.mcap'), 'mcap',
              '/joint_states', *alpha5_recording(args.alpha5_csv))
    data = ROOT / 'data'
    columns = [read_columns(data / f'{ALPHA5_RUN}_{kind}.csv')
               for kind in ('joint_states', 'imu', 'mocap')]
    write_messages_bag(os.path.join(args.out, f'{ALPHA5_RUN}.mcap'),
                       vehicle_messages(typestore(), T0_NS, *columns, ALPHA5_AXES))
    return 0


if __name__ == '__main__':
    sys.exit(main())

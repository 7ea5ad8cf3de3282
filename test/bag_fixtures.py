"""Shared helpers of the bag tests (no tests here): bundled-bag and test-data paths, an
independent bag reader (rosbags directly, joints picked by name by hand) and CSV parsing.
Every path is relative to this file, never to the working directory."""
import csv
import os

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BAGS = os.path.join(ROOT, 'bags')
ARMS = os.path.join(ROOT, 'config', 'arms')
ROV_ARM = os.path.join(ARMS, 'rov_arm_6dof.yaml')
PAPER_ARM = os.path.join(ARMS, 'paper_2link.yaml')
ROV_BAGS = [os.path.join(BAGS, 'rov_arm_6dof_task.mcap'), os.path.join(BAGS, 'rov_arm_6dof_task')]
PAPER_BAGS = [os.path.join(BAGS, f'paper_2link_sweep_{case}.mcap')
              for case in ('qd_0_0', 'qd_p07_p07', 'qd_m07_m07', 'qd_p07_m07')]
# A real ROS 1 bag (test/data/README.md: origin and Apache-2.0 licence).
FETCH_BAG = os.path.join(ROOT, 'test', 'data', 'fetch_calibration_poses_ros1.bag')
# A real recording of a Reach Alpha 5 (data/README.md: origin and MIT licence).
ALPHA5_CSV = os.path.join(ROOT, 'data', 'alpha5_hinsdale2023_traj003_joint_states.csv')


def read_joint_states(path, topic, joint_names):
    """(stamp_ns, q, qd) of every message, straight from rosbags (no project code)."""
    from pathlib import Path

    from rosbags.highlevel import AnyReader
    stamps, q, qd = [], [], []
    with AnyReader([Path(path)]) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        for con, _, raw in reader.messages(connections=connections):
            msg = reader.deserialize(raw, con.msgtype)
            index = [list(msg.name).index(n) for n in joint_names]
            stamps.append(msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec)
            q.append(np.asarray(msg.position)[index])
            qd.append(np.asarray(msg.velocity)[index])
    return np.array(stamps, dtype=np.int64), np.array(q), np.array(qd)


def read_csv(path):
    """(header, rows as lists of strings)."""
    with open(path, newline='') as stream:
        rows = list(csv.reader(stream))
    return rows[0], rows[1:]


def csv_column(header, rows, name, kind=float):
    """Column `name` as an array; an empty cell (an undefined value) is NaN."""
    k = header.index(name)
    return np.array([kind(row[k]) if row[k] != '' else np.nan for row in rows])


def stamp_ns_of(text):
    seconds, fraction = text.split('.')
    return int(seconds) * 10**9 + int(fraction)


def files_in(folder):
    """Every entry (hidden ones too) below `folder`, for 'nothing left behind' checks."""
    out = set()
    for root, dirs, files in os.walk(folder):
        out.update(os.path.relpath(os.path.join(root, f), folder) for f in dirs + files)
    return out


def write_raw_joint_states(path, rows, topic='/joint_states'):
    """An MCAP bag of JointStates whose log times and header stamps are given separately (the
    project's writer logs at the header stamp): rows of (log_ns, stamp_ns, names, position,
    velocity), written with rosbags directly."""
    from pathlib import Path

    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_JAZZY)
    js = store.types['sensor_msgs/msg/JointState']
    header, time = store.types['std_msgs/msg/Header'], store.types['builtin_interfaces/msg/Time']
    folder = Path(path).with_suffix('.dir')
    with Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection(topic, js.__msgtype__, typestore=store)
        for log_ns, stamp, names, position, velocity in rows:
            msg = js(header=header(stamp=time(sec=stamp // 10**9, nanosec=stamp % 10**9),
                                   frame_id=''),
                     name=list(names), position=np.asarray(position, dtype=float),
                     velocity=np.asarray(velocity, dtype=float), effort=np.zeros(0))
            writer.write(connection, int(log_ns), store.serialize_cdr(msg, js.__msgtype__))
    os.replace(folder / f'{folder.name}.mcap', path)
    for leftover in folder.iterdir():
        leftover.unlink()
    folder.rmdir()


def write_trajectory_bag(path, plans, topic, states=(), first_ns=10**9, step_ns=10**9):
    """An MCAP bag of trajectory_msgs/JointTrajectory `plans` (dicts of the message's fields,
    time_from_start in seconds or {sec, nanosec}) on `topic`, logged at first_ns + k step_ns,
    and of JointStates `states` ((log_ns, names, position) rows, zero velocities) on
    /joint_states, written with rosbags directly."""
    from pathlib import Path

    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_JAZZY)
    types = store.types
    js, traj = types['sensor_msgs/msg/JointState'], types['trajectory_msgs/msg/JointTrajectory']
    point, duration = (types['trajectory_msgs/msg/JointTrajectoryPoint'],
                       types['builtin_interfaces/msg/Duration'])
    header, time = types['std_msgs/msg/Header'], types['builtin_interfaces/msg/Time']
    folder = Path(path).with_suffix('.dir')
    with Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        if states:
            joints = writer.add_connection('/joint_states', js.__msgtype__, typestore=store)
        trajectories = writer.add_connection(topic, traj.__msgtype__, typestore=store)
        for ns, names, position in states:
            msg = js(header=header(stamp=time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id=''),
                     name=list(names), position=np.asarray(position, dtype=float),
                     velocity=np.zeros(len(names)), effort=np.zeros(0))
            writer.write(joints, ns, store.serialize_cdr(msg, js.__msgtype__))
        for k, data in enumerate(plans):
            points = []
            for p in data['points']:
                t = p['time_from_start']
                seconds = t if not isinstance(t, dict) else t['sec'] + t['nanosec'] * 1e-9
                points.append(point(
                    positions=np.asarray(p['positions'], float),
                    velocities=np.asarray(p.get('velocities', []), float),
                    accelerations=np.asarray(p.get('accelerations', []), float),
                    effort=np.zeros(0),
                    time_from_start=duration(sec=int(seconds),
                                             nanosec=int(round((seconds % 1) * 1e9)))))
            msg = traj(header=header(stamp=time(sec=0, nanosec=0), frame_id=''),
                       joint_names=list(data['joint_names']), points=points)
            writer.write(trajectories, first_ns + k * step_ns,
                         store.serialize_cdr(msg, traj.__msgtype__))
    os.replace(folder / f'{folder.name}.mcap', path)
    for leftover in folder.iterdir():
        leftover.unlink()
    folder.rmdir()

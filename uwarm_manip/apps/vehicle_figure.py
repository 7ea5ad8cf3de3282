"""`alpha5_vehicle_motion.png`: what the vehicle's motion changes for the real BlueROV2 + Alpha 5
run (bags/alpha5_hinsdale2023_traj003-1.mcap, Hinsdale wave basin).

The bag's JointStates are replayed twice through the same pipeline as `uwarm-manip replay`:
once on a still base (the arm file's gravity), once with the vehicle's motion from the bag's
IMU and odometry (`--imu-topic /imu --odometry-topic /odometry`). Panels, over time, water:
the scaled dynamic-manipulability measure and the guaranteed acceleration (capability), still
and moving; how much the motion changes them and the smallest scaled acceleration (moving /
still - 1, %); the share of a joint's torque limit the vehicle's motion takes
(vehicle_bias_fraction); and the vehicle's roll, pitch (deg) and heave (m, odometry z) from the
same bag.
"""
import math

import numpy as np
from matplotlib.figure import Figure

from ..bag.pipeline import Products, results
from ..bag.samples import Sequencer
from ..bag.source import JointStateSource, iter_messages, open_bag, topic_connections
from ..bag.vehicle import ODOMETRY_TYPE, VehicleStates, vehicle_source

PANELS = (('water/scaled/measure', 'scaled measure,\nwater (m/s$^2$)$^m$'),
          ('water/capability/guaranteed_acceleration', 'guaranteed acceleration,\nwater '
                                                       '(m/s$^2$)'))
CHANGES = (('water/scaled/measure', 'scaled measure', '#1f5fd6'),
           ('water/capability/guaranteed_acceleration', 'guaranteed acceleration', '#c2452d'),
           ('water/scaled/min_acceleration', 'min scaled acceleration', '#2a9d4b'))
STILL = dict(color='#888888', lw=1.0, label='still base')
MOVING = dict(color='#1f5fd6', lw=1.2, label='moving vehicle')


def replay_columns(bag, arm, topic, vehicle=None):
    """(stamps s, {key: (N,)}) of every JointState of `bag`, with `vehicle` (VehicleTopics) or
    on a still base."""
    stamps, parts = [], []
    with JointStateSource(bag, topic, arm.joint_state_names) as source, \
            vehicle_source(bag, vehicle) as motion:
        states = VehicleStates(motion, arm, vehicle) if motion else None
        for result in results(source, arm, Products(), 1, Sequencer(arm.dof, arm.locked, states)):
            stamps.append(result.stamp_ns)
            parts.append(result.columns)
    columns = {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}
    return np.concatenate(stamps) / 1e9, columns


def vehicle_attitude(bag, odometry_topic):
    """(stamps s, roll rad, pitch rad, heave m) of the vehicle from its odometry: the child
    frame's attitude in the world (z up) as Z-Y-X angles, and the position's z."""
    reader = open_bag(bag)
    try:
        connections = topic_connections(reader, str(bag), odometry_topic, ODOMETRY_TYPE)
        rows = []
        for _, msg in iter_messages(reader, str(bag), connections):
            o, stamp = msg.pose.pose.orientation, msg.header.stamp
            x, y, z, w = o.x, o.y, o.z, o.w
            roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
            pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
            rows.append((stamp.sec + stamp.nanosec * 1e-9, roll, pitch, msg.pose.pose.position.z))
    finally:
        reader.close()
    return tuple(np.array(column) for column in zip(*rows))


def vehicle_motion_figure(bag, arm, vehicle, target, topic='/joint_states', title=''):
    """Write the figure (PNG) for `bag` and `arm` with `vehicle` (VehicleTopics with an
    odometry topic); returns the two runs' columns (still, moving) for the caller's summary."""
    t_still, still = replay_columns(bag, arm, topic)
    t_moving, moving = replay_columns(bag, arm, topic, vehicle)
    t_odometry, roll, pitch, heave = vehicle_attitude(bag, vehicle.odometry_topic)
    t0 = t_still[0]
    figure = Figure(figsize=(10, 12), constrained_layout=True)
    axes = figure.subplots(len(PANELS) + 3, 1, sharex=True)
    for axis, (key, label) in zip(axes, PANELS):
        axis.plot(t_still - t0, still[key], **STILL)
        axis.plot(t_moving - t0, moving[key], **MOVING)
        axis.set_ylabel(label)
    change = axes[len(PANELS)]
    for key, label, colour in CHANGES:
        change.plot(t_moving - t0, 100.0 * (moving[key] / still[key] - 1.0), color=colour,
                    lw=1.0, label=label)
    change.set_ylabel('moving vs still (%)')
    share = axes[len(PANELS) + 1]
    share.plot(t_moving - t0, 100.0 * moving['water/vehicle_bias_fraction'], **MOVING)
    share.set_ylabel("vehicle's share of a\njoint torque limit (%)")
    for axis in axes[:-1]:
        axis.grid(alpha=0.3)
        axis.legend(loc='best', fontsize=8)
    attitude = axes[-1]
    attitude.plot(t_odometry - t0, np.degrees(roll), color='#2a9d4b', lw=1.0, label='roll')
    attitude.plot(t_odometry - t0, np.degrees(pitch), color='#c2452d', lw=1.0, label='pitch')
    attitude.set_ylabel('vehicle attitude (deg)')
    attitude.grid(alpha=0.3)
    heave_axis = attitude.twinx()
    heave_axis.plot(t_odometry - t0, heave - heave[0], color='#6a3d9a', lw=1.0, ls='--',
                    label='heave')
    heave_axis.set_ylabel('heave from start (m)')
    lines = attitude.get_lines() + heave_axis.get_lines()
    attitude.legend(lines, [line.get_label() for line in lines], loc='best', fontsize=8)
    attitude.set_xlabel(f'time since first sample (s), t0 = {t0:.3f} s')
    axes[0].set_title(title or f'{arm.name}: the vehicle\'s motion, water')
    figure.savefig(target, format='png', dpi=110)
    return still, moving

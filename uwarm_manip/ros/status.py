"""What the monitor's diagnostics report besides the state's values: the input bookkeeping
(`MonitorStatus` and its key-value pairs) and the level and message of an evaluated state
(`diagnostic_level`, `level_of`: computed by the compiled message layer, `vehicle_level`).
Levels are diagnostic_msgs/DiagnosticStatus's byte constants. No ROS message class is imported
here, so the bag tools' workers (`ros.encoding`) load without rclpy's message modules; the
Python builder (`ros.messages`) uses the same definitions.
"""
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..inputs.joint_states import REJECT_REASONS
from . import _codec  # type: ignore[attr-defined]  # compiled (ros/codec), no stubs

# diagnostic_msgs/DiagnosticStatus OK, WARN, ERROR, STALE (test_levels checks them)
OK, WARN, ERROR, STALE = b'\x00', b'\x01', b'\x02', b'\x03'
LEVEL_NAMES = {OK: 'OK', WARN: 'WARN', ERROR: 'ERROR', STALE: 'STALE'}


@dataclass(frozen=True)
class MonitorStatus:
    """Input bookkeeping reported in the diagnostics. received: JointStates accepted; rejected:
    reason (REJECT_REASONS) -> count; last_rejection: the last rejection's message;
    velocity_source: 'message' or 'finite_difference'; current_source: 'parameter' or 'topic';
    rejected_current: water_current messages refused; age_s: time since the last accepted
    JointState (s, receive clock); tick_errors: ticks that failed, last_tick_error the last
    one's error; waiting_for: what the node waits for before it can evaluate ('' when it has
    its arm); ignored: JointStates received while it had no arm; incompatible_qos: publishers
    whose QoS a subscription of the node cannot match; last_incompatible_qos: '<topic>:
    <policy>' of the last of them. The vehicle: vehicle_inputs the inputs configured ('imu',
    'odometry'), of them vehicle_missing those never received and vehicle_stale those whose
    last sample is older than its timeout at the evaluated stamp, vehicle_still: none usable
    (a still base with the arm file's gravity); rejected_vehicle: input -> messages refused,
    last_vehicle_rejection the last reason; vehicle_restarts: times the vehicle estimate
    started afresh (time went back, a state beyond the model's bounds), last_vehicle_restart
    the last reason. descriptions_refused: robot_description messages not used (too large, not
    a usable URDF), last_description_error the last reason. tick_policy: the live node's tick
    thread's scheduling policy ('SCHED_FIFO 80', 'SCHED_OTHER'; '' = not reported)."""
    received: int = 0
    rejected: Mapping[str, int] = field(default_factory=dict)
    last_rejection: str = ''
    velocity_source: str = 'message'
    current_source: str = 'parameter'
    rejected_current: int = 0
    age_s: float = 0.0
    tick_errors: int = 0
    last_tick_error: str = ''
    waiting_for: str = ''
    ignored: int = 0
    incompatible_qos: int = 0
    last_incompatible_qos: str = ''
    vehicle_inputs: tuple[str, ...] = ()
    vehicle_missing: tuple[str, ...] = ()
    vehicle_stale: tuple[str, ...] = ()
    vehicle_still: bool = False
    rejected_vehicle: Mapping[str, int] = field(default_factory=dict)
    last_vehicle_rejection: str = ''
    vehicle_restarts: int = 0
    last_vehicle_restart: str = ''
    descriptions_refused: int = 0
    last_description_error: str = ''
    tick_policy: str = ''

    @property
    def rejected_total(self):
        return int(sum(self.rejected.values()))

    def vehicle_problem(self):
        """'' when every configured vehicle input is in use, else a sentence naming the
        missing or stale ones and the fallback in force."""
        if not (self.vehicle_missing or self.vehicle_stale):
            return ''
        parts = [f'{kind} {"missing" if kind in self.vehicle_missing else "stale"}'
                 for kind in self.vehicle_inputs
                 if kind in self.vehicle_missing or kind in self.vehicle_stale]
        if self.vehicle_still:
            fallback = "a still base with the arm file's gravity"
        elif 'imu' in self.vehicle_missing + self.vehicle_stale:
            fallback = 'the odometry alone'
        else:
            fallback = 'the IMU alone (vehicle velocity 0)'
        return f'vehicle input {", ".join(parts)}: using {fallback}'


# ---------------------------------------------------------------- diagnostics


def _status_values(status):
    values = [('received', status.received), ('rejected', status.rejected_total)]
    values += [(f'rejected/{reason}', status.rejected.get(reason, 0)) for reason in REJECT_REASONS]
    values += [('last_rejection', status.last_rejection),
               ('velocity_source', status.velocity_source),
               ('water_current_source', status.current_source),
               ('rejected_water_current', status.rejected_current),
               ('tick_errors', status.tick_errors), ('last_tick_error', status.last_tick_error),
               ('incompatible_qos', status.incompatible_qos),
               ('last_incompatible_qos', status.last_incompatible_qos)]
    if status.vehicle_inputs:
        values += [('vehicle_inputs', ','.join(status.vehicle_inputs)),
                   ('vehicle_missing', ','.join(status.vehicle_missing)),
                   ('vehicle_stale', ','.join(status.vehicle_stale)),
                   ('vehicle_still', status.vehicle_still)]
        values += [(f'rejected_{kind}', status.rejected_vehicle.get(kind, 0))
                   for kind in status.vehicle_inputs]
        values += [('last_vehicle_rejection', status.last_vehicle_rejection),
                   ('vehicle_restarts', status.vehicle_restarts),
                   ('last_vehicle_restart', status.last_vehicle_restart)]
    if status.descriptions_refused:
        values += [('descriptions_refused', status.descriptions_refused),
                   ('last_description_error', status.last_description_error)]
    if status.tick_policy:
        values += [('tick_policy', status.tick_policy)]
    return values


def diagnostic_level(evaluation, config):
    """(level, message) from saturation, the thresholds on the scaled water measure and those
    on the water capability's guaranteed linear and angular accelerations (the worst of them;
    a figure the task space lacks is not checked): `level_of` the single-sample `evaluation`."""
    water = evaluation.media['water']
    capability = water.capability
    return level_of(evaluation.joint_names, bool(water.scaled.saturated),
                    water.scaled.torque_margin, float(water.scaled.measure),
                    capability.guaranteed_acceleration,
                    capability.guaranteed_angular_acceleration, config)


LEVELS = (OK, WARN, ERROR)   # _codec's 0 1 2


def thresholds(config):
    """The diagnostics thresholds of an OutputConfig in the compiled layer's order: error and
    warn on the scaled water measure, on the guaranteed acceleration (m/s^2), on the
    guaranteed angular acceleration (rad/s^2)."""
    return (config.error_measure, config.warn_measure, config.error_guaranteed_acceleration,
            config.warn_guaranteed_acceleration, config.error_guaranteed_angular_acceleration,
            config.warn_guaranteed_angular_acceleration)


def level_of(joint_names, saturated, torque_margin, measure, acceleration, angular, config):
    """(level, message) of `diagnostic_level` from the water medium's figures of one state:
    `saturated` (the scaled ellipsoid's flag), `torque_margin` (n,) N m, the scaled `measure`,
    the capability's guaranteed `acceleration` (m/s^2) and `angular` acceleration (rad/s^2),
    each None (or NaN) where the task space lacks it. Saturation is an ERROR naming the joints
    whose margin is <= 0; else the worst of the thresholds (ERROR / WARN '<figure> <value> below
    error_<name> <threshold>'); else OK with every figure checked; numbers as '.4g'. Computed
    by the compiled message layer (ros/codec/levels.cpp), which the bag tools' batch uses
    too."""
    def number(value):
        return np.nan if value is None else float(value)
    level, text = _codec.diagnostic_level(
        list(joint_names), bool(saturated), np.ascontiguousarray(torque_margin, dtype=float),
        float(measure), number(acceleration), number(angular), thresholds(config))
    return LEVELS[level], text


def vehicle_level(level, text, status):
    """(level, message) of `diagnostic_level` with the vehicle inputs' problem (`status`, a
    MonitorStatus): at least WARN when a configured vehicle input is missing or stale, the
    message naming it."""
    problem = status.vehicle_problem()
    if not problem:
        return level, text
    if level == OK:
        return WARN, problem
    return level, f'{text}; {problem}'

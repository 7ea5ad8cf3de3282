"""Serialized sensor_msgs/JointState (CDR bytes, as a raw subscription or a bag holds them) ->
validated samples of an arm, by the compiled message layer (`uwarm_manip.ros._codec`: the
message deserialized by sensor_msgs' own generated Fast CDR code, then checked in C++).

The checks are the monitor's input contract (`inputs.joint_states`, whose `refusal` builds
every refusal's text, so both routes refuse with the same words): no names, more than
MAX_NAMES names, duplicate names, an array whose length differs from `name` (an empty velocity
or effort is allowed), a missing arm joint, NaN / inf in an arm joint's position or velocity
(NaN for every arm joint's velocity: no velocities given), a value beyond the InputLimits, in
that order. Bytes that are no JointState (truncated, a sequence longer than the buffer, not
plain CDR) raise DamagedMessage. Trailing bytes after a complete message are ignored, as the
middleware does.

The vehicle's sensor_msgs/Imu and nav_msgs/Odometry and the water current's
geometry_msgs/Vector3Stamped are deserialized the same way (`imu_sample`, `odometry_sample`,
`current_vector`); their checks stay those of `inputs.vehicle` and the node's state, and bytes
that are no such message raise ValueError, the vehicle inputs' refusal.
"""
from typing import NamedTuple

import numpy as np

from ..inputs.joint_states import DEFAULT_LIMITS, MAX_NAMES, REJECT_REASONS, refusal
from ..inputs.vehicle import DEFAULT_VEHICLE_LIMITS, imu_fields_sample, odometry_fields_sample
from . import _codec  # type: ignore[attr-defined]  # compiled (ros/codec), no stubs

DAMAGED = 1                   # _codec's refusal codes: 0 accepted, 1 damaged, then REASONS
REASONS = dict(enumerate(REJECT_REASONS, start=2))


class Stamp(NamedTuple):
    """A decoded header stamp (builtin_interfaces/Time's fields, without the message object)."""
    sec: int
    nanosec: int


class DamagedMessage(ValueError):
    """Bytes that are no serialized JointState; the text says what the deserializer met."""


def _refused(outcome, limits):
    code, field, names, count, length, value, problem = outcome
    if code == DAMAGED:
        return DamagedMessage(f'not a serialized sensor_msgs/JointState: {problem}')
    return refusal(REASONS[code], field, names, count, length, value, limits)


class RawJointStates:
    """The decoder of one arm's JointStates: `joint_names` (the names its JointStates carry, in
    the arm's order) and `locked` (its LockedJoints: the values a message carries for them are
    reported, clamped into the joints' limits), under `limits` (InputLimits)."""

    def __init__(self, joint_names, locked=(), limits=DEFAULT_LIMITS):
        self.joint_names = tuple(joint_names)
        self.locked = tuple(locked)
        self.limits = limits
        self._decoder = _codec.JointStateDecoder(
            list(self.joint_names), [j.state_name for j in self.locked],
            float(limits.joint_position), float(limits.joint_speed), MAX_NAMES)
        self._lower = np.array([j.lower for j in self.locked], dtype=float)
        self._upper = np.array([j.upper for j in self.locked], dtype=float)

    def decode(self, data):
        """(sec, nanosec, q, qd or None, locked values (NaN: not carried)) of one serialized
        JointState; JointStateError when the contract refuses it, DamagedMessage for bytes
        that are no JointState."""
        outcome = self._decoder.decode(data)
        if outcome[0] != 0:
            raise _refused(outcome, self.limits)
        _, sec, nanosec, q, qd, locked = outcome
        return sec, nanosec, q, qd, self._clamp(locked)

    def decode_many(self, raws):
        """Many serialized JointStates at once: (accepted (N,) indices into `raws`, stamp_ns
        (N,) int64, seconds (N,) the node's float stamps, q (N, n), qd (N, n) with NaN rows
        where qd_given (N,) is False, locked (N, k) carried values, refusals [(index,
        JointStateError or DamagedMessage)] in order)."""
        accepted, sec, nanosec, q, qd, given, locked, refused = \
            self._decoder.decode_many(list(raws))
        stamp_ns = sec * 1_000_000_000 + nanosec
        seconds = sec + nanosec * 1e-9                  # the node's time_to_seconds
        problems = [(index, _refused(outcome, self.limits)) for index, outcome in refused]
        return accepted, stamp_ns, seconds, q, qd, given, self._clamp(locked), problems

    def _clamp(self, values):
        """Carried locked-joint values clamped into their limits (NaN stays NaN), as
        Joint.clamp does it."""
        if not self.locked:
            return values
        return np.where(np.isnan(values), np.nan,
                        np.minimum(np.maximum(values, self._lower), self._upper))


def imu_sample(data, limits=DEFAULT_VEHICLE_LIMITS, now_s=None):
    """(stamp s, inputs.vehicle.ImuSample) of a serialized sensor_msgs/Imu; ValueError for
    bytes that are none or values the input contract refuses (`limits`, a stamp far after
    `now_s`: inputs.vehicle.imu_sample)."""
    sec, nanosec, frame_id, orientation, covariance0, angular, linear = _codec.decode_imu(data)
    stamp_s = sec + nanosec * 1e-9
    return stamp_s, imu_fields_sample(orientation, covariance0, angular, linear, frame_id,
                                      limits, stamp_s, now_s)


def odometry_sample(data, limits=DEFAULT_VEHICLE_LIMITS, now_s=None):
    """(stamp s, inputs.vehicle.OdometrySample) of a serialized nav_msgs/Odometry; ValueError
    as for `imu_sample`."""
    sec, nanosec, child_frame_id, orientation, linear, angular = _codec.decode_odometry(data)
    stamp_s = sec + nanosec * 1e-9
    return stamp_s, odometry_fields_sample(orientation, linear, angular, child_frame_id,
                                           limits, stamp_s, now_s)


VEHICLE_READERS = {'imu': imu_sample, 'odometry': odometry_sample}


def current_vector(data):
    """(frame_id, (x, y, z) m/s) of a serialized geometry_msgs/Vector3Stamped; ValueError for
    bytes that are none."""
    _, _, frame_id, vector = _codec.decode_vector3_stamped(data)
    return frame_id, vector

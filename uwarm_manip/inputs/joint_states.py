"""sensor_msgs/JointState -> one model sample (q, qd, stamp), validated; velocity by differences.

Shared by the live node and the bag tools so that a replayed bag sees exactly the same samples.
Joints are matched by name (extra joints such as a gripper are ignored). Positions are rad
(revolute) or m (prismatic), velocities rad/s or m/s, stamps in seconds (REP 103).
"""
import math

import numpy as np

# Rejection categories (JointStateError.reason); the node counts rejections per category.
REJECT_REASONS = ('no_names', 'duplicate_names', 'length_mismatch', 'missing_joint', 'non_finite')


class JointStateError(ValueError):
    """A JointState that cannot be used: `field` is the message field (name, position, velocity,
    effort), `problem` what is wrong, `reason` one of REJECT_REASONS."""

    def __init__(self, field, problem, reason):
        super().__init__(f'JointState.{field}: {problem}')
        self.field = field
        self.problem = problem
        self.reason = reason


def time_to_seconds(stamp):
    """builtin_interfaces/Time (or anything with sec, nanosec) -> float seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def seconds_to_time(seconds):
    """float seconds (>= 0) -> builtin_interfaces/Time, nanoseconds rounded to the nearest."""
    from builtin_interfaces.msg import Time
    total = int(round(seconds * 1e9))
    return Time(sec=total // 1_000_000_000, nanosec=total % 1_000_000_000)


def _select(values, index, field, names):
    selected = np.asarray(values, dtype=float)[index]
    bad = ~np.isfinite(selected)
    if bad.any():
        which = ', '.join(names[i] for i in np.flatnonzero(bad))
        raise JointStateError(field, f'non-finite value for joint(s) {which}', 'non_finite')
    return selected


def joint_state_to_sample(msg, joint_names):
    """(q, qd or None, stamp seconds) of the arm's `joint_names` from a JointState `msg`.

    qd is None when the message carries no velocities (empty `velocity`). Raises
    JointStateError for no names, duplicate names, an array whose length differs from `name`
    (an empty velocity/effort is allowed), a missing arm joint, or NaN/inf in a used value.
    """
    names = list(msg.name)
    if not names:
        raise JointStateError('name', 'is empty (joints are matched by name)', 'no_names')
    if len(set(names)) != len(names):
        duplicates = sorted({n for n in names if names.count(n) > 1})
        raise JointStateError('name', f'duplicate joint name(s) {", ".join(duplicates)}',
                              'duplicate_names')
    for field in ('position', 'velocity', 'effort'):
        length = len(getattr(msg, field))
        if length != len(names) and not (field != 'position' and length == 0):
            raise JointStateError(field, f'has {length} values for {len(names)} names',
                                  'length_mismatch')
    lookup = {name: k for k, name in enumerate(names)}
    missing = [name for name in joint_names if name not in lookup]
    if missing:
        raise JointStateError('name', f'missing joint(s) {", ".join(missing)}', 'missing_joint')
    index = [lookup[name] for name in joint_names]
    q = _select(msg.position, index, 'position', joint_names)
    qd = _select(msg.velocity, index, 'velocity', joint_names) if len(msg.velocity) else None
    return q, qd, time_to_seconds(msg.header.stamp)


class VelocityEstimator:
    """Joint velocities for samples that carry none: backward differences of positions over
    their stamps.

    Robust to bad stamps: a repeated stamp (dt = 0) keeps the previous estimate and the previous
    reference; an older stamp (out of order, or a clock jump back) keeps the previous estimate
    and restarts differencing from that sample. Before two usable samples the estimate is zero.
    A sample that carries velocities is used as is and becomes the new reference.
    """

    def __init__(self, n):
        self._reference = None          # (q, stamp) of the last differencing reference
        self._estimate = np.zeros(n)

    def update(self, q, qd, stamp):
        """(qd to use, source) for one sample; source is 'message' or 'finite_difference'."""
        if qd is not None:
            self._reference, self._estimate = (q, stamp), np.array(qd, dtype=float)
            return qd, 'message'
        if self._reference is None:
            self._reference = (q, stamp)
            return self._estimate.copy(), 'finite_difference'
        q_ref, t_ref = self._reference
        dt = stamp - t_ref
        if dt > 0.0 and math.isfinite(dt):
            self._estimate = (q - q_ref) / dt
            self._reference = (q, stamp)
        elif dt < 0.0:
            self._reference = (q, stamp)
        return self._estimate.copy(), 'finite_difference'


class LockedJointReader:
    """The positions of an arm's locked joints (`Arm.locked`) in JointStates, as the arm keeps
    them: a joint the message does not carry (or carries as NaN / inf) keeps its last value, a
    carried value is clamped into the joint's limits. `update(msg)` returns the new values
    ({name: value}) when any changed, else None; the name lookup is redone only when the
    message's name list changes."""

    def __init__(self, locked):
        self.joints = tuple(locked)
        self.values = tuple(j.value for j in self.joints)
        self._names = None
        self._index = ()

    def update(self, msg):
        names = msg.name
        if names != self._names:
            self._names = list(names)
            lookup = {name: k for k, name in enumerate(self._names)}
            self._index = tuple(lookup.get(j.state_name) for j in self.joints)
        position = msg.position
        values = tuple(
            old if k is None or k >= len(position) or not math.isfinite(position[k])
            else joint.clamp(position[k])
            for joint, old, k in zip(self.joints, self.values, self._index))
        if values == self.values:
            return None
        self.values = values
        return {j.name: v for j, v in zip(self.joints, values)}

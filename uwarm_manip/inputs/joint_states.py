"""The JointState input contract (applied by the compiled decoder, ros.decoding); velocity by
differences.

Shared by the live node and the bag tools so that a replayed bag sees exactly the same samples.
Joints are matched by name (extra joints such as a gripper are ignored). Positions are rad
(revolute) or m (prismatic), velocities rad/s or m/s, stamps in seconds (REP 103).

Every check is linear in the message size, and a message with more than MAX_NAMES names is
refused before any of them is looked at. Values beyond the physical plausibility limits
(`InputLimits`: positions, speeds given or obtained by differencing, water current) are refused
too: they are input errors, and the model could not give finite results for them anyway.
"""
import math
from dataclasses import dataclass

import numpy as np

# Rejection categories (JointStateError.reason); the node counts rejections per category.
REJECT_REASONS = ('no_names', 'too_many_names', 'duplicate_names', 'length_mismatch',
                  'missing_joint', 'non_finite', 'implausible')
# Names a JointState may carry: a whole vehicle with its arms and grippers has well under a
# hundred joints; 20 000 names with a duplicate once stalled the node for seconds.
MAX_NAMES = 1000
ERROR_CHARS = 200          # a rejection's text is cut to this length (it goes into diagnostics)
LISTED = 5                 # names quoted in a rejection, at most
NAME_CHARS = 40            # characters of each quoted name, at most


@dataclass(frozen=True)
class InputLimits:
    """Physical plausibility limits of the monitor's inputs, applied at the door (the node's
    `max_joint_position`, `max_joint_speed`, `max_water_current` parameters; the bag tools use
    the defaults). Each is far beyond any real arm or sea and far below the compiled core's
    `INPUT_BOUNDS` (q 1e4, qd 1e3, current 100 per component), which it must not exceed.

    joint_position: |q| of each arm joint, rad | m (1000 rad are 160 turns of a continuous
    joint; subsea arms reach 0.5-3 m); joint_speed: |qd| of each arm joint, given or by
    differencing, rad/s | m/s (industrial arms' fastest joints turn at about 10 rad/s, subsea
    arms' at about 1); water_current: |each component| of the current, m/s (the fastest tidal
    races run at about 10 m/s; the arm files' own bound is 20)."""
    joint_position: float = 1000.0
    joint_speed: float = 100.0
    water_current: float = 20.0

    def check_current(self, vector, what):
        """None when the current `vector` (m/s) is finite and within the limit, else the
        problem as text (`what` names the vector)."""
        vector = np.asarray(vector, dtype=float)
        if not np.all(np.isfinite(vector)):
            return f'{what} has NaN or infinite components'
        largest = float(np.max(np.abs(vector)))
        if largest > self.water_current:
            return (f'{what} has a component of {largest:.4g} m/s, beyond max_water_current '
                    f'{self.water_current:g} m/s')
        return None


DEFAULT_LIMITS = InputLimits()


def shorten(text, limit=ERROR_CHARS):
    """`text` cut to `limit` characters (the cut marked with ...)."""
    return text if len(text) <= limit else text[:limit - 3] + '...'


def listing(names):
    """At most LISTED names, each cut to NAME_CHARS, comma-separated: a rejection's text stays
    short whatever the message holds."""
    names = list(names)
    shown = ', '.join(shorten(str(n), NAME_CHARS) for n in names[:LISTED])
    return shown + (f' and {len(names) - LISTED} more' if len(names) > LISTED else '')


class JointStateError(ValueError):
    """A JointState that cannot be used: `field` is the message field (name, position, velocity,
    effort), `problem` what is wrong, `reason` one of REJECT_REASONS. The text is at most
    ERROR_CHARS long."""

    def __init__(self, field, problem, reason):
        super().__init__(shorten(f'JointState.{field}: {problem}', ERROR_CHARS))
        self.field = field
        self.problem = problem
        self.reason = reason


def time_to_seconds(stamp):
    """builtin_interfaces/Time (or anything with sec, nanosec) -> float seconds."""
    return stamp.sec + stamp.nanosec * 1e-9

# per checked field: (the InputLimits attribute, its node parameter, the unit of its values)
FIELD_LIMITS = {'position': ('joint_position', 'max_joint_position', 'rad | m'),
                'velocity': ('joint_speed', 'max_joint_speed', 'rad/s | m/s')}


def refusal(reason, field, names=(), count=0, length=0, value=0.0, limits=DEFAULT_LIMITS):
    """The JointStateError of a refused JointState, its text the one documented for `reason`
    (REJECT_REASONS) and `field`: `names` the duplicate, missing or non-finite joints (or the
    implausible one), `count` the message's names, `length` the field's values, `value` the
    implausible value. The compiled decoder (ros.decoding), which applies the checks, refuses
    through it."""
    if reason == 'no_names':
        problem = 'is empty (joints are matched by name)'
    elif reason == 'too_many_names':
        problem = f'has {count} names, more than the {MAX_NAMES} accepted'
    elif reason == 'duplicate_names':
        problem = f'duplicate joint name(s) {listing(names)}'
    elif reason == 'length_mismatch':
        problem = f'has {length} values for {count} names'
    elif reason == 'missing_joint':
        problem = f'missing joint(s) {listing(names)}'
    elif reason == 'non_finite':
        problem = f'non-finite value for joint(s) {listing(names)}'
    elif reason == 'implausible':
        attribute, parameter, unit = FIELD_LIMITS[field]
        problem = (f'{value:.4g} {unit} for joint {listing(names)} is beyond {parameter} '
                   f'{getattr(limits, attribute):g}')
    else:
        raise ValueError(f'unknown JointState refusal {reason!r}')
    return JointStateError(field, problem, reason)


class VelocityEstimator:
    """Joint velocities for samples that carry none: backward differences of positions over
    their stamps.

    Robust to bad stamps: a repeated stamp (dt = 0) keeps the previous estimate and the previous
    reference; an older stamp (out of order, or a clock jump back) keeps the previous estimate
    and restarts differencing from that sample. Before two usable samples the estimate is zero.
    A difference faster than `max_speed` (rad/s | m/s: a position jump, or stamps nanoseconds
    apart) is refused with JointStateError reason 'implausible' and differencing restarts from
    that sample, so that a real jump (an encoder re-homed) costs one sample and a single
    outlier two. A sample that carries velocities is used as is and becomes the new reference.
    """

    def __init__(self, n):
        self._reference = None          # (q, stamp) of the last differencing reference
        self._estimate = np.zeros(n)

    def update(self, q, qd, stamp, max_speed=DEFAULT_LIMITS.joint_speed):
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
            with np.errstate(over='ignore'):
                estimate = (q - q_ref) / dt
            self._reference = (q, stamp)
            fastest = float(np.max(np.abs(estimate)))
            if not fastest <= max_speed:
                raise JointStateError('position', f'differences into {fastest:.4g} rad/s | m/s '
                                      f'over {dt:.3g} s, beyond max_joint_speed {max_speed:g}',
                                      'implausible')
            self._estimate = estimate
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
        return self.update_carried([
            math.nan if k is None or k >= len(position) or not math.isfinite(position[k])
            else joint.clamp(position[k]) for joint, k in zip(self.joints, self._index)])

    def update_carried(self, carried):
        """`update` from the values a message carries for the locked joints, in their order
        (clamped into their limits; NaN: not carried, or not finite): those keep their last
        value."""
        values = tuple(old if math.isnan(value) else float(value)
                       for old, value in zip(self.values, carried))
        if values == self.values:
            return None
        self.values = values
        return {j.name: v for j, v in zip(self.joints, values)}

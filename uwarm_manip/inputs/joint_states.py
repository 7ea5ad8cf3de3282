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
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Literal, Protocol, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..description.arm import LockedJoint

# JointStateError, ERROR_CHARS and shorten are imported from here too (bag/, ros/, test/)
from .errors import ERROR_CHARS as ERROR_CHARS
from .errors import JointStateError as JointStateError
from .errors import RejectReason
from .errors import shorten as shorten

# Rejection categories (JointStateError.reason); the node counts rejections per category.
REJECT_REASONS: tuple[RejectReason, ...] = get_args(RejectReason)
# Names a JointState may carry: a whole vehicle with its arms and grippers has well under a
# hundred joints; 20 000 names with a duplicate once stalled the node for seconds.
MAX_NAMES = 1000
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

    def check_current(self, vector: ArrayLike, what: str) -> str | None:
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


class Time(Protocol):
    """builtin_interfaces/Time's fields (rclpy's, rosbags' or ros.decoding's Stamp)."""

    @property
    def sec(self) -> int: ...

    @property
    def nanosec(self) -> int: ...


class Values(Protocol):
    """A message's float array (rclpy: array.array, rosbags: numpy, tests: lists)."""

    def __len__(self) -> int: ...

    def __getitem__(self, index: int, /) -> float: ...


class Header(Protocol):
    @property
    def stamp(self) -> Time: ...


class JointStateMessage(Protocol):
    """What is read of a sensor_msgs/JointState (rclpy's or rosbags' message class)."""

    @property
    def header(self) -> Header: ...

    @property
    def name(self) -> Sequence[str]: ...

    @property
    def position(self) -> Values: ...

    @property
    def velocity(self) -> Values: ...

    @property
    def effort(self) -> Values: ...


def listing(names: Iterable[object]) -> str:
    """At most LISTED names, each cut to NAME_CHARS, comma-separated: a rejection's text stays
    short whatever the message holds."""
    names = list(names)
    shown = ', '.join(shorten(str(n), NAME_CHARS) for n in names[:LISTED])
    return shown + (f' and {len(names) - LISTED} more' if len(names) > LISTED else '')


def time_to_seconds(stamp: Time) -> float:
    """builtin_interfaces/Time (or anything with sec, nanosec) -> float seconds."""
    return stamp.sec + stamp.nanosec * 1e-9

# per checked field: (the InputLimits attribute, its node parameter, the unit of its values)
FIELD_LIMITS = {'position': ('joint_position', 'max_joint_position', 'rad | m'),
                'velocity': ('joint_speed', 'max_joint_speed', 'rad/s | m/s')}


def refusal(reason: RejectReason, field: str, names: Iterable[object] = (), count: int = 0,
            length: int = 0, value: float = 0.0,
            limits: InputLimits = DEFAULT_LIMITS) -> JointStateError:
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

    def __init__(self, n: int) -> None:
        # (q, stamp) of the last differencing reference
        self._reference: tuple[NDArray[np.float64], float] | None = None
        self._estimate = np.zeros(n)

    def update(self, q: NDArray[np.float64], qd: NDArray[np.float64] | None, stamp: float,
               max_speed: float = DEFAULT_LIMITS.joint_speed
               ) -> tuple[NDArray[np.float64], Literal['message', 'finite_difference']]:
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

    def __init__(self, locked: Iterable[LockedJoint]) -> None:
        self.joints = tuple(locked)
        self.values: tuple[float, ...] = tuple(j.value for j in self.joints)
        self._names: list[str] | None = None
        self._index: tuple[int | None, ...] = ()

    def update(self, msg: JointStateMessage) -> dict[str, float] | None:
        names = msg.name
        if names != self._names:
            self._names = list(names)
            lookup = {name: k for k, name in enumerate(self._names)}
            self._index = tuple(lookup.get(j.state_name) for j in self.joints)
        position = msg.position
        return self.update_carried([
            math.nan if k is None or k >= len(position) or not math.isfinite(position[k])
            else joint.clamp(position[k]) for joint, k in zip(self.joints, self._index)])

    def update_carried(self, carried: Iterable[float]) -> dict[str, float] | None:
        """`update` from the values a message carries for the locked joints, in their order
        (clamped into their limits; NaN: not carried, or not finite): those keep their last
        value."""
        values = tuple(old if math.isnan(value) else float(value)
                       for old, value in zip(self.values, carried))
        if values == self.values:
            return None
        self.values = values
        return {j.name: v for j, v in zip(self.joints, values)}

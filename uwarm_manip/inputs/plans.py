"""trajectory_msgs/JointTrajectory (a message, or its fields as YAML/JSON data) -> a `Plan`.

Joints are matched by name through the same names as JointStates (`Arm.joint_state_names`:
a URDF arm's hydrodynamics file may map a driver's names); the arm's locked joints may appear
and are ignored, any other name is refused, and so is a plan that leaves out an arm joint.
`time_from_start` is builtin_interfaces/Duration ({sec, nanosec}) or, in a file, a number of
seconds. Every problem is one PlanError line naming the field.
"""
from collections import Counter
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from ..description.arm import Arm
from ..model.spline import MAX_POINTS, Plan, PlanError, make_plan
from .joint_states import MAX_NAMES, listing


class JointTrajectoryMessage(Protocol):
    """What is read of a trajectory_msgs/JointTrajectory (rclpy's or rosbags' class); its
    points are read field by field and checked."""

    @property
    def joint_names(self) -> Sequence[str]: ...

    @property
    def points(self) -> Sequence[object]: ...


def _seconds(value: object, where: str) -> float:
    """A time_from_start (a number of seconds, {sec, nanosec} or a Duration) in seconds."""
    if isinstance(value, dict):
        unknown = set(value) - {'sec', 'nanosec'}
        if unknown or 'sec' not in value:
            raise PlanError(f'{where}: give seconds or {{sec, nanosec}}, got keys '
                            f'{listing(sorted(map(str, value)))}')
        sec, nanosec = value['sec'], value.get('nanosec', 0)
    elif hasattr(value, 'sec') and hasattr(value, 'nanosec'):
        sec, nanosec = value.sec, value.nanosec
    else:
        sec, nanosec = value, 0
    for part in (sec, nanosec):
        if isinstance(part, bool) or not isinstance(part, (int, float, np.integer, np.floating)):
            raise PlanError(f'{where}: {part!r} is not a number')
    return float(sec) + float(nanosec) * 1e-9


def _column_order(names: object, arm: Arm) -> tuple[list[int], int]:
    """Index into the plan's joint columns of each arm joint (arm order)."""
    if not isinstance(names, (list, tuple)) or not names:
        raise PlanError('joint_names: must be a non-empty list of names')
    if len(names) > MAX_NAMES:
        raise PlanError(f'joint_names: {len(names)} names, more than the {MAX_NAMES} accepted')
    texts = [str(n) for n in names]
    duplicates = [n for n, c in Counter(texts).items() if c > 1]
    if duplicates:
        raise PlanError(f'joint_names: duplicate name(s) {listing(duplicates)}')
    known = set(arm.joint_state_names) | {j.state_name for j in arm.locked}
    unknown = [n for n in texts if n not in known]
    if unknown:
        raise PlanError(f'joint_names: unknown joint(s) {listing(unknown)} (the arm has '
                        f'{listing(arm.joint_state_names)})')
    lookup = {name: k for k, name in enumerate(texts)}
    missing = [n for n in arm.joint_state_names if n not in lookup]
    if missing:
        raise PlanError(f'joint_names: missing arm joint(s) {listing(missing)}')
    return [lookup[n] for n in arm.joint_state_names], len(texts)


def _field(point: object, key: str) -> Any:
    """The raw value of `key` of a point (a JointTrajectoryPoint or a mapping from a file),
    None when absent; the caller checks it."""
    return point.get(key) if isinstance(point, dict) else getattr(point, key, None)


def _values(point: object, key: str, count: int, where: str,
            required: bool) -> NDArray[np.float64] | None:
    value = _field(point, key)
    if value is None or (not isinstance(value, str) and len(value) == 0):
        if required:
            raise PlanError(f'{where}.{key}: missing (every point needs positions)')
        return None
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise PlanError(f'{where}.{key}: not a list of numbers') from None
    if array.shape != (count,):
        raise PlanError(f'{where}.{key}: {array.size} values for {count} joint_names')
    if not np.all(np.isfinite(array)):
        raise PlanError(f'{where}.{key}: NaN or infinite')
    return array


def plan_from_fields(joint_names: object, points: Sequence[object], arm: Arm) -> Plan:
    """A Plan of the arm from JointTrajectory fields: `joint_names` and `points`, each a
    JointTrajectoryPoint or a dict with positions, velocities, accelerations (optional) and
    time_from_start."""
    order, count = _column_order(joint_names, arm)
    if not isinstance(points, (list, tuple)) and not hasattr(points, '__len__'):
        raise PlanError('points: must be a list')
    if len(points) > MAX_POINTS:
        raise PlanError(f'points: {len(points)} points, more than the {MAX_POINTS} accepted')
    if not len(points):
        raise PlanError('points: the plan has no points')
    times: list[float] = []
    positions: list[np.ndarray] = []
    velocities: list[np.ndarray | None] = []
    accelerations: list[np.ndarray | None] = []
    for k, point in enumerate(points):
        where = f'points[{k}]'
        if not isinstance(point, dict) and not hasattr(point, 'positions'):
            raise PlanError(f'{where}: not a point (a mapping with positions, ...)')
        stamp = _field(point, 'time_from_start')
        if stamp is None:
            raise PlanError(f'{where}.time_from_start: missing')
        times.append(_seconds(stamp, f'{where}.time_from_start'))
        position = _values(point, 'positions', count, where, True)
        assert position is not None                    # required: missing ones raise
        positions.append(position[order])
        for key, rows in (('velocities', velocities), ('accelerations', accelerations)):
            value = _values(point, key, count, where, False)
            rows.append(None if value is None else value[order])
    return make_plan(times, np.array(positions), velocities, accelerations)


def plan_from_message(msg: JointTrajectoryMessage, arm: Arm) -> Plan:
    """A Plan of the arm from a trajectory_msgs/JointTrajectory message."""
    return plan_from_fields(list(msg.joint_names), list(msg.points), arm)


def plan_from_data(data: object, arm: Arm) -> Plan:
    """A Plan of the arm from a YAML/JSON document with the message's fields."""
    if not isinstance(data, dict):
        raise PlanError('the plan must be a mapping with joint_names and points')
    unknown = set(data) - {'header', 'joint_names', 'points'}
    if unknown:
        raise PlanError(f'unknown key(s) {listing(sorted(map(str, unknown)))} (a '
                        'JointTrajectory has header, joint_names, points)')
    for key in ('joint_names', 'points'):
        if key not in data:
            raise PlanError(f'{key}: missing')
    return plan_from_fields(data['joint_names'], data['points'], arm)

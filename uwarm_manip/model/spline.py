"""A planned joint trajectory and the joint trajectory controller's spline through it.

`Plan` holds a trajectory_msgs/JointTrajectory's content in the arm's joint order: waypoint
times (s from the plan's start), positions (rad | m) and, per point, optional velocities
(rad/s | m/s) and accelerations (rad/s^2 | m/s^2). `sample_plan` samples q, qd, qdd the way
ros2_controllers' joint_trajectory_controller does with `interpolation_method: splines`
(joint_trajectory_controller/src/trajectory.cpp, `interpolate_between_points`), segment by
segment:

- quintic Hermite where both ends give positions, velocities and accelerations;
- cubic Hermite where both give positions and velocities (qdd linear in the segment);
- linear where either end gives positions only: qd the segment's slope, qdd = 0, so the
  velocity jumps at the segment's ends (`velocity_jumps` lists them).

Time t in a segment [t_i, t_i+1) belongs to it (the controller's `t0 <= t < t1`); from the last
point on the controller holds that point (its velocities and accelerations, zero where not
given). A plan whose first point has time_from_start > 0 starts from the state the arm is in
when the plan arrives (`start`: the controller's "state before the trajectory message"; with
no start given, the first point held still), its velocities and accelerations zero where the
first point gives them and the start does not.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

# Per-point optional values of a plan (velocities or accelerations): a (P, n) array, or P rows
# each None / empty (not given) or n values.
PointRows = NDArray[np.float64] | Sequence[Sequence[float] | NDArray[np.float64] | None]
# A joint-velocity jump at a knot: (time s, joint index, jump rad/s | m/s).
VelocityJump = tuple[float, int, float]

# Waypoints of a plan, at most (MoveIt plans have tens to a few hundred; 10^5 is hostile).
MAX_POINTS = 10_000
# Samples of one check, at most (a 10-minute plan at 100 Hz).
MAX_SAMPLES = 60_000


class PlanError(ValueError):
    """A plan that cannot be sampled: one line naming the field and what is wrong."""


@dataclass(frozen=True)
class Plan:
    """times (P,) s, strictly increasing, >= 0; positions (P, n); velocities, accelerations
    (P, n) with NaN rows where a point does not give them (`has_velocity`, `has_acceleration`
    (P,) bool say which). Joints in the arm's order."""
    times: NDArray[np.float64]
    positions: NDArray[np.float64]
    velocities: NDArray[np.float64]
    accelerations: NDArray[np.float64]
    has_velocity: NDArray[np.bool_]
    has_acceleration: NDArray[np.bool_]

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    @property
    def n_points(self) -> int:
        return len(self.times)


def make_plan(times: ArrayLike, positions: ArrayLike, velocities: PointRows | None = None,
              accelerations: PointRows | None = None) -> Plan:
    """A validated Plan. times (P,); positions (P, n); velocities, accelerations: None, a
    (P, n) array, or a list of P rows each None / empty (not given) or n values. Raises
    PlanError naming the field: no points, more than MAX_POINTS, wrong lengths, NaN or
    infinite values, times negative or not strictly increasing, accelerations without
    velocities (the controller would not interpolate such a point)."""
    time = np.asarray(times, dtype=float).reshape(-1)
    count = len(time)
    if count == 0:
        raise PlanError('points: the plan has no points')
    if count > MAX_POINTS:
        raise PlanError(f'points: {count} points, more than the {MAX_POINTS} accepted')
    position = np.asarray(positions, dtype=float)
    if position.ndim != 2 or position.shape[0] != count:
        raise PlanError(f'points.positions: {position.shape} values for {count} points')
    n = position.shape[1]
    if not np.all(np.isfinite(time)):
        raise PlanError('points.time_from_start: NaN or infinite')
    if time[0] < 0.0:
        raise PlanError(f'points[0].time_from_start: {time[0]:g} s is negative')
    steps = np.flatnonzero(np.diff(time) <= 0.0)
    if len(steps):
        k = int(steps[0]) + 1
        raise PlanError(f'points[{k}].time_from_start: {time[k]:.9g} s does not follow '
                        f'{time[k - 1]:.9g} s (times must increase)')
    bad = np.flatnonzero(~np.isfinite(position).all(axis=1))
    if len(bad):
        raise PlanError(f'points[{bad[0]}].positions: NaN or infinite')
    rows: dict[str, tuple[NDArray[np.float64], NDArray[np.bool_]]] = {}
    for field, value in (('velocities', velocities), ('accelerations', accelerations)):
        array = np.full((count, n), np.nan)
        given = np.zeros(count, dtype=bool)
        if value is not None:
            listed = list(value) if isinstance(value, np.ndarray) and value.ndim == 2 else value
            if len(listed) != count:
                raise PlanError(f'points.{field}: {len(listed)} rows for {count} points')
            for k, entry in enumerate(listed):
                if entry is None or len(entry) == 0:
                    continue
                row = np.asarray(entry, dtype=float)
                if row.shape != (n,):
                    raise PlanError(f'points[{k}].{field}: {row.size} values for {n} joints')
                if not np.all(np.isfinite(row)):
                    raise PlanError(f'points[{k}].{field}: NaN or infinite')
                array[k], given[k] = row, True
        rows[field] = (array, given)
    (vel, has_vel), (acc, has_acc) = rows['velocities'], rows['accelerations']
    lone = np.flatnonzero(has_acc & ~has_vel)
    if len(lone):
        raise PlanError(f'points[{lone[0]}].accelerations: given without velocities')
    for frozen in (time, position, vel, acc, has_vel, has_acc):
        frozen.setflags(write=False)
    return Plan(time, position, vel, acc, has_vel, has_acc)


@dataclass(frozen=True)
class Samples:
    """The plan sampled: time (N,) s; q, qd, qdd (N, n); segment (N,) the index of the
    waypoint each sample's segment ends at (0: the segment from the start state; P: after the
    last point); velocity_jumps [(time s, joint index, jump rad/s | m/s)] at the knots where qd
    is discontinuous (linear segments)."""
    time: NDArray[np.float64]
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    qdd: NDArray[np.float64]
    segment: NDArray[np.intp]
    velocity_jumps: tuple[VelocityJump, ...]


def _coefficients(t0: float, p0: NDArray[np.float64], v0: NDArray[np.float64],
                  a0: NDArray[np.float64], t1: float, p1: NDArray[np.float64],
                  v1: NDArray[np.float64], a1: NDArray[np.float64],
                  kind: int) -> NDArray[np.float64]:
    """(n, 6) polynomial coefficients in the local time (s) of one segment, as the controller
    computes them (kind 0 linear, 1 cubic, 2 quintic)."""
    n = len(p0)
    c = np.zeros((n, 6))
    d = t1 - t0
    c[:, 0] = p0
    if kind == 0:
        c[:, 1] = (p1 - p0) / d
    elif kind == 1:
        c[:, 1] = v0
        c[:, 2] = (-3.0 * p0 + 3.0 * p1 - 2.0 * v0 * d - v1 * d) / d ** 2
        c[:, 3] = (2.0 * p0 - 2.0 * p1 + v0 * d + v1 * d) / d ** 3
    else:
        d2 = d * d
        c[:, 1] = v0
        c[:, 2] = 0.5 * a0
        c[:, 3] = (-20.0 * p0 + 20.0 * p1 - 3.0 * a0 * d2 + a1 * d2 - 12.0 * v0 * d
                   - 8.0 * v1 * d) / (2.0 * d ** 3)
        c[:, 4] = (30.0 * p0 - 30.0 * p1 + 3.0 * a0 * d2 - 2.0 * a1 * d2 + 16.0 * v0 * d
                   + 14.0 * v1 * d) / (2.0 * d ** 4)
        c[:, 5] = (-12.0 * p0 + 12.0 * p1 - a0 * d2 + a1 * d2 - 6.0 * v0 * d
                   - 6.0 * v1 * d) / (2.0 * d ** 5)
    return c


def _polynomial(c: NDArray[np.float64], tau: NDArray[np.float64]
                ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """q, qd, qdd of coefficients c (N, n, 6) at local times tau (N,)."""
    powers = tau[:, None] ** np.arange(6)[None, :]                        # (N, 6)
    q = np.einsum('snk,sk->sn', c, powers)
    qd = np.einsum('snk,sk->sn', c[:, :, 1:] * np.arange(1, 6), powers[:, :5])
    qdd = np.einsum('snk,sk->sn', c[:, :, 2:] * np.array([2.0, 6.0, 12.0, 20.0]), powers[:, :4])
    return q, qd, qdd


def sample_times(plan: Plan, dt: float) -> NDArray[np.float64]:
    """0, dt, 2 dt, ... up to the last point's time, merged with every waypoint's time (s)."""
    if not (np.isfinite(dt) and dt > 0.0):
        raise PlanError(f'dt: {dt!r} must be a positive number of seconds')
    count = int(np.floor(plan.duration / dt)) + 1
    if count + plan.n_points > MAX_SAMPLES:
        raise PlanError(f'dt: {dt:g} s gives {count} samples over the plan\'s '
                        f'{plan.duration:g} s, more than the {MAX_SAMPLES} accepted')
    grid = np.arange(count) * dt
    knots = np.concatenate([[0.0], plan.times])
    # grid times within round-off of a waypoint are that waypoint's
    right = np.clip(np.searchsorted(knots, grid), 1, len(knots) - 1)
    nearest = np.minimum(np.abs(grid - knots[right - 1]), np.abs(grid - knots[right]))
    return np.union1d(grid[nearest > 1e-9 * max(1.0, plan.duration)], knots)


def sample_plan(plan: Plan, times: ArrayLike,
                start: tuple[ArrayLike, ArrayLike | None] | None = None) -> Samples:
    """q, qd, qdd of the controller's spline at `times` (s from the plan's start, (N,)).

    start: (q, qd or None) of the arm when the plan arrives (used only when the first point's
    time is > 0; None: the first point held still)."""
    time = np.asarray(times, dtype=float)
    n = plan.positions.shape[1]
    # The knots: the start state at t = 0 when the first point is later, then every point.
    knot_t = plan.times
    knot_p, knot_v, knot_a = plan.positions, plan.velocities, plan.accelerations
    has_v, has_a = plan.has_velocity, plan.has_acceleration
    lead = plan.times[0] > 0.0
    if lead:
        q0 = plan.positions[0] if start is None else np.asarray(start[0], dtype=float)
        v0 = np.zeros(n) if start is None or start[1] is None else np.asarray(start[1], float)
        knot_t = np.concatenate([[0.0], knot_t])
        knot_p = np.vstack([q0, knot_p])
        knot_v = np.vstack([v0, knot_v])
        knot_a = np.vstack([np.zeros(n), knot_a])
        has_v = np.concatenate([[has_v[0]], has_v])
        has_a = np.concatenate([[has_a[0]], has_a])
    segments = len(knot_t) - 1
    coefficients = np.zeros((segments + 1, n, 6))
    for s in range(segments):
        kind = 2 if has_v[s] and has_v[s + 1] and has_a[s] and has_a[s + 1] else (
            1 if has_v[s] and has_v[s + 1] else 0)
        coefficients[s] = _coefficients(knot_t[s], knot_p[s], knot_v[s], knot_a[s],
                                        knot_t[s + 1], knot_p[s + 1], knot_v[s + 1],
                                        knot_a[s + 1], kind)
    # After the last knot: hold it (velocities, accelerations zero where not given).
    last = coefficients[segments]
    last[:, 0] = knot_p[-1]
    last[:, 1] = knot_v[-1] if has_v[-1] else 0.0
    last[:, 2] = 0.5 * knot_a[-1] if has_a[-1] else 0.0
    index = np.clip(np.searchsorted(knot_t, time, side='right') - 1, 0, segments)
    local = np.where(index < segments, time - knot_t[index], 0.0)
    q, qd, qdd = _polynomial(coefficients[index], local)
    # Velocity jumps: before the plan (the start's velocity, zero when none is given) against
    # the first segment, and at every knot the left limit of segment s-1 against segment s.
    prior = np.zeros(n) if start is None or start[1] is None else np.asarray(start[1], float)
    ends = [prior]
    for s in range(1, segments + 1):
        _, left, _ = _polynomial(coefficients[s - 1][None], np.array([knot_t[s] - knot_t[s - 1]]))
        ends.append(left[0])
    jumps: list[VelocityJump] = []
    for s, before in enumerate(ends):
        after = coefficients[s][:, 1]
        for j in np.flatnonzero(np.abs(after - before) > 1e-9 * (1.0 + np.abs(after))):
            jumps.append((float(knot_t[s]), int(j), float(after[j] - before[j])))
    jumps.sort()
    segment = index + (0 if lead else 1)
    for frozen in (time, q, qd, qdd, segment):
        frozen.setflags(write=False)
    return Samples(time, q, qd, qdd, segment, tuple(jumps))

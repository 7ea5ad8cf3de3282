"""Will a planned trajectory stay within the joint torque limits, in water and in air?

`check_plan` samples a `Plan` along the joint trajectory controller's spline (`spline.py`) and
evaluates the model at every sample in one batch (docs/model.md, "A planned trajectory"): the
torque the plan needs, tau = M(q) qdd + h(q, qd) (N m | N, per joint; h with the current, gravity
and the vehicle's motion as given, constant over the plan), the torque ratio
r = max_j |tau_j| / tau_max_j, the first and the worst violation, the section 4 figures along
the plan (guaranteed acceleration m/s^2, scaled measure) and the uniform slow-down: the
smallest k for which the same path run k times slower (qd / k, qdd / k^2 at the same points)
stays within the limits at every sample, with the full model at every trial k.

The slow-down search brackets k, then bisects it in log k to a relative width of 1e-8, each
trial evaluating only the samples that were over a limit at the bracket's lower end, and checks
every sample at the result (if one that was within the limits lower down is over at the result,
the bracket moves up and the search goes on: the per-sample ratio need not fall with k).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TypedDict

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..description.arm import Arm
from .compiled import CompiledModel, compiled_model
from .errors import StateError
from .evaluation import MEDIA, evaluate
from .spline import Plan, Samples, sample_plan, sample_times

FloatArray = NDArray[np.float64]
IndexArray = NDArray[np.intp]

K_MAX = 1000.0          # slowest trial: beyond it the plan is taken as infeasible at any speed
K_MIN = 1e-3            # fastest trial (and no faster than the core's joint-speed bound)
RELATIVE_WIDTH = 1e-8   # the bisection stops when k_hi / k_lo - 1 is below this
BRACKET_STEP = 1.25     # first bracket: the closed-form estimate times / over this
SPEED_BOUND = 1e3       # the compiled core's |qd| bound (rad/s | m/s), see _core.INPUT_BOUNDS
ACCEL_BOUND = 1e8       # and its inverse dynamics' |qdd| bound (rad/s^2 | m/s^2)


@dataclass(frozen=True)
class Violation:
    """A sample's most loaded joint: time s, joint name, ratio |tau| / tau_max, sample index."""
    time: float
    joint: str
    ratio: float
    index: int


@dataclass(frozen=True)
class Lowest:
    """The lowest value of a figure along the plan and the time (s) and sample where."""
    value: float
    time: float
    index: int


@dataclass(frozen=True)
class MediumCheck:
    """One medium's verdict. tau (N, n) N m | N; joint_ratio (N, n) |tau| / tau_max;
    torque_ratio (N,) its largest per sample; feasible: every sample within the limits;
    first_violation (None when feasible) and worst (the largest ratio) as Violation;
    slowdown: the smallest uniform k (None: infeasible at any speed, i.e. at k = K_MAX);
    guaranteed_acceleration (N,) m/s^2 and scaled_measure (N,) at the planned (q, qd), and their
    lowest values."""
    tau: FloatArray
    joint_ratio: FloatArray
    torque_ratio: FloatArray
    feasible: bool
    first_violation: Violation | None
    worst: Violation
    slowdown: float | None
    guaranteed_acceleration: FloatArray
    scaled_measure: FloatArray
    lowest_guaranteed_acceleration: Lowest
    lowest_scaled_measure: Lowest


@dataclass(frozen=True)
class PlanCheck:
    """A plan checked: joint_names (the arm's), samples (time, q, qd, qdd, velocity jumps),
    tool_position (N, 3) m, the end-effector point in the base frame at every sample, and
    media {'water': MediumCheck, 'air': MediumCheck}."""
    joint_names: tuple[str, ...]
    samples: Samples
    tool_position: FloatArray
    media: dict[str, MediumCheck]

    @property
    def time(self) -> FloatArray:
        return self.samples.time


class VehicleInputs(TypedDict):
    """The inputs `evaluate` takes besides the joints' (held constant over a plan)."""
    current: ArrayLike | None
    gravity: ArrayLike | None
    base_twist: ArrayLike | None
    base_accel: ArrayLike | None


def joint_torques(arm: Arm | CompiledModel, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
                  current: ArrayLike | None = None, gravity: ArrayLike | None = None,
                  base_twist: ArrayLike | None = None,
                  base_accel: ArrayLike | None = None) -> dict[str, FloatArray]:
    """{'water': tau, 'air': tau}, (N, n) N m | N: the torques the motion (q, qd, qdd), (N, n)
    each, needs, tau = M(q) qdd + h(q, qd), with the terms of `evaluate` (same inputs) from the
    compiled core's inverse dynamics. Raises StateError for inputs the model refuses."""
    model = compiled_model(arm) if isinstance(arm, Arm) else arm
    try:
        tau = model.core.inverse_dynamics(np.asarray(q, dtype=float),
                                          np.asarray(qd, dtype=float),
                                          np.asarray(qdd, dtype=float), current, gravity,
                                          base_twist, base_accel)
    except (ValueError, TypeError) as exc:
        raise StateError(str(exc)) from None
    return {medium: tau[:, m] for m, medium in enumerate(MEDIA)}


class _Trials:
    """Torques of chosen samples run k times slower, both media from one evaluation."""

    def __init__(self, model: CompiledModel, samples: Samples, limits: FloatArray,
                 inputs: VehicleInputs) -> None:
        self.model, self.limits, self.inputs = model, limits, inputs
        self.q, self.qd, self.qdd = samples.q, samples.qd, samples.qdd

    def torques(self, k: float, index: IndexArray) -> dict[str, FloatArray]:
        """{medium: (len(index), n) tau} at slow-down k for the samples `index`."""
        return joint_torques(self.model, self.q[index], self.qd[index] / k,
                             self.qdd[index] / (k * k), **self.inputs)

    def over(self, k: float, index: IndexArray, medium: str) -> IndexArray:
        """The entries of `index` over a limit in `medium` at slow-down k."""
        if len(index) == 0:
            return index
        ratio = np.abs(self.torques(k, index)[medium]) / self.limits
        over: IndexArray = index[ratio.max(axis=1) > 1.0]
        return over


def _estimate(tau: FloatArray, tau_static: FloatArray, limits: FloatArray) -> float:
    """The slow-down if the torque were tau_static + (tau - tau_static) / k^2 (the inertial and
    drag parts homogeneous of degree 2): per sample and joint the root of
    |a / k^2 + b| = tau_max, the largest over them (0 when nothing moves)."""
    a = tau - tau_static
    room = np.where(a > 0.0, limits - tau_static, limits + tau_static)
    with np.errstate(divide='ignore', invalid='ignore'):
        k2 = np.where(np.abs(a) > 0.0, np.abs(a) / np.maximum(room, 1e-300), 0.0)
    return float(math.sqrt(np.max(k2))) if k2.size else 0.0


def _slowdown(trials: _Trials, medium: str, over_at_one: IndexArray, guess: float,
              k_min: float) -> float:
    """The smallest k in [k_min, K_MAX] at which no sample is over a limit, given the samples
    over it at k = 1 and a first estimate (the caller has checked that none is over at K_MAX)."""
    every = np.arange(len(trials.q))
    # lo: a k with samples over a limit (`low`: those); hi: a k with every sample within.
    lo: float | None
    low: IndexArray | None
    lo, low, hi = (1.0, over_at_one, K_MAX) if len(over_at_one) else (None, None, 1.0)

    def probe(k: float) -> None:
        nonlocal lo, low, hi
        failing = trials.over(k, every, medium)
        if len(failing):
            lo, low = k, failing
        else:
            hi = k

    guess = min(max(guess, k_min), K_MAX)
    up = guess * BRACKET_STEP
    if (lo is None or up > lo) and up < hi:
        probe(up)
    down = guess / BRACKET_STEP
    while lo is None:
        down = min(down, hi / BRACKET_STEP)
        if down <= k_min:
            probe(k_min)
            if lo is None:
                return k_min
            break
        probe(down)
        down /= 4.0
    verified = hi                     # every sample within the limits there
    assert low is not None            # set with lo, which the bracket has found
    for _ in range(64):
        while hi / lo - 1.0 > RELATIVE_WIDTH:
            middle = math.sqrt(lo * hi)
            failing = trials.over(middle, low, medium)
            if len(failing):
                lo, low = middle, failing
            else:
                hi = middle
        if hi == verified:
            return hi
        failing = trials.over(hi, every, medium)
        if not len(failing):
            return hi
        lo, low, hi = hi, failing, verified     # another sample is over there: search above
    return verified


def _violation(joint_names: tuple[str, ...], time: FloatArray, joint_ratio: FloatArray,
               index: int) -> Violation:
    j = int(np.argmax(joint_ratio[index]))
    return Violation(float(time[index]), joint_names[j], float(joint_ratio[index, j]),
                     int(index))


def _lowest(values: FloatArray, time: FloatArray) -> Lowest:
    finite = np.where(np.isfinite(values), values, np.inf)
    k = int(np.argmin(finite))
    return Lowest(float(values[k]), float(time[k]), k)


def check_plan(arm: Arm | CompiledModel, plan: Plan, current: ArrayLike | None = None,
               gravity: ArrayLike | None = None, base_twist: ArrayLike | None = None,
               base_accel: ArrayLike | None = None, dt: float = 0.01,
               start: tuple[ArrayLike, ArrayLike | None] | None = None) -> PlanCheck:
    """Check `plan` (a `Plan` in the arm's joint order) against the arm's torque limits.

    current (3,) m/s, gravity (3,) m/s^2, base_twist, base_accel (6,): as `evaluate` (base
    frame; None: the arm file's current and gravity, a still base), held over the plan. dt:
    the sampling step (s); every waypoint's time is sampled too. start: (q, qd or None) of the
    arm when the plan arrives (see `spline.sample_plan`; None: the first point held). Raises
    PlanError for a plan or dt that cannot be sampled, StateError for inputs the model refuses.
    """
    model = compiled_model(arm) if isinstance(arm, Arm) else arm
    samples = sample_plan(plan, sample_times(plan, dt), start)
    inputs = VehicleInputs(current=current, gravity=gravity, base_twist=base_twist,
                           base_accel=base_accel)
    limits = model.effort_limit
    trials = _Trials(model, samples, limits, inputs)
    record = evaluate(model, samples.q, samples.qd, threads=1, **inputs)
    every = np.arange(len(samples.time))
    speed = float(np.max(np.abs(samples.qd))) if samples.qd.size else 0.0
    accel = float(np.max(np.abs(samples.qdd))) if samples.qdd.size else 0.0
    k_min = max(K_MIN, speed / SPEED_BOUND, math.sqrt(accel / ACCEL_BOUND)) * (1.0 + 1e-9)
    planned = trials.torques(1.0, every)
    static = trials.torques(K_MAX, every)        # the plan run 1000 times slower
    media: dict[str, MediumCheck] = {}
    for medium in MEDIA:
        part = record.media[medium]
        tau = planned[medium]
        joint_ratio = np.abs(tau) / limits
        ratio = joint_ratio.max(axis=1)
        over = np.flatnonzero(ratio > 1.0)
        worst = _violation(model.joint_names, samples.time, joint_ratio, int(np.argmax(ratio)))
        first = (_violation(model.joint_names, samples.time, joint_ratio, int(over[0]))
                 if len(over) else None)
        if np.any(np.abs(static[medium]) > limits):
            slowdown = None
        else:
            guess = _estimate(tau, static[medium], limits)
            slowdown = _slowdown(trials, medium, over, guess, k_min)
        # (N,) arrays: the record is a batch (asarray returns them as they are)
        guaranteed = np.asarray(part.capability.guaranteed_acceleration, dtype=float)
        measure = np.asarray(part.ellipsoid('scaled').measure, dtype=float)
        for array in (tau, joint_ratio, ratio):
            array.setflags(write=False)
        media[medium] = MediumCheck(
            tau, joint_ratio, ratio, not len(over), first, worst, slowdown, guaranteed, measure,
            _lowest(guaranteed, samples.time), _lowest(measure, samples.time))
    return PlanCheck(model.joint_names, samples, record.ee_position, media)


# ------------------------------------------------------------------ the result in words
def _percent(ratio: float) -> str:
    return f'{100.0 * ratio:.0f} %'


def _speed(slowdown: float | None) -> str:
    """'run it 1.42x slower' / 'it could run 1.20x faster' / 'infeasible at any speed'."""
    if slowdown is None:
        return 'infeasible at any speed (the torques at rest already exceed a limit)'
    if slowdown > 1.0:
        return f'run it {slowdown:.3g}x slower'
    return f'it could run {1.0 / slowdown:.3g}x faster'


def _where(violation: Violation, verb: str = 'needs') -> str:
    return (f'joint {violation.joint} at t = {violation.time:.3f} s {verb} '
            f'{_percent(violation.ratio)} of its limit')


def verdict(check: PlanCheck) -> str:
    """The result in one sentence, e.g. 'feasible in air, not in water: joint j2 at t = 1.230 s
    needs 131 % of its limit; run it 1.42x slower'."""
    water, air = check.media['water'], check.media['air']
    # first_violation is None exactly where the plan is feasible
    if water.first_violation is None:
        if air.first_violation is None:
            return (f'feasible in water and in air: at most {_where(water.worst)} in water; '
                    f'{_speed(water.slowdown)}')
        return (f'feasible in water, not in air: {_where(air.first_violation)} in air; '
                f'in water {_speed(water.slowdown)}')
    head = 'feasible in air, not in water' if air.feasible else 'feasible neither in water ' \
        'nor in air'
    return f'{head}: {_where(water.first_violation)}; {_speed(water.slowdown)}'

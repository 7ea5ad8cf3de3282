"""The one evaluation core: (q, qd[, current]) for one sample or a batch -> `Evaluation`.

Every front end (CLI, node, bag replay, paper figures) calls `evaluate`. A single sample is a
batch of one with the batch axis removed again at the end, so batch and single results agree to
round-off by construction.
"""
from dataclasses import dataclass
from typing import Dict, Tuple

import numpy as np

from .arm import Arm, ArmModel
from .hydrodynamics import drag_torques, paper_drag_torques
from .kinematics import chain_kinematics, end_effector
from .manipulability import Ellipsoid, ellipsoids, task_jacobian_pinv
from .rigid_dynamics import coriolis_torques, gravity_buoyancy, mass_matrices

MEDIA = ('water', 'air')
ELLIPSOIDS = ('inertia_only', 'scaled', 'shifted')
DRAG_MODELS = ('exact', 'paper')
CHUNK = 1024


@dataclass(frozen=True)
class MediumEvaluation:
    """Equation-of-motion terms and ellipsoids in one medium. M (..., n, n); C = C(q, qd) qd,
    D, G, bias = C + D + G (..., n), in N m or N; ellipsoids in task coordinates (m/s^2)."""
    M: np.ndarray
    C: np.ndarray
    D: np.ndarray
    G: np.ndarray
    bias: np.ndarray
    inertia_only: Ellipsoid
    scaled: Ellipsoid
    shifted: Ellipsoid

    def ellipsoid(self, kind):
        return getattr(self, kind)


@dataclass(frozen=True)
class Evaluation:
    """Everything the model says about a state, water and air side by side.

    q, qd (..., n) joint positions (rad | m) and velocities; current (..., 3) water velocity (m/s,
    base frame); ee_position (..., 3) tool point (m, base frame); J (..., m, n) task rows of the
    tool's translational Jacobian; Jdot_qd (..., m) its velocity-product acceleration (m/s^2);
    kinematic_measure (...) sqrt(det(J J^T)); media: 'water' and 'air' -> MediumEvaluation.
    """
    joint_names: Tuple[str, ...]
    task_space: Tuple[str, ...]
    q: np.ndarray
    qd: np.ndarray
    current: np.ndarray
    ee_position: np.ndarray
    J: np.ndarray
    Jdot_qd: np.ndarray
    kinematic_measure: np.ndarray
    media: Dict[str, MediumEvaluation]

    @property
    def n_samples(self):
        """Number of samples of a batch Evaluation (None for a single sample)."""
        return None if self.q.ndim == 1 else self.q.shape[0]

    def sample(self, index):
        """The single-sample Evaluation at `index` of a batch (or a sub-batch for a slice)."""
        return _combine([self], lambda arrays: arrays[0][index])


def _combine(records, func):
    """One record (Evaluation, MediumEvaluation, Ellipsoid) of the type of `records[0]` whose
    every array, recursively, is func(the list of the corresponding arrays of `records`);
    other fields are taken from the first record."""
    first = records[0]
    values = {}
    for name, value in vars(first).items():
        parts = [vars(r)[name] for r in records]
        if isinstance(value, np.ndarray):
            value = func(parts)
        elif isinstance(value, dict):
            value = {k: _combine([p[k] for p in parts], func) for k in value}
        elif isinstance(value, (Ellipsoid, MediumEvaluation)):
            value = _combine(parts, func)
        values[name] = value
    return _record(type(first), values)


def _record(cls, values):
    """An instance of frozen dataclass `cls` with these field values, without re-running
    __init__ (the values come from an instance of the same class)."""
    record = object.__new__(cls)
    record.__dict__.update(values)
    return record


def _as_batch(name, value, width):
    array = np.asarray(value, dtype=float)
    if array.ndim == 1:
        array = array[None, :]
    if array.ndim != 2 or array.shape[1] != width:
        raise ValueError(f'{name} must have shape ({width},) or (N, {width}), got {array.shape}')
    return array


def _inputs(model, q, qd, current):
    """q, qd, current as (N, n), (N, n), (N, 3) float arrays, validated."""
    arrays = [_as_batch('q', q, model.n), _as_batch('qd', qd, model.n),
              _as_batch('current', model.current if current is None else current, 3)]
    n_samples = max(len(a) for a in arrays)
    for name, array in zip(('q', 'qd', 'current'), arrays):
        if len(array) not in (1, n_samples):
            raise ValueError(f'{name} has {len(array)} samples, expected 1 or {n_samples}')
        if not np.isfinite(array).all():
            raise ValueError(f'{name} contains NaN or infinite values')
    return [a if len(a) == n_samples else np.broadcast_to(a, (n_samples, a.shape[1]))
            for a in arrays]


def evaluate(arm, q, qd, current=None, drag='exact') -> Evaluation:
    """Evaluate the underwater and in-air model at joint positions `q` and velocities `qd`.

    arm: an `Arm` (its `ArmModel` is cached) or an `ArmModel`. q, qd: (n,) for one sample or
    (N, n) for a batch. current: water velocity in the base frame (m/s), (3,) or (N, 3); None
    uses the arm file's. drag: 'exact' strip integral (default) or 'paper' (eq. 18-20 closed
    form, a labelled comparison only). Returns arrays with the batch axis iff q had one.
    Large batches are evaluated in chunks of CHUNK samples (bounded temporaries).
    """
    model = arm.model if isinstance(arm, Arm) else arm
    if not isinstance(model, ArmModel):
        raise TypeError('arm must be an Arm or an ArmModel')
    if drag not in DRAG_MODELS:
        raise ValueError(f'drag must be one of {DRAG_MODELS}, got {drag!r}')
    single = np.ndim(q) == 1
    q, qd, current = _inputs(model, q, qd, current)
    if single and len(q) > 1:
        raise ValueError(f'q is one sample but qd or current has {len(q)}: give q as (N, n)')
    if len(q) <= CHUNK:
        return _evaluate_batch(model, q, qd, current, drag, 0 if single else slice(None))
    return _combine([_evaluate_batch(model, q[k:k + CHUNK], qd[k:k + CHUNK],
                                     current[k:k + CHUNK], drag, slice(None))
                     for k in range(0, len(q), CHUNK)], np.concatenate)


def _evaluate_batch(model: ArmModel, q, qd, current, drag, samples):
    """The record of states (N, n); `samples` indexes the sample axis of every array (0 for
    one sample: the record then has no sample axis; slice(None) for all)."""
    kin = chain_kinematics(model, q, qd)
    position, jac_full, jdot_full = end_effector(model, kin)
    jac = jac_full[:, model.task_rows]
    jdot_qd = jdot_full[:, model.task_rows]
    kinematic_measure, jac_pinv, rank = task_jacobian_pinv(jac)

    mass = mass_matrices(model, kin)                                   # (N, 2, n, n)
    c_qd = coriolis_torques(model, kin)                                # (N, 2, n)
    g = gravity_buoyancy(model, kin, model.media_density)
    d = np.zeros_like(g)
    if drag == 'exact':
        d[:, 0] = drag_torques(model, kin, current, model.fluid_density)
    else:
        d[:, 0] = paper_drag_torques(model, kin, model.fluid_density)
    bias = c_qd + d + g
    shapes = ellipsoids(jac[:, None], jac_pinv[:, None], jdot_qd[:, None], mass, bias,
                        model.effort_limit, rank[:, None])
    media = {}
    for k, medium in enumerate(MEDIA):
        pick = (samples, k)
        kinds = (Ellipsoid(*(value[pick] for value in vars(e).values())) for e in shapes)
        media[medium] = MediumEvaluation(mass[pick], c_qd[pick], d[pick], g[pick], bias[pick],
                                         *kinds)
    return Evaluation(model.joint_names, model.arm.task_space, np.array(q[samples]),
                      np.array(qd[samples]), np.array(current[samples]), position[samples],
                      jac[samples], jdot_qd[samples], kinematic_measure[samples], media)

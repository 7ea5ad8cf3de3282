"""The one evaluation core: (q, qd[, current]) for one sample or a batch -> `Evaluation`.

Every front end (CLI, node, bag replay, paper figures) calls `evaluate`. A single sample is a
batch of one with the batch axis removed again at the end, so batch and single results agree to
round-off by construction.
"""
from dataclasses import dataclass, fields
from typing import Dict, Tuple

import numpy as np

from .arm import Arm, ArmModel
from .hydrodynamics import drag_torques, paper_drag_torques
from .kinematics import chain_kinematics, end_effector
from .manipulability import Ellipsoid, ellipsoids, task_jacobian_pinv
from .rigid_dynamics import coriolis_parts, gravity_buoyancy, mass_matrix_parts

MEDIA = ('water', 'air')
ELLIPSOIDS = ('inertia_only', 'scaled', 'shifted')
DRAG_MODELS = ('exact', 'paper')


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

    def __len__(self):
        if self.q.ndim == 1:
            raise TypeError('a single-sample Evaluation has no length')
        return self.q.shape[0]

    def sample(self, index):
        """The single-sample Evaluation at `index` of a batch (or a sub-batch for a slice)."""
        return _map_arrays(self, lambda a: a[index])


def _map_arrays(record, func):
    values = {}
    for f in fields(record):
        value = getattr(record, f.name)
        if isinstance(value, np.ndarray):
            value = func(value)
        elif isinstance(value, dict):
            value = {k: _map_arrays(v, func) for k, v in value.items()}
        elif isinstance(value, (Ellipsoid, MediumEvaluation)):
            value = _map_arrays(value, func)
        values[f.name] = value
    return type(record)(**values)


def _as_batch(name, value, width, n_samples=None):
    array = np.asarray(value, dtype=float)
    if array.ndim == 1:
        array = array[None, :]
    if array.ndim != 2 or array.shape[1] != width:
        raise ValueError(f'{name} must have shape ({width},) or (N, {width}), got {array.shape}')
    if n_samples is not None and array.shape[0] not in (1, n_samples):
        raise ValueError(f'{name} has {array.shape[0]} samples, q has {n_samples}')
    if not np.all(np.isfinite(array)):
        raise ValueError(f'{name} contains NaN or infinite values')
    return array


def evaluate(arm, q, qd, current=None, drag='exact') -> Evaluation:
    """Evaluate the underwater and in-air model at joint positions `q` and velocities `qd`.

    arm: an `Arm` (its `ArmModel` is cached) or an `ArmModel`. q, qd: (n,) for one sample or
    (N, n) for a batch. current: water velocity in the base frame (m/s), (3,) or (N, 3); None
    uses the arm file's. drag: 'exact' strip integral (default) or 'paper' (eq. 18-20 closed
    form, a labelled comparison only). Returns arrays with the batch axis iff q had one.
    """
    model = arm.model if isinstance(arm, Arm) else arm
    if not isinstance(model, ArmModel):
        raise TypeError('arm must be an Arm or an ArmModel')
    if drag not in DRAG_MODELS:
        raise ValueError(f'drag must be one of {DRAG_MODELS}, got {drag!r}')
    single = np.ndim(q) == 1
    q = _as_batch('q', q, model.n)
    qd = _as_batch('qd', qd, model.n, q.shape[0])
    current = _as_batch('current', model.current if current is None else current, 3, q.shape[0])
    n_samples = max(q.shape[0], qd.shape[0])
    q, qd, current = (np.broadcast_to(a, (n_samples, a.shape[1])) for a in (q, qd, current))
    result = _evaluate_batch(model, q, qd, current, drag)
    return result.sample(0) if single else result


def _evaluate_batch(model: ArmModel, q, qd, current, drag):
    kin = chain_kinematics(model, q, qd)
    position, jac_full, jdot_full = end_effector(model, kin)
    jac = jac_full[:, model.task_rows]
    jdot_qd = jdot_full[:, model.task_rows]
    kinematic_measure, jac_pinv = task_jacobian_pinv(jac)

    mass_parts = mass_matrix_parts(model, kin)
    coriolis = coriolis_parts(model, kin)
    rho = model.fluid_density
    if drag == 'exact':
        drag_water = drag_torques(model, kin, current, rho)
    else:
        drag_water = paper_drag_torques(model, kin, rho)
    mass = np.stack([mass_parts[:, 0] + mass_parts[:, 1], mass_parts[:, 0]], 1)
    c_qd = np.stack([coriolis[:, 0] + coriolis[:, 1], coriolis[:, 0]], 1)
    d = np.stack([drag_water, np.zeros_like(drag_water)], 1)
    g = np.stack([gravity_buoyancy(model, kin, rho), gravity_buoyancy(model, kin, 0.0)], 1)
    bias = c_qd + d + g
    shapes = ellipsoids(jac[:, None], jac_pinv[:, None], jdot_qd[:, None], mass, bias,
                        model.effort_limit)
    media = {}
    for k, medium in enumerate(MEDIA):
        kinds = [_map_arrays(e, lambda a, k=k: a[:, k]) for e in shapes]
        media[medium] = MediumEvaluation(mass[:, k], c_qd[:, k], d[:, k], g[:, k], bias[:, k],
                                         *kinds)
    return Evaluation(model.joint_names, model.arm.task_space, np.array(q), np.array(qd),
                      np.array(current), position, jac, jdot_qd, kinematic_measure, media)

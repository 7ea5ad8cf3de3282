"""Dynamic manipulability ellipsoids (MODEL.md section 4) for stacks of states.

Task rows m, joints n, torque limits |tau_i| <= tau_max_i. Every function takes arrays with any
leading axes (samples, media); ellipsoids are in task coordinates of the base frame, semi-axes in
m/s^2: the accelerations the tool point can reach within the torque limits.
"""
from dataclasses import dataclass

import numpy as np

from .spatial import stack
from .symmetric_eigen import principal_axes

# Eigenvalues of J J^T below this fraction of the largest count as zero in the pseudo-inverse
# (singular values below ~3e-7 of the largest: beyond what eigh of J J^T resolves).
PINV_RCOND = 1e-13
# Stacks of mass matrices with at least this many entries are solved by Cholesky substitution.
SPD_SUBSTITUTION_MIN = 36 * 256


@dataclass(frozen=True)
class Ellipsoid:
    """measure (...), semi_axes (..., m) in descending order, axes (..., m, m) with axes[k] the
    unit direction of semi-axis k, center (..., m), saturated (...) bool, torque_margin (..., n):
    the torque left for acceleration per joint (tau_max, or tau_max - |h_s| when scaled)."""
    measure: np.ndarray
    semi_axes: np.ndarray
    axes: np.ndarray
    center: np.ndarray
    saturated: np.ndarray
    torque_margin: np.ndarray


def task_jacobian_pinv(jac):
    """Kinematic measure sqrt(det(J J^T)), pseudo-inverse J^+ (..., n, m) and numerical rank
    (...) of J (..., m, n), from the eigen-decomposition of J J^T. Directions whose eigenvalue is below
    PINV_RCOND of the largest are dropped (J^+ stays finite at singularities); where any is,
    J counts as singular and the measure is exactly 0."""
    gram = jac @ np.swapaxes(jac, -1, -2)
    values, rows = principal_axes(gram)
    keep = values > PINV_RCOND * values[..., :1]
    inverse = np.where(keep, 1.0 / np.where(keep, values, 1.0), 0.0)
    pinv = np.swapaxes(jac, -1, -2) @ (np.swapaxes(rows, -1, -2) * inverse[..., None, :]) @ rows
    rank = keep.sum(axis=-1)
    measure = np.where(rank == jac.shape[-2], np.sqrt(np.prod(values, axis=-1)), 0.0)
    return measure, pinv, rank


def solve_spd(matrix, rhs):
    """matrix^-1 rhs for stacks of symmetric positive-definite matrices (..., n, n) and
    right-hand sides (..., n, k), broadcast. Large stacks: one Cholesky factorization per matrix
    (LAPACK) and forward/back substitution vectorized over the stack, several times cheaper than
    numpy's per-matrix LU solve; small stacks: numpy.linalg.solve (fewer numpy calls)."""
    if matrix.size < SPD_SUBSTITUTION_MIN:
        return np.linalg.solve(matrix, rhs)
    lower = np.linalg.cholesky(matrix)
    n = matrix.shape[-1]
    rhs = np.broadcast_to(rhs, np.broadcast_shapes(matrix.shape[:-2], rhs.shape[:-2])
                          + rhs.shape[-2:])
    forward = []
    for i in range(n):                                   # L y = rhs
        acc = rhs[..., i, :].copy()
        for k in range(i):
            acc -= lower[..., i, k, None] * forward[k]
        forward.append(acc / lower[..., i, i, None])
    solution = [None] * n
    for i in reversed(range(n)):                         # L^T x = y
        acc = forward[i]
        for k in range(i + 1, n):
            acc = acc - lower[..., k, i, None] * solution[k]
        solution[i] = acc / lower[..., i, i, None]
    return stack(solution, -2)


def _matvec(matrix, vector):
    return (matrix @ vector[..., None])[..., 0]


def ellipsoids(jac, jac_pinv, jdot_qd, mass, bias, tau_max, rank):
    """Inertia-only, scaled and shifted ellipsoids.

    jac (..., m, n), jac_pinv (..., n, m), jdot_qd (..., m): task Jacobian, its pseudo-inverse and
    velocity-product acceleration; mass (..., n, n), bias (..., n) = C qd + D + G; tau_max (n,);
    rank (...) of J from task_jacobian_pinv. Leading axes broadcast (e.g. jac (N,1,m,n) with mass
    (N,2,n,n) for two media). Measures are sqrt(det(A A^T)), semi-axes and axes come from the
    eigen-decomposition of A A^T; at a singular J the measures are 0 and the semi-axes of the
    lost directions 0 (axes stay orthonormal).
    """
    jac_minv = np.swapaxes(solve_spd(mass, np.swapaxes(jac, -1, -2)), -1, -2)       # J M^-1
    pinv_jdot = _matvec(jac_pinv, jdot_qd)                               # J^+ Jdot qd
    bias_scaled = bias - _matvec(mass, pinv_jdot)
    margin = tau_max - np.abs(bias_scaled)
    saturated = (margin <= 0.0).any(axis=-1)
    scales = np.empty(margin.shape[:-1] + (2,) + margin.shape[-1:])
    scales[..., 0, :] = tau_max
    np.maximum(margin, 0.0, out=scales[..., 1, :])
    weighted = jac_minv[..., None, :, :] * scales[..., :, None, :]          # (..., 2, m, n)
    values, axes = principal_axes(weighted @ np.swapaxes(weighted, -1, -2))
    kept = np.arange(values.shape[-1]) < rank[..., None, None]        # directions J reaches
    semi_axes = np.where(kept, np.sqrt(values), 0.0)
    measure = np.prod(semi_axes, axis=-1)
    shifted_center = jdot_qd - _matvec(jac_minv, bias)
    scaled_center = np.empty_like(shifted_center)
    scaled_center[...] = jdot_qd - _matvec(jac, pinv_jdot)                # (I - J J^+) Jdot qd
    full = scales[..., 0, :]
    never = np.zeros(saturated.shape, dtype=bool)
    inertia_only = Ellipsoid(measure[..., 0], semi_axes[..., 0, :], axes[..., 0, :, :],
                             np.zeros_like(shifted_center), never, full)
    scaled = Ellipsoid(np.where(saturated, 0.0, measure[..., 1]),
                       np.where(saturated[..., None], 0.0, semi_axes[..., 1, :]),
                       axes[..., 1, :, :], scaled_center, saturated, margin)
    shifted = Ellipsoid(measure[..., 0], semi_axes[..., 0, :], axes[..., 0, :, :], shifted_center,
                        never, full)
    return inertia_only, scaled, shifted

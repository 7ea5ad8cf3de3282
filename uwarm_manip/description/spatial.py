"""Small rigid-body algebra used by the model: skew matrices, rotations, 6x6 inertias.

Conventions (MODEL.md): a twist is ``nu = [v_origin; omega]`` (linear part first) at a frame's
origin, in that frame's coordinates; a 6x6 inertia about a frame's origin adds ``1/2 nu^T I nu``
to the kinetic energy. Lengths in metres, angles in radians, masses in kg. All functions accept
leading batch dimensions where noted and are pure numpy.
"""
from collections.abc import Sequence
from typing import TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray

# A float64 array: a vector, matrix or batch of them (the shapes are in each docstring).
FloatArray: TypeAlias = NDArray[np.float64]


def stack(arrays: Sequence[FloatArray], axis: int = 0) -> FloatArray:
    """np.stack for arrays of one shape, without np.stack's per-call Python overhead (it matters
    on the single-sample hot path)."""
    axis = axis if axis >= 0 else arrays[0].ndim + 1 + axis
    index = (slice(None),) * axis + (None,)
    return np.concatenate([a[index] for a in arrays], axis=axis)


_LEVI_CIVITA = np.zeros((3, 3, 3))
_LEVI_CIVITA[0, 1, 2] = _LEVI_CIVITA[1, 2, 0] = _LEVI_CIVITA[2, 0, 1] = 1.0
_LEVI_CIVITA[0, 2, 1] = _LEVI_CIVITA[2, 1, 0] = _LEVI_CIVITA[1, 0, 2] = -1.0
_SMALL = 64          # below this many elements one einsum call beats the component formula


def cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Cross product over the last axis (length 3) with broadcasting; a faster np.cross."""
    if a.size < _SMALL and b.size < _SMALL:
        product: FloatArray = np.einsum('ijk,...j,...k->...i', _LEVI_CIVITA, a, b)
        return product
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    x = a1 * b2 - a2 * b1
    out = np.empty(x.shape + (3,))
    out[..., 0] = x
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


def skew(v: ArrayLike) -> FloatArray:
    """Skew-symmetric matrix [v]x with [v]x @ w == cross(v, w); v has shape (..., 3)."""
    v = np.asarray(v)
    out = np.zeros(v.shape[:-1] + (3, 3), dtype=v.dtype)
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def rot_x(angle: float) -> FloatArray:
    """Rotation matrix about x by `angle` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_z(angle: float) -> FloatArray:
    """Rotation matrix about z by `angle` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_matrix(roll: float, pitch: float, yaw: float) -> FloatArray:
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) @ Ry(pitch) @ Rx(roll)."""
    cp, sp = np.cos(pitch), np.sin(pitch)
    r_y: FloatArray = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    return rot_z(yaw) @ r_y @ rot_x(roll)


def homogeneous(rotation: ArrayLike, translation: ArrayLike) -> FloatArray:
    """4x4 homogeneous transform from a 3x3 rotation and a 3-vector translation."""
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = translation
    return out


def rigid_body_inertia(mass: float, com: ArrayLike, inertia_com: ArrayLike) -> FloatArray:
    """6x6 spatial inertia about the frame origin of a body with `mass` (kg), centre of mass `com`
    (m, frame coordinates) and 3x3 `inertia_com` (kg m^2, about the COM, frame axes)."""
    c = skew(np.asarray(com, dtype=float))
    out = np.zeros((6, 6))
    out[:3, :3] = mass * np.eye(3)
    out[:3, 3:] = -mass * c
    out[3:, :3] = mass * c
    out[3:, 3:] = np.asarray(inertia_com, dtype=float) - mass * c @ c
    return out


def twist_map(rotation: ArrayLike, translation: ArrayLike) -> FloatArray:
    """6x6 map T with nu_child = T @ nu_parent for a child frame placed at (`rotation`,
    `translation`) in the parent frame and rigidly attached to it."""
    r_t = np.asarray(rotation, dtype=float).T
    out = np.zeros((6, 6))
    out[:3, :3] = r_t
    out[:3, 3:] = -r_t @ skew(np.asarray(translation, dtype=float))
    out[3:, 3:] = r_t
    return out


def inertia_to_parent(inertia_child: FloatArray, rotation: ArrayLike,
                      translation: ArrayLike) -> FloatArray:
    """Re-express a 6x6 inertia about a child frame's origin as one about the parent frame's
    origin, the child being placed at (`rotation`, `translation`) in the parent."""
    t = twist_map(rotation, translation)
    return t.T @ inertia_child @ t

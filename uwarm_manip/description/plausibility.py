"""Plausibility warnings at load: numbers a description may hold that no real arm has. Never
errors (the model can be evaluated), one `warn` line each (see load_warnings):

- an inertia tensor whose principal moments violate the triangle inequality (I1 <= I2 + I3
  holds for every rigid body: I1 + I2 - I3 = 2 * sum m z^2 >= 0);
- a placeholder mass (<= 1 g: simulators' "0.001", URDF generators' "0");
- a centre of mass far outside the link's collision shapes (farther from all of them than
  half the shapes' largest size, and 2 cm at least): a COM in the wrong frame.
A URDF whose <inertial> mass holds the added mass too (the published Alpha 5) is not warned
about: the hydrodynamics entry's `mass` that puts the actual mass back says the file's author
knew, and nothing is counted twice; a warning there would be noise on every clean run.
Used by the URDF route (per URDF link folded into the arm, named by element path) and the D-H
route (per joint's link, named by key path).
"""
from collections.abc import Iterable, Sequence
from typing import TypeAlias

import numpy as np
from numpy.typing import ArrayLike

from .arm import Arm
from .load_warnings import Warn
from .spatial import FloatArray
from .urdf_reader import GeometryKind

# A collision shape as the checks take it: (kind, 4x4 pose in the link frame, sizes in m; see
# `distance_outside`).
Shape: TypeAlias = tuple[GeometryKind, FloatArray, Sequence[float]]

PLACEHOLDER_MASS = 1e-3          # kg
COM_MARGIN = 0.02                # m, least distance called "far"
TRIANGLE_TOLERANCE = 1e-9        # relative to the largest principal moment


def inertia_problems(mass: float, inertia: FloatArray) -> list[str]:
    """Problems of a rigid body (mass kg, inertia kg m^2 about the COM), as text."""
    out = []
    if mass <= PLACEHOLDER_MASS:
        out.append(f'mass {mass:g} kg looks like a placeholder (<= {PLACEHOLDER_MASS * 1e3:g} g)')
    moments = np.sort(np.linalg.eigvalsh(0.5 * (inertia + inertia.T)))
    if moments[2] > moments[0] + moments[1] + TRIANGLE_TOLERANCE * max(moments[2], 1e-300):
        out.append(f'inertia violates the triangle inequality (principal moments '
                   f'{", ".join(f"{m:.4g}" for m in moments)} kg m^2: '
                   f'{moments[2]:.4g} > {moments[0]:.4g} + {moments[1]:.4g}); no rigid body '
                   f'has it')
    return out


def distance_outside(point: ArrayLike, shape: Shape) -> float:
    """Distance (m) of `point` (link frame) outside a collision shape: ('box', pose, size),
    ('cylinder', pose, (radius, length)) along the pose's z, ('sphere', pose, (radius,));
    0 inside."""
    kind, pose, size = shape
    local = pose[:3, :3].T @ (np.asarray(point) - pose[:3, 3])
    if kind == 'box':
        return float(np.linalg.norm(np.maximum(np.abs(local) - np.asarray(size) / 2, 0.0)))
    if kind == 'sphere':
        return max(float(np.linalg.norm(local)) - size[0], 0.0)
    radial = max(float(np.hypot(local[0], local[1])) - size[0], 0.0)
    return float(np.hypot(radial, max(abs(local[2]) - size[1] / 2, 0.0)))


def com_problem(com: FloatArray, shapes: Sequence[Shape]) -> str | None:
    """The problem of a COM (m, link frame) far outside all `shapes` (see distance_outside),
    or None; None too when there is no shape to judge by."""
    if not shapes:
        return None
    distance = min(distance_outside(com, shape) for shape in shapes)
    largest = max(max(size) if kind != 'cylinder' else max(2 * size[0], size[1])
                  for kind, _, size in shapes)
    if distance > max(COM_MARGIN, 0.5 * largest):
        return (f'centre of mass {_vec(com)} m is {distance:.3g} m outside the link\'s '
                f'collision shapes (largest {largest:.3g} m): a COM in another frame?')
    return None


def _vec(values: Iterable[float]) -> str:
    return '[' + ', '.join(f'{v:.4g}' for v in values) + ']'


def check_dh_arm(arm: Arm, warn: Warn) -> None:
    """Warn about the links of a D-H `arm` (arm_file route): inertia and mass, and a COM far
    outside the link's drag cylinders."""
    for i, joint in enumerate(arm.joints):
        link = joint.link
        where = f'{arm.source}: joints[{i}].link'
        problems = inertia_problems(link.mass, link.inertia)
        shapes: list[Shape] = [
            ('cylinder', _cylinder_pose(c.start, c.end),
             (c.radius, float(np.linalg.norm(c.end - c.start)))) for c in link.cylinders]
        problem = com_problem(link.com, shapes)
        for text in problems + ([problem] if problem else []):
            warn(f'{where}: {text}')


def _cylinder_pose(start: FloatArray, end: FloatArray) -> FloatArray:
    """A 4x4 pose whose z runs from `start` to `end`, centred between them."""
    axis = (end - start) / np.linalg.norm(end - start)
    helper = np.eye(3)[int(np.argmin(np.abs(axis)))]
    x = np.cross(helper, axis)
    x /= np.linalg.norm(x)
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([x, np.cross(axis, x), axis])
    pose[:3, 3] = 0.5 * (start + end)
    return pose


__all__ = ['inertia_problems', 'com_problem', 'distance_outside', 'check_dh_arm']

"""Strip-theory added mass of cylinder links, computed once when an arm file is loaded.

Slender-body strip theory (docs/model.md, "Added mass"): per unit length of a cylinder of
radius r, Ca rho pi r^2 acting on the velocity normal to its axis and none along it, integrated
exactly along the cylinder into a 6x6 matrix about the link origin ([v; w] twist order, link
frame). The evaluation itself (drag included) runs in the compiled core.
"""
from collections.abc import Iterable

import numpy as np

from .arm import Cylinder
from .spatial import FloatArray, skew


def strip_added_mass(cylinders: Iterable[Cylinder], density: float, ca: float = 1.0) -> FloatArray:
    """6x6 added-mass matrix about the link origin (link frame) from slender-body strip theory:
    per unit length Ca rho pi r^2 on the velocity normal to each cylinder axis, none along it.
    The integrand is quadratic along the axis, so two Gauss points integrate it exactly."""
    out = np.zeros((6, 6))
    nodes, weights = np.polynomial.legendre.leggauss(2)
    for cyl in cylinders:
        span = cyl.end - cyl.start
        length = np.linalg.norm(span)
        unit = span / length
        normal = np.eye(3) - np.outer(unit, unit)
        per_length = ca * density * np.pi * cyl.radius ** 2
        for x, wt in zip(0.5 * (nodes + 1.0), 0.5 * weights):
            point_map = np.hstack([np.eye(3), -skew(cyl.start + x * span)])   # nu -> v_point
            out += wt * per_length * length * point_map.T @ normal @ point_map
    return out

"""Ellipsoid -> visualization_msgs/Marker geometry: pose, scale, colours (base frame, metres).

An ellipsoid lives in task coordinates (m/s^2) along the task axes (x, y[, z]) of the base frame.
It is drawn at the tool point, `marker_scale` metres per m/s^2: a SPHERE whose diameters are
2 x semi-axis x marker_scale, rotated so that its local x, y, z axes are the ellipsoid's axis
directions (a proper rotation, det +1). A planar task space gives a flat ellipse in the task
plane (thickness FLAT_THICKNESS_M along the plane's normal).
"""
import numpy as np

from ..description.arm import ANGULAR_AXES, LINEAR_AXES

FLAT_THICKNESS_M = 0.004      # drawn thickness of a planar ellipse, m
MIN_DIAMETER_M = 1e-4         # a degenerate (zero) semi-axis is drawn this thin, m
TEXT_HEIGHT_M = 0.04          # TEXT marker letter height, m
ARROW_SHAFT_M = 0.01          # ARROW shaft and head diameters, m
ARROW_HEAD_M = 0.02
LINE_WIDTH_M = 0.004          # LINE_STRIP width of a planar capability polygon, m

# RGBA per (medium, kind): water in blues, air in oranges; shape alpha low so nested shapes show.
COLOURS = {
    ('water', 'inertia_only'): (0.55, 0.75, 1.00, 0.25),
    ('water', 'scaled'): (0.10, 0.40, 1.00, 0.50),
    ('water', 'shifted'): (0.00, 0.80, 0.80, 0.35),
    ('air', 'inertia_only'): (1.00, 0.80, 0.50, 0.25),
    ('air', 'scaled'): (1.00, 0.50, 0.05, 0.50),
    ('air', 'shifted'): (0.90, 0.25, 0.25, 0.35),
}
# RGBA of the capability zonotope per medium: the exact reachable set, drawn faint.
CAPABILITY_COLOURS = {'water': (0.20, 0.55, 0.95, 0.15), 'air': (0.95, 0.60, 0.20, 0.15)}


def embed(vector, rows):
    """A task-coordinate vector (m,) as a base-frame 3-vector (zeros on non-task axes)."""
    out = np.zeros(3)
    out[rows] = vector
    return out


def ellipsoid_rotation(axes, rows):
    """3x3 proper rotation whose first m columns are the ellipsoid's axis directions (rows of
    `axes`, (m, m), task coordinates) in the base frame; remaining columns are the non-task base
    axes. The last column is negated if needed to make det +1 (an ellipsoid is symmetric about
    each of its axes, so this does not change the drawn shape)."""
    m = len(rows)
    rotation = np.zeros((3, 3))
    rotation[rows, :m] = np.asarray(axes, dtype=float).T
    for k, row in enumerate(i for i in range(3) if i not in rows):
        rotation[row, m + k] = 1.0
    if np.linalg.det(rotation) < 0.0:
        rotation[:, -1] = -rotation[:, -1]
    return rotation


def rotation_to_quaternion(rotation):
    """Unit quaternion (x, y, z, w), w >= 0, of a proper rotation matrix (Shepperd's method:
    branch on the largest diagonal term for accuracy)."""
    r = np.asarray(rotation, dtype=float)
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    if trace > max(r[0, 0], r[1, 1], r[2, 2]):
        s = 2.0 * np.sqrt(1.0 + trace)
        quat = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1], 0.25 * s * s])
    else:
        i = int(np.argmax([r[0, 0], r[1, 1], r[2, 2]]))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
        quat = np.zeros(4)
        quat[i] = 0.25 * s * s
        quat[j] = r[j, i] + r[i, j]
        quat[k] = r[k, i] + r[i, k]
        quat[3] = r[k, j] - r[j, k]
    quat /= np.linalg.norm(quat)
    return quat if quat[3] >= 0.0 else -quat


def ellipsoid_diameters(semi_axes, rows, marker_scale):
    """SPHERE scale (x, y, z) in m: 2 x semi-axis x marker_scale along the task axes (at least
    MIN_DIAMETER_M), FLAT_THICKNESS_M along the non-task axes."""
    diameters = np.full(3, FLAT_THICKNESS_M)
    diameters[:len(rows)] = np.maximum(2.0 * np.asarray(semi_axes) * marker_scale,
                                       MIN_DIAMETER_M)
    return diameters


def _task_parts(task_space, config):
    """The parts a task space is drawn in: [(namespace suffix, indices of its rows in the task
    vector, their base axes 0-2, metres per unit)]: the linear rows ('', marker_scale, m per
    m/s^2) and the angular rows ('/angular', marker_angular_scale, m per rad/s^2), each part
    only if the task has such rows."""
    parts = []
    for suffix, names, scale in (('', LINEAR_AXES, config.marker_scale),
                                 ('/angular', ANGULAR_AXES, config.marker_angular_scale)):
        index = [k for k, axis in enumerate(task_space) if axis in names]
        if index:
            parts.append((suffix, index, [names.index(task_space[k]) for k in index], scale))
    return parts


def measure_unit(task_space):
    """The unit of a measure (the product of the semi-axes: m/s^2 per linear row, rad/s^2 per
    angular row) of a task space, as label text."""
    units = []
    for unit, names in (('m/s^2', LINEAR_AXES), ('rad/s^2', ANGULAR_AXES)):
        count = sum(axis in names for axis in task_space)
        if count:
            units.append(unit if count == 1 else f'({unit})^{count}')
    return ' '.join(units)

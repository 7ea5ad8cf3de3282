"""The one table of the per-state numbers every adapter reports.

Each `Scalar` is one number per evaluated state. Its `key` ('water/scaled/measure') is at once
the CSV column of `replay --csv`, the diagnostics key of the node, the name of its
std_msgs/Float64 topic under the node's private namespace (`~/water/scaled/measure`) when
`topic` is set, and what `check` compares. Values come straight from an `Evaluation`'s buffer
(each scalar is one entry of one of its fields), so all of them are read in one indexing
operation. Kinds: 'number'; 'flag' (0 or 1, e.g. saturation); 'optional' (NaN where undefined:
an empty CSV cell, a JSON null, no Float64 message).
"""
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from .evaluation import ELLIPSOIDS, MEDIA

NUMBER, FLAG, OPTIONAL = 'number', 'flag', 'optional'


@dataclass(frozen=True)
class Scalar:
    """One reported number. field / index: where it sits in an Evaluation (the buffer field and
    the index into its flattened values; -1 = the last); medium: 'water', 'air' or None; group:
    the ellipsoid kind or 'capability' it belongs to (what the node's `ellipsoids` parameter
    selects), or None; topic: published as std_msgs/Float64; rows: 'linear' | 'angular' when
    the number exists only for task spaces with such rows (docs/model.md section 8), else None."""
    key: str
    field: str
    index: int
    unit: str
    description: str
    kind: str = NUMBER
    medium: Optional[str] = None
    group: Optional[str] = None
    topic: bool = True
    rows: Optional[str] = None


def _medium_scalars(medium):
    prefix = f'{medium}/'
    out = [Scalar(f'{prefix}{kind}/measure', f'{prefix}{kind}/measure', 0, '(m/s^2)^m',
                  f'{kind.replace("_", "-")} dynamic manipulability measure in {medium}',
                  medium=medium, group=kind) for kind in ELLIPSOIDS]
    out += [
        Scalar(f'{prefix}scaled/min_acceleration', f'{prefix}scaled/semi_axes', -1, 'm/s^2',
               f'smallest semi-axis of the scaled ellipsoid in {medium}: the acceleration the '
               f'tool can still reach in its weakest direction (0 when saturated)',
               medium=medium, group='scaled'),
        Scalar(f'{prefix}scaled/saturated', f'{prefix}scaled/saturated', 0, '-',
               f'a joint cannot hold the bias torque in {medium}', FLAG, medium, 'scaled',
               topic=False),
        Scalar(f'{prefix}capability/guaranteed_acceleration',
               f'{prefix}capability/guaranteed_acceleration', 0, 'm/s^2',
               f'acceleration the tool point can reach in every direction in {medium} while '
               f'it keeps its orientation (<= 0: it cannot hold zero acceleration; undefined '
               f'without linear task rows)', OPTIONAL, medium, 'capability', rows='linear'),
        Scalar(f'{prefix}capability/guaranteed_angular_acceleration',
               f'{prefix}capability/guaranteed_angular_acceleration', 0, 'rad/s^2',
               f'angular acceleration the tool can reach about every axis in {medium} while '
               f'its point holds still (undefined without angular task rows)', OPTIONAL,
               medium, 'capability', rows='angular'),
        Scalar(f'{prefix}capability/max_deceleration', f'{prefix}capability/max_deceleration',
               0, 'm/s^2', f'largest acceleration against the tool velocity in {medium} '
               f'(undefined while the tool is still)', OPTIONAL, medium, 'capability',
               rows='linear'),
        Scalar(f'{prefix}capability/max_angular_deceleration',
               f'{prefix}capability/max_angular_deceleration', 0, 'rad/s^2',
               f'largest angular acceleration against the tool angular velocity in {medium} '
               f'(undefined while it does not turn)', OPTIONAL, medium, 'capability',
               rows='angular'),
        Scalar(f'{prefix}capability/volume', f'{prefix}capability/volume', 0, '(m/s^2)^m',
               f'volume of the reachable accelerations in {medium}', medium=medium,
               group='capability', topic=False),
        Scalar(f'{prefix}vehicle_bias_fraction', f'{prefix}vehicle_bias_fraction', 0, '-',
               f"largest share of a joint's torque limit that the vehicle's motion takes in "
               f'{medium} (0 on a still base)', medium=medium),
    ]
    return out


SCALARS: Tuple[Scalar, ...] = tuple(
    [Scalar('kinematic/measure', 'kinematic_measure', 0, 'm^m',
            'kinematic manipulability sqrt(det(J J^T))')]
    + [s for medium in MEDIA for s in _medium_scalars(medium)])
KEYS = tuple(s.key for s in SCALARS)
BY_KEY = {s.key: s for s in SCALARS}
GROUPS = ELLIPSOIDS + ('capability',)


def selected(media=MEDIA, groups=GROUPS, topics_only=False, task_space=None):
    """The scalars of the chosen media and groups (kinematic/measure always), in table order;
    with `task_space`, only those it can define (`Scalar.rows`)."""
    kinds = None if task_space is None else {'angular' if axis.startswith('r') else 'linear'
                                             for axis in task_space}
    return tuple(s for s in SCALARS
                 if (s.medium is None or s.medium in media)
                 and (s.group is None or s.group in groups)
                 and (s.topic or not topics_only)
                 and (kinds is None or s.rows is None or s.rows in kinds))


def scalar_values(evaluation, scalars=SCALARS):
    """(len(scalars),) or (N, len(scalars)) float array of the scalars of a single or batch
    Evaluation (flags 0.0/1.0, NaN where an optional one is undefined)."""
    return evaluation.values[..., offsets(evaluation.fields, scalars)]


def scalar_columns(evaluation, scalars=SCALARS):
    """key -> (N,) array of a batch Evaluation (a dict view of `scalar_values`)."""
    values = scalar_values(evaluation, scalars)
    return {s.key: values[..., k] for k, s in enumerate(scalars)}


_OFFSETS: dict[tuple, np.ndarray] = {}


def offsets(fields, scalars=SCALARS):
    """Buffer offsets of `scalars` in a model's field table (which depends only on the numbers
    of joints and task rows: cached by those)."""
    cache_key = (fields['q'][1], fields['Jdot_qd'][1], scalars)
    found = _OFFSETS.get(cache_key)
    if found is None:
        positions = []
        for scalar in scalars:
            offset, shape = fields[scalar.field]
            size = int(np.prod(shape)) if shape else 1
            positions.append(offset + (scalar.index % size))
        found = _OFFSETS[cache_key] = np.array(positions, dtype=np.intp)
    return found

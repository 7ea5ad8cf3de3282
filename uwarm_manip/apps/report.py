"""Adapters from a single-sample `Evaluation` to plain data: a JSON-ready dict (`evaluate
--json`) and a readable text table (`evaluate`). They only translate; every number comes from
`evaluate`. JSON never holds NaN or infinity (an undefined value is null)."""
import math
from typing import Any

import numpy as np

from ..description.arm import ANGULAR_AXES, LINEAR_AXES
from ..model.outputs import CAPABILITY, ELLIPSOIDS, MEDIA, part_fields

# Entries below this fraction of their vector's (or matrix's) largest are printed as 0 in the
# table: round-off of a zero, not a number.
ROUND_OFF = 1e-12
JOINT_TERMS = (('C', 'C(q,qd)qd'), ('D', 'drag D'), ('G', 'gravity G'), ('F', 'friction F'),
               ('bias', 'bias h'))


def _plain(value):
    """numpy -> JSON-ready Python values; NaN / inf -> None."""
    if isinstance(value, np.ndarray):
        return [_plain(v) for v in value.tolist()] if value.ndim else _plain(value.item())
    if isinstance(value, list):
        return [_plain(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value


def _part_dict(record, part):
    """{field: value} of one sample's `record` (an Evaluation or a part of it): the fields of
    `part` in the table of outputs (`model.outputs.part_fields`)."""
    return {f.attribute: _plain(getattr(record, f.attribute)) for f in part_fields(part)}


def ellipsoid_to_dict(ellipsoid):
    """{"measure", "semi_axes", "axes" (unit vectors, one per semi-axis), "center",
    "saturated", "torque_margin"} of one sample's ellipsoid (task coordinates, m/s^2, N m)."""
    return _part_dict(ellipsoid, 'ellipsoid')


def capability_to_dict(capability):
    """{"center", "generators", "guaranteed_acceleration", "volume", "max_deceleration",
    "guaranteed_angular_acceleration", "max_angular_deceleration"} of one sample's capability
    zonotope (m/s^2 on linear rows, rad/s^2 on angular ones; a figure is null where the task
    lacks its rows or the tool is still, docs/model.md section 8)."""
    return _part_dict(capability, CAPABILITY)


def evaluation_to_dict(evaluation):
    """The JSON object of `uwarm-manip evaluate --json` for one sample: every field of the
    table of outputs, per medium under "media" (C is C(q, qd) qd)."""
    if evaluation.q.ndim != 1:
        raise ValueError('evaluation_to_dict takes a single-sample Evaluation')
    media = {}
    for name in MEDIA:
        medium = evaluation.media[name]
        record = _part_dict(medium, 'medium')
        record.update({kind: ellipsoid_to_dict(medium.ellipsoid(kind)) for kind in ELLIPSOIDS})
        record[CAPABILITY] = capability_to_dict(medium.capability)
        media[name] = record
    out: dict[str, Any] = {'joint_names': list(evaluation.joint_names),
                           'task_space': list(evaluation.task_space)}
    out.update(_part_dict(evaluation, 'state'))
    out.update(_part_dict(evaluation, 'kinematics'))
    out['media'] = media
    return out


def _cleaned(values, scale=0.0):
    """`values` (array) with round-off below ROUND_OFF of its largest entry (or of `scale`,
    when larger) set to 0, and no negative zeros."""
    values = np.asarray(values, dtype=float)
    scale = max(np.abs(values).max(initial=0.0), scale)
    return np.where(np.abs(values) < ROUND_OFF * scale, 0.0, values) + 0.0


def _number(value, width=11):
    return f'{value:>{width}.4g}' if math.isfinite(value) else f'{"-":>{width}s}'


def _vector(values, scale=0.0):
    return '[' + ', '.join(f'{v:.4g}' for v in _cleaned(values, scale)) + ']'


def _joint_table(e):
    """One row per joint: q, qd, and per medium C, D, G, F, bias (N m | N)."""
    width = max(5, *(len(name) for name in e.joint_names))
    header = f'{"joint":<{width}s} {"q":>11s} {"qd":>11s}'
    columns = [e.q, e.qd]
    for medium in MEDIA:
        for term, _ in JOINT_TERMS:
            header += f' {medium[0] + ":" + term:>11s}'
            columns.append(getattr(e.media[medium], term))
    columns = [_cleaned(c) for c in columns]
    lines = [header]
    for j, name in enumerate(e.joint_names):
        lines.append(f'{name:<{width}s}' + ''.join(' ' + _number(c[j]) for c in columns))
    legend = ', '.join(f'{term} = {label}' for term, label in JOINT_TERMS)
    lines.append(f'(w: water, a: air; rad, rad/s, N m; {legend})')
    return lines


def _task_rows(e):
    """Per medium (columns) every ellipsoid and the capability (task space: m/s^2 on linear
    rows, rad/s^2 on angular ones); the capability figures the task has rows for."""
    rows = []
    for kind in ELLIPSOIDS:
        for label, attr in (('measure', 'measure'), ('semi-axes', 'semi_axes'),
                            ('centre', 'center')):
            cells = []
            for medium in MEDIA:
                ellipsoid = e.media[medium].ellipsoid(kind)
                value = getattr(ellipsoid, attr)
                # a centre's natural scale is its ellipsoid's size
                text = (_number(float(value), 0).strip() if np.ndim(value) == 0
                        else _vector(value, float(np.max(ellipsoid.semi_axes))))
                if attr == 'measure' and ellipsoid.saturated:
                    text += ' SATURATED'
                cells.append(text)
            rows.append((f'{kind} {label}', cells))
    linear = any(axis in LINEAR_AXES for axis in e.task_space)
    angular = any(axis in ANGULAR_AXES for axis in e.task_space)
    figures: tuple[tuple[str, str, str], ...] = (
               (('guaranteed acceleration', 'guaranteed_acceleration', ''),
                ('max deceleration', 'max_deceleration', 'tool still')) if linear else ())
    figures += ((('guaranteed angular acceleration', 'guaranteed_angular_acceleration', ''),
                 ('max angular deceleration', 'max_angular_deceleration', 'tool not turning'))
                if angular else ())
    for label, attr, still in figures + (('volume', 'volume', ''), ('centre', 'center', '')):
        cells = []
        for medium in MEDIA:
            value = getattr(e.media[medium].capability, attr)
            if value is None:
                cells.append(f'undefined ({still})')
            elif np.ndim(value) == 0:
                cells.append(_number(float(value), 0).strip())
            else:
                cells.append(_vector(value))
        rows.append((f'capability {label}', cells))
    width = max(len(label) for label, _ in rows)
    cell = max(len(text) for _, cells in rows for text in cells)
    lines = [f'{"":{width}s}  {"water":<{cell}s}  air']
    lines += [f'{label:<{width}s}  {cells[0]:<{cell}s}  {cells[1]}' for label, cells in rows]
    return lines


def format_table(evaluation, arm_name=''):
    """A human-readable summary of one sample: the state, the joint-space terms of the equation
    of motion per joint, and every ellipsoid and the capability, water beside air."""
    e = evaluation
    translational = all(axis in LINEAR_AXES for axis in e.task_space)
    task = ''.join(e.task_space) if translational else ', '.join(e.task_space)
    unit = 'm/s^2' if translational else '(m/s^2 | rad/s^2 per row)'
    lines = [f'arm {arm_name}: {len(e.joint_names)} joints, task space {task}',
             f'tool {_vector(e.ee_position)} m   Jdot qd {_vector(e.Jdot_qd)} {unit}   '
             f'kinematic measure {float(e.kinematic_measure):.6g}',
             f'current {_vector(e.current)} m/s   gravity {_vector(e.gravity)} m/s^2   base '
             f'twist {_vector(e.base_twist)}   base acceleration {_vector(e.base_accel)}', '']
    lines += _joint_table(e) + [''] + _task_rows(e)
    return '\n'.join(lines)

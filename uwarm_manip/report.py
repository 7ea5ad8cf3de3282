"""Adapters from an `Evaluation` to plain data: JSON-ready dicts and a readable text table.
They only translate; every number comes from `evaluate`."""
import numpy as np

from .model.evaluation import ELLIPSOIDS, MEDIA


def ellipsoid_to_dict(ellipsoid):
    """{"measure", "semi_axes", "axes" (unit vectors, one per semi-axis), "center",
    "saturated", "torque_margin"} of one sample's ellipsoid (task coordinates, m/s^2, N m)."""
    return {'measure': float(ellipsoid.measure),
            'semi_axes': ellipsoid.semi_axes.tolist(),
            'axes': ellipsoid.axes.tolist(),
            'center': ellipsoid.center.tolist(),
            'saturated': bool(ellipsoid.saturated),
            'torque_margin': ellipsoid.torque_margin.tolist()}


def evaluation_to_dict(evaluation):
    """The JSON object of `uwarm-manip evaluate --json` for one sample (C is C(q, qd) qd)."""
    if evaluation.q.ndim != 1:
        raise ValueError('evaluation_to_dict takes a single-sample Evaluation')
    media = {}
    for name in MEDIA:
        medium = evaluation.media[name]
        media[name] = {'M': medium.M.tolist(), 'C': medium.C.tolist(), 'D': medium.D.tolist(),
                       'G': medium.G.tolist(), 'bias': medium.bias.tolist()}
        media[name].update({kind: ellipsoid_to_dict(medium.ellipsoid(kind))
                            for kind in ELLIPSOIDS})
    return {'joint_names': list(evaluation.joint_names),
            'task_space': list(evaluation.task_space),
            'q': evaluation.q.tolist(), 'qd': evaluation.qd.tolist(),
            'current': evaluation.current.tolist(),
            'ee_position': evaluation.ee_position.tolist(),
            'J': evaluation.J.tolist(), 'Jdot_qd': evaluation.Jdot_qd.tolist(),
            'kinematic_measure': float(evaluation.kinematic_measure),
            'media': media}


def _vector(values, digits=4):
    return '[' + ', '.join(f'{v:.{digits}g}' for v in np.ravel(values)) + ']'


def format_table(evaluation, arm_name=''):
    """A human-readable summary of one sample: state, terms of the equation of motion and every
    ellipsoid, water beside air."""
    e = evaluation
    lines = [f'arm {arm_name}  joints {", ".join(e.joint_names)}',
             f'q  {_vector(e.q)}   qd {_vector(e.qd)}   current {_vector(e.current)} m/s',
             f'end effector {_vector(e.ee_position)} m   task {"".join(e.task_space)}   '
             f'kinematic measure {e.kinematic_measure:.6g}',
             '']
    header = f'{"":24s}{"water":>34s}{"air":>34s}'
    lines.append(header)
    for term, unit in (('C', 'C(q,qd) qd'), ('D', 'drag D'), ('G', 'gravity-buoyancy G'),
                       ('bias', 'bias h')):
        row = [_vector(getattr(e.media[m], term)) for m in MEDIA]
        lines.append(f'{unit:24s}{row[0]:>34s}{row[1]:>34s}')
    for kind in ELLIPSOIDS:
        for label, attr in (('measure', 'measure'), ('semi-axes m/s^2', 'semi_axes'),
                            ('centre m/s^2', 'center')):
            row = []
            for m in MEDIA:
                value = getattr(e.media[m].ellipsoid(kind), attr)
                text = f'{float(value):.6g}' if np.ndim(value) == 0 else _vector(value)
                if attr == 'measure' and e.media[m].ellipsoid(kind).saturated:
                    text += ' SATURATED'
                row.append(text)
            lines.append(f'{kind + " " + label:24s}{row[0]:>34s}{row[1]:>34s}')
    return '\n'.join(lines)

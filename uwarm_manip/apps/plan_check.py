"""`uwarm-manip plan-check`: a planned trajectory checked against the arm's torque limits in
water and in air (issue 22, docs/model.md "A planned trajectory"): the verdict in words, the
JSON record and the figure.
"""
import math

import numpy as np

from ..description.file_reader import read_yaml
from ..inputs.plans import plan_from_data
from ..model.plan import PlanCheck, verdict

MEDIA_WORDS = {'water': 'in water', 'air': 'in air'}


def read_plan_file(path, arm):
    """The Plan of a YAML or JSON file with a JointTrajectory's fields (ArmFileError for an
    unreadable file, PlanError for a bad plan, both naming what is wrong)."""
    return plan_from_data(read_yaml(path), arm)


def _figure(value):
    return None if value is None or not math.isfinite(value) else float(value)


def _violation(v):
    return None if v is None else {'time': v.time, 'joint': v.joint, 'ratio': v.ratio}


def check_to_dict(check: PlanCheck) -> dict:
    """The JSON record: samples (time s, q, qd, qdd), velocity jumps and per medium tau,
    torque_ratio, feasible, first_violation, worst, slowdown, guaranteed_acceleration,
    scaled_measure and their lowest values (NaN as null)."""
    s = check.samples
    names = check.joint_names

    def listed(array):
        return np.where(np.isfinite(array), array, np.nan).tolist()

    media = {}
    for medium, part in check.media.items():
        media[medium] = {
            'tau': part.tau.tolist(), 'torque_ratio': part.torque_ratio.tolist(),
            'feasible': bool(part.feasible), 'first_violation': _violation(part.first_violation),
            'worst': _violation(part.worst), 'slowdown': part.slowdown,
            'guaranteed_acceleration': [_figure(v) for v in part.guaranteed_acceleration],
            'scaled_measure': [_figure(v) for v in part.scaled_measure],
            'lowest_guaranteed_acceleration': {
                'value': _figure(part.lowest_guaranteed_acceleration.value),
                'time': part.lowest_guaranteed_acceleration.time},
            'lowest_scaled_measure': {'value': _figure(part.lowest_scaled_measure.value),
                                      'time': part.lowest_scaled_measure.time},
        }
    return {'joint_names': list(names),
            'samples': {'time': s.time.tolist(), 'q': listed(s.q), 'qd': listed(s.qd),
                        'qdd': listed(s.qdd)},
            'velocity_jumps': [{'time': t, 'joint': names[j], 'jump': jump}
                               for t, j, jump in s.velocity_jumps],
            'media': media, 'verdict': verdict(check)}


def _lowest_text(lowest):
    return f'{lowest.value:.4g} (t = {lowest.time:.3f} s)'


def format_check(check: PlanCheck, label: str) -> str:
    """The verdict and a table of both media."""
    lines = [f'{label}: {verdict(check)}',
             f'  {len(check.time)} samples over {check.time[-1]:.3f} s'
             + (f', {len(check.samples.velocity_jumps)} velocity jumps (linear segments)'
                if check.samples.velocity_jumps else '')]
    rows = [('feasible', lambda p: 'yes' if p.feasible else 'no'),
            ('worst torque ratio', lambda p: f'{p.worst.ratio:.3f} ({p.worst.joint}, '
                                             f't = {p.worst.time:.3f} s)'),
            ('first violation', lambda p: '-' if p.first_violation is None else
             f'{p.first_violation.ratio:.3f} ({p.first_violation.joint}, '
             f't = {p.first_violation.time:.3f} s)'),
            ('slowdown', lambda p: 'none (infeasible at any speed)' if p.slowdown is None
             else f'{p.slowdown:.6g}'),
            ('lowest guaranteed accel. m/s^2',
             lambda p: _lowest_text(p.lowest_guaranteed_acceleration)),
            ('lowest scaled measure', lambda p: _lowest_text(p.lowest_scaled_measure))]
    width = max(len(name) for name, _ in rows)
    lines.append(f'  {"":{width}}  {"water":40s}  air')
    for name, cell in rows:
        lines.append(f'  {name:{width}}  {cell(check.media["water"]):40s}  '
                     f'{cell(check.media["air"])}')
    return '\n'.join(lines)


def plot_check(check: PlanCheck, path: str, title: str) -> None:
    """PNG at `path`: per medium (columns water, air) the torque ratio of every joint over time
    with the limit (1) drawn and the first violation marked, and the guaranteed acceleration
    below."""
    import matplotlib  # deferred: ~0.3 s to import, paid only when a plot is asked for
    matplotlib.use('Agg')
    from matplotlib import pyplot
    figure, axes = pyplot.subplots(2, 2, figsize=(11, 6.5), sharex=True,
                                   gridspec_kw={'height_ratios': [2, 1]})
    time = check.time
    for column, (medium, part) in enumerate(check.media.items()):
        top, bottom = axes[0, column], axes[1, column]
        for j, name in enumerate(check.joint_names):
            top.plot(time, part.joint_ratio[:, j], lw=1.2, label=name)
        top.axhline(1.0, color='k', lw=1.0, ls='--', label='limit')
        first = part.first_violation
        if first is not None:
            top.plot([first.time], [first.ratio], 'rx', ms=10, mew=2,
                     label=f'first violation ({first.joint})')
            bottom.axvline(first.time, color='r', lw=0.8, ls=':')
        slow = 'none' if part.slowdown is None else f'{part.slowdown:.3g}'
        top.set_title(f'{medium}: {"feasible" if part.feasible else "not feasible"}, '
                      f'slowdown {slow}', fontsize=10)
        top.set_ylabel('|tau| / tau_max')
        top.grid(alpha=0.3)
        bottom.plot(time, part.guaranteed_acceleration, color='tab:green', lw=1.2)
        bottom.axhline(0.0, color='k', lw=0.6)
        bottom.set_ylabel('guaranteed accel. (m/s^2)')
        bottom.set_xlabel('time from the plan\'s start (s)')
        bottom.grid(alpha=0.3)
    axes[0, 0].legend(loc='best', fontsize=7)
    figure.suptitle(title, fontsize=11)
    figure.tight_layout()
    figure.savefig(path, format='png', dpi=110, metadata={'Software': None})
    pyplot.close(figure)

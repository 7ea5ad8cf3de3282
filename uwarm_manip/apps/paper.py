"""`uwarm-manip paper --out DIR`: the paper's Section IV (Figs. 3-11) from this library.

Writes into DIR (every file via a temporary name, renamed when complete):
  fig03.png ... fig11.png   one per paper figure (velocity figures at 0.7 and 1.5 rad/s)
  summary.png               the measure curves of all cases side by side
  drag_models.png           exact strip drag vs the paper's closed form (eq. 18-20)
  capability.png            reachable tool accelerations (the capability) vs the ellipse
  paper_sweep.csv           every number the case figures and the summary plot
  drag_models.csv           every number drag_models.png plots, plus the drag torques
Numbers come from `paper_sweep` (one batch evaluate per case and arm variant).
"""
import csv
from pathlib import Path

import numpy as np

from ..files.atomic import AtomicOutputs
from .paper_sweep import (
    CASES,
    FAST_SPEED,
    PAPER_SPEED,
    SERIES,
    check_paper_arm,
    major_axis_angle_deg,
    sweep_all,
    sweep_case,
)

# The plotted sweep grid, m: includes 0.2, 0.4, ..., 1.8 and the drawn positions.
PLOT_TIP_X = np.linspace(0.0, 2.0, 41)
SPEEDS = (PAPER_SPEED, FAST_SPEED)


def _g(value):
    """6 significant digits; -0 written as 0 (its sign is round-off)."""
    return f'{value + 0.0:.6g}'


def _ellipse_columns(prefix):
    return [f'{prefix}_{c}' for c in ('measure', 'semi_major', 'semi_minor', 'major_angle_deg',
                                      'center_x', 'center_y', 'saturated')]


SWEEP_HEADER = (['figure', 'ellipsoid', 'gravity', 'speed_rad_s', 'qd1_rad_s', 'qd2_rad_s',
                 'x_m', 'q1_rad', 'q2_rad', 'tip_vx_m_s', 'tip_vy_m_s']
                + sum((_ellipse_columns(s) for s in SERIES), [])
                + ['drag_shift_x', 'drag_shift_y'])


def sweep_rows(sweep):
    """CSV rows (SWEEP_HEADER) of one CaseSweep: accelerations m/s^2, measures (m/s^2)^2,
    major-axis angles deg in [-90, 90) (`major_axis_angle_deg`)."""
    velocity = sweep.tip_velocity()
    shift = sweep.drag_shift()
    ellipses = [sweep.ellipsoid(s) for s in SERIES]
    angles = [major_axis_angle_deg(e.axes) for e in ellipses]
    rows = []
    for k, x in enumerate(sweep.x):
        row = [sweep.case.figure, sweep.case.kind, int(sweep.case.gravity), _g(sweep.speed),
               _g(sweep.qd[0]), _g(sweep.qd[1]), _g(x), _g(sweep.q[k, 0]), _g(sweep.q[k, 1]),
               _g(velocity[k, 0]), _g(velocity[k, 1])]
        for e, angle in zip(ellipses, angles):
            row += [_g(e.measure[k]), _g(e.semi_axes[k, 0]), _g(e.semi_axes[k, 1]), _g(angle[k]),
                    _g(e.center[k, 0]), _g(e.center[k, 1]), int(e.saturated[k])]
        rows.append(row + [_g(shift[k, 0]), _g(shift[k, 1])])
    return rows


DRAG_HEADER = ['figure', 'speed_rad_s', 'qd1_rad_s', 'qd2_rad_s', 'x_m',
               'D1_exact_Nm', 'D2_exact_Nm', 'D1_paper_Nm', 'D2_paper_Nm',
               'scaled_measure_exact', 'scaled_measure_paper', 'scaled_measure_no_drag',
               'drag_shift_exact', 'drag_shift_paper']


def drag_rows(exact, paper):
    """CSV rows (DRAG_HEADER) comparing drag models for one scaled case (exact, paper sweeps);
    drag_shift_* are |-J M^-1 D| in m/s^2 (the shifted twin figure's drag part)."""
    d_exact, d_paper = exact.arm.media['water'].D, paper.arm.media['water'].D
    shift_exact = np.linalg.norm(exact.drag_shift(), axis=1)
    shift_paper = np.linalg.norm(paper.drag_shift(), axis=1)
    rows = []
    for k, x in enumerate(exact.x):
        rows.append([exact.case.figure, _g(exact.speed), _g(exact.qd[0]), _g(exact.qd[1]), _g(x),
                     _g(d_exact[k, 0]), _g(d_exact[k, 1]), _g(d_paper[k, 0]), _g(d_paper[k, 1]),
                     _g(exact.measure('water')[k]), _g(paper.measure('water')[k]),
                     _g(exact.measure('water_no_drag')[k]), _g(shift_exact[k]),
                     _g(shift_paper[k])])
    return rows


def write_csv(path, header, rows):
    with AtomicOutputs() as outputs, Path(outputs.add(path)).open('w', newline='') as stream:
        writer = csv.writer(stream)
        writer.writerow(header)
        writer.writerows(rows)


def run_paper(out_dir, arm, log=print):
    """Compute the sweep for `arm` (an Arm; the paper's 2-link arm) and write every output into
    `out_dir`. Returns the list of written paths. Raises NotPaperArm for another arm."""
    from . import paper_figures as figures  # matplotlib only when drawing
    from .capability_figure import capability_figure
    check_paper_arm(arm)
    folder = Path(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    exact = sweep_all(arm, PLOT_TIP_X, SPEEDS, drag='exact')
    scaled_moving = [c for c in CASES if c.moving and c.kind == 'scaled']
    paper = {(c.figure, s): sweep_case(arm, c, PLOT_TIP_X, s, drag='paper')
             for c in scaled_moving for s in SPEEDS}
    written = []

    def keep(path):
        written.append(path)
        log(f'wrote {path}')

    for case in CASES:
        sweeps = [exact[case.figure, s] for s in (SPEEDS if case.moving else (0.0,))]
        path = str(folder / f'fig{case.figure:02d}.png')
        figures.save_png(figures.case_figure(sweeps, arm.name), path)
        keep(path)
    path = str(folder / 'summary.png')
    figures.save_png(figures.summary_figure(exact, arm.name, CASES), path)
    keep(path)
    path = str(folder / 'drag_models.png')
    figures.save_png(figures.drag_model_figure(exact, paper, arm.name, scaled_moving, SPEEDS),
                     path)
    keep(path)
    path = str(folder / 'capability.png')
    figures.save_png(capability_figure(arm), path)
    keep(path)
    path = str(folder / 'paper_sweep.csv')
    write_csv(path, SWEEP_HEADER, [row for key in sorted(exact) for row in sweep_rows(exact[key])])
    keep(path)
    path = str(folder / 'drag_models.csv')
    write_csv(path, DRAG_HEADER, [row for key in sorted(paper)
                                  for row in drag_rows(exact[key], paper[key])])
    keep(path)
    return written

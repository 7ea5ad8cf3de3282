"""Drawing the paper's Figs. 3-11 from `paper_sweep` results (matplotlib, Agg, no pyplot state).

Every ellipse is drawn at the tip it belongs to, at one common acceleration scale
(ACCEL_SCALE metres of drawing per m/s^2, shown by a scale bar), centred at tip + scale * centre.
Measures are the product of the semi-axes, (m/s^2)^2. Colours: air blue, water red, water
without drag grey.
"""
import io

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Ellipse
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar
from PIL import Image

from ..bag.plot import MEDIUM_COLOURS
from ..files.atomic import AtomicOutputs
from .paper_sweep import FAST_SPEED, PAPER_SPEED, SERIES, major_axis_angle_deg

# Drawing scale of every ellipse and centre: metres of drawing per m/s^2 of tip acceleration.
ACCEL_SCALE = 0.0033
SCALE_BAR = 50.0                     # m/s^2
DRAWN_TIP_X = (0.2, 0.6, 1.0, 1.4, 1.8)
VELOCITY_ARROW = 0.12                # m of drawing: tip-velocity direction arrows
STYLE = {'air': dict(color=MEDIUM_COLOURS['air'], label='air'),
         'water': dict(color=MEDIUM_COLOURS['water'], label='water'),
         'water_no_drag': dict(color='0.45', linestyle='--', label='water, no drag')}
KIND_TEXT = {'inertia_only': 'inertia-only', 'scaled': 'scaled', 'shifted': 'shifted'}
DPI = 100


def _series(sweep):
    """The series worth drawing: 'no drag' only differs from water when the arm moves."""
    return SERIES if sweep.case.moving else SERIES[:2]


def _drawn_indices(x):
    return [int(np.argmin(np.abs(x - target))) for target in DRAWN_TIP_X]


def _speed_text(sweep):
    if not sweep.case.moving:
        return 'qd = [0, 0]'
    qd = ', '.join(f'{v:+.1f}' for v in sweep.qd)
    paper = ' (paper)' if np.isclose(sweep.speed, PAPER_SPEED) else ''
    return f'qd = [{qd}] rad/s{paper}'


def draw_arm_panel(ax, sweep):
    """The arm at DRAWN_TIP_X with its ellipses (one per series) at the common scale."""
    shown = _drawn_indices(sweep.x)
    for k in shown:
        q1, q2 = sweep.q[k]
        joints = np.array([[0.0, 0.0], [np.cos(q1), np.sin(q1)],
                           [np.cos(q1) + np.cos(q1 + q2), np.sin(q1) + np.sin(q1 + q2)]])
        ax.plot(joints[:, 0], joints[:, 1], '-o', color='0.6', lw=3.5, ms=4, zorder=1,
                solid_capstyle='round')
        tip = sweep.arm.ee_position[k, :2]
        for series in _series(sweep):
            ellipse = sweep.ellipsoid(series)
            centre = tip + ACCEL_SCALE * ellipse.center[k]
            style = STYLE[series]
            if ellipse.saturated[k]:
                ax.plot(*centre, 'x', color=style['color'], ms=8, zorder=4)
                continue
            angle = major_axis_angle_deg(ellipse.axes[k])
            width, height = 2 * ACCEL_SCALE * ellipse.semi_axes[k]
            ax.add_patch(Ellipse(centre, width, height, angle=angle, fill=False, lw=1.6,
                                 color=style['color'], linestyle=style.get('linestyle', '-'),
                                 zorder=3))
            if sweep.case.kind == 'shifted':
                ax.plot([tip[0], centre[0]], [tip[1], centre[1]], color=style['color'], lw=1,
                        zorder=3)
                ax.plot(*centre, '.', color=style['color'], ms=5, zorder=4)
        if sweep.case.moving:
            v = sweep.tip_velocity()[k]
            v = VELOCITY_ARROW * v / max(np.linalg.norm(v), 1e-12)
            ax.annotate('', xy=tip + v, xytext=tip, zorder=5,
                        arrowprops=dict(arrowstyle='->', color='black', lw=1.2))
    for series in _series(sweep):
        ax.plot([], [], color=STYLE[series]['color'], linestyle=STYLE[series].get('linestyle'),
                label=f'{STYLE[series]["label"]} ellipse')
    if sweep.case.moving:
        ax.plot([], [], color='black', marker=r'$\rightarrow$', ms=12, ls='none',
                label='tip velocity direction')
    ax.plot([0.0, 2.0], [0.0, 0.0], ':', color='0.3', lw=1, zorder=0, label='tip path')
    ax.plot(0, 0, 's', color='black', ms=6, zorder=2)
    ax.set_aspect('equal')
    ax.set_xlim(-0.3, 2.3)
    ax.set_ylim(-1.08, 0.32)
    ax.set_xlabel('base x (m)')
    ax.set_ylabel('base y (m)')
    ax.grid(alpha=0.25)
    ax.add_artist(AnchoredSizeBar(ax.transData, SCALE_BAR * ACCEL_SCALE,
                                  f'scale: {SCALE_BAR:.0f} m/s$^2$', 'lower right', pad=0.4,
                                  borderpad=0.5, sep=4, frameon=False, size_vertical=0.012))
    ax.legend(loc='lower right', bbox_to_anchor=(1.0, 0.11), fontsize=8, framealpha=0.9)
    ax.set_title(_speed_text(sweep), fontsize=10)


def _finish_sweep_axes(ax, ylabel, title):
    """Limits, labels, title, grid and legend of a panel plotted along the sweep."""
    ax.set_xlim(0.0, 2.0)
    ax.set_xlabel('tip position x (m), tip at (x, 0)')
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.25)
    ax.legend(fontsize=8)


def draw_measure_panel(ax, sweep):
    """The measure of the case's ellipsoid kind along the sweep, one line per series."""
    for series in _series(sweep):
        ax.plot(sweep.x, sweep.measure(series), lw=1.8, **STYLE[series])
    for x in DRAWN_TIP_X:
        ax.axvline(x, color='0.85', lw=0.8, zorder=0)
    ax.set_ylim(bottom=0.0)
    _finish_sweep_axes(ax, 'measure (m/s$^2$)$^2$',
                       f'{KIND_TEXT[sweep.case.kind]} measure, {_speed_text(sweep)}')


def draw_centre_panel(ax, sweep):
    """Shifted-ellipse centres along the sweep: their y component per series (negative: below
    the tip) and, for a moving arm, the length of the drag part -J M^-1 D of the water centre."""
    for series in _series(sweep):
        centre = sweep.ellipsoid(series).center
        ax.plot(sweep.x, centre[:, 1], lw=1.8,
                **dict(STYLE[series], label=f'centre y, {STYLE[series]["label"]}'))
    if sweep.case.moving:
        ax.plot(sweep.x, np.linalg.norm(sweep.drag_shift(), axis=1),
                color=MEDIUM_COLOURS['water'], lw=1.4,
                linestyle=':', label='|drag part $-JM^{-1}D$|, water')
    ax.axhline(0.0, color='0.3', lw=0.8)
    _finish_sweep_axes(ax, 'centre (m/s$^2$)', f'shifted-ellipse centre, {_speed_text(sweep)}')


def case_figure(sweeps, arm_name):
    """One paper figure: a column per sweep (paper speed, faster speed), rows arm / measure
    (/ centre for shifted ellipses)."""
    case = sweeps[0].case
    rows = 3 if case.kind == 'shifted' else 2
    cols = len(sweeps)
    fig = Figure(figsize=(6.6 * cols, 4.6 + 2.5 * (rows - 1)), dpi=DPI)
    grid = fig.add_gridspec(rows, cols, height_ratios=[3.4] + [2.2] * (rows - 1))
    shared: dict[int, Axes] = {}         # row -> first axes: one y scale per row
    for c, sweep in enumerate(sweeps):
        draw_arm_panel(fig.add_subplot(grid[0, c]), sweep)
        for row, draw in ((1, draw_measure_panel), (2, draw_centre_panel))[:rows - 1]:
            ax = fig.add_subplot(grid[row, c], sharey=shared.get(row))
            shared.setdefault(row, ax)
            draw(ax, sweep)
    title = case.label().split(', qd')[0] + (', qd = 0' if not case.moving else '')
    lines = [f'{title} ({arm_name})',
             f'ellipses of tip acceleration at one common scale (bar: {SCALE_BAR:.0f} m/s$^2$)']
    if case.moving:
        lines.append(f'left: the paper\'s {PAPER_SPEED} rad/s; right: {FAST_SPEED} rad/s, where '
                     f'drag matters more (at {PAPER_SPEED} rad/s drag torques are a few % of '
                     f'the torque limits)')
    fig.suptitle('\n'.join(lines), fontsize=11)
    fig.set_layout_engine('constrained')
    return fig


def summary_figure(sweeps_by_key, arm_name, cases):
    """Measures of every case side by side (3 x 3): paper speed as in the case figures, the
    faster speed dotted (not for shifted ellipses, whose measure does not depend on qd)."""
    fig = Figure(figsize=(13.5, 10.4), dpi=DPI)
    axes = fig.subplots(3, 3, sharex=True, sharey=True)
    for ax, case in zip(axes.ravel(), cases):
        speeds = (PAPER_SPEED, FAST_SPEED) if case.moving and case.kind == 'scaled' else (
            PAPER_SPEED if case.moving else 0.0,)
        for speed in speeds:
            sweep = sweeps_by_key[case.figure, speed]
            fast = np.isclose(speed, FAST_SPEED)
            for series in _series(sweep):
                style = dict(STYLE[series])
                if fast:
                    style.update(linestyle=':', label=style['label'] + f', {FAST_SPEED} rad/s')
                ax.plot(sweep.x, sweep.measure(series), lw=1.5 if fast else 1.9, **style)
        ax.set_title(case.label(), fontsize=9)
        ax.grid(alpha=0.25)
        ax.set_xlim(0.0, 2.0)
        ax.set_ylim(bottom=0.0)
    for ax in axes[-1]:
        ax.set_xlabel('tip position x (m), tip at (x, 0)')
    for ax in axes[:, 0]:
        ax.set_ylabel('measure (m/s$^2$)$^2$')
    handles, labels = axes[1, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc='outside lower center', ncol=6, fontsize=9)
    fig.suptitle(f'Dynamic manipulability along the sweep, {arm_name}: air vs water (and water '
                 f'without drag).\nVelocity cases at the paper\'s {PAPER_SPEED} rad/s; scaled '
                 f'cases also at {FAST_SPEED} rad/s (dotted), where drag matters more. Shifted '
                 f'ellipses (Figs. 5, 7, 9, 11)\nkeep the inertia-only measure of Fig. 3: only '
                 f'their centre moves (see the case figures).', fontsize=11)
    fig.set_layout_engine('constrained')
    return fig


def drag_model_figure(exact, paper, arm_name, scaled_cases, speeds):
    """Water scaled measure with the exact strip drag vs the paper's closed form (eq. 18-20) vs
    no drag; rows = speeds, columns = velocity cases."""
    fig = Figure(figsize=(13.5, 3.3 * len(speeds) + 0.6), dpi=DPI)
    axes = fig.subplots(len(speeds), len(scaled_cases), sharex=True, squeeze=False)
    for r, speed in enumerate(speeds):
        for c, case in enumerate(scaled_cases):
            ax = axes[r, c]
            e, p = exact[case.figure, speed], paper[case.figure, speed]
            ax.plot(e.x, e.measure('water'), color=MEDIUM_COLOURS['water'], lw=1.8,
                    label='exact strip drag')
            ax.plot(p.x, p.measure('water'), color='tab:purple', lw=1.6, linestyle='-.',
                    label='paper closed form')
            ax.plot(e.x, e.measure('water_no_drag'), color='0.45', lw=1.4, linestyle='--',
                    label='no drag')
            ax.set_title(f'Fig. {case.figure}: water, scaled, {_speed_text(e)}', fontsize=9)
            ax.set_xlim(0.0, 2.0)
            ax.set_ylim(bottom=0.0)
            ax.grid(alpha=0.25)
            ax.legend(fontsize=7, loc='lower center')
            if r == len(speeds) - 1:
                ax.set_xlabel('tip position x (m)')
            if c == 0:
                ax.set_ylabel('measure (m/s$^2$)$^2$')
    fig.suptitle(f'Drag models along the sweep, {arm_name}: exact strip integral (default) vs '
                 f'the paper\'s closed form 1/4 rho Cd r l^4 X|X| (eq. 18-20)', fontsize=11)
    fig.set_layout_engine('constrained')
    return fig


def save_png(fig, path):
    """Write `fig` to `path` as a 256-colour palette PNG (a third of the RGBA size, same look)
    via a temporary file, renamed when complete. PIL re-encodes it without metadata (no
    date, no software version): the same figure gives the same bytes."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format='png', dpi=DPI)
    buffer.seek(0)
    image = Image.open(buffer).convert('RGB').quantize(colors=256, dither=Image.Dither.NONE)
    with AtomicOutputs() as outputs:
        image.save(outputs.add(path), format='PNG', optimize=True)

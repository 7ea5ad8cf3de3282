"""`capability.png`: what the tool of the paper's 2-link arm can really do, for a pilot.

Top row: at three tip positions of the paper's sweep (x = 0.6, 1.2, 1.8 m, moving at
qd = [0.7, 0.7] rad/s with gravity), the set of accelerations the tool can reach within the
joints' torque limits — the exact capability polygon (the torque box through the dynamics) —
and the paper's shifted ellipse inscribed in it, water beside air, drawn around the accelerations
the arm has when the joints do nothing (the polygon's centre) with zero acceleration marked.
Bottom: along the whole sweep, the guaranteed acceleration (the largest acceleration the tool
can reach in every direction; below 0 it cannot even hold still) in water and in air, for the
arm at rest and moving. Units m/s^2. The numbers come from `evaluate` (docs/model.md 4.5).
"""
import math

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from ..bag.plot import MEDIUM_COLOURS
from ..model.evaluation import evaluate
from ..model.zonotope import zonogon_polygon
from .paper_sweep import tip_sweep_joints

SNAPSHOT_X = (0.6, 1.2, 1.8)               # m, tip positions drawn
MOVING_QD = (0.7, 0.7)                     # rad/s, the paper's velocity case
SWEEP_X = np.linspace(0.2, 1.8, 81)        # m
MEDIUM_STYLE = {'water': dict(color=MEDIUM_COLOURS['water'], label='water'),
                'air': dict(color=MEDIUM_COLOURS['air'], label='air')}


def _ellipse(center, axes, semi_axes, points=200):
    """Boundary (points, 2) of the ellipse centre + sum_k semi_k cos/sin axis_k."""
    angle = np.linspace(0.0, 2.0 * np.pi, points)
    return (center + np.outer(np.cos(angle), semi_axes[0] * axes[0])
            + np.outer(np.sin(angle), semi_axes[1] * axes[1]))


def _snapshot(ax, result, medium):
    """One medium's capability polygon, its inscribed shifted ellipse and zero acceleration."""
    style = MEDIUM_STYLE[medium]
    capability = result.media[medium].capability
    shifted = result.media[medium].shifted
    polygon = zonogon_polygon(capability.center, capability.generators)
    ax.add_patch(Polygon(polygon, closed=True, facecolor=style['color'], alpha=0.15,
                         edgecolor=style['color'], lw=1.5,
                         label=f'{medium}: every reachable acceleration'))
    ellipse = _ellipse(shifted.center, shifted.axes, shifted.semi_axes)
    ax.plot(ellipse[:, 0], ellipse[:, 1], color=style['color'], lw=1.0, ls='--',
            label=f'{medium}: the paper\'s ellipse (inside)')
    return polygon


def capability_figure(arm):
    """The Figure (see the module docstring) for the paper's 2-link `arm`."""
    fig = Figure(figsize=(12, 8.5), constrained_layout=True)
    grid = fig.add_gridspec(2, len(SNAPSHOT_X), height_ratios=(1.25, 1.0))
    q = tip_sweep_joints(np.array(SNAPSHOT_X))
    moving = evaluate(arm, q, np.tile(MOVING_QD, (len(q), 1)))
    for column, x in enumerate(SNAPSHOT_X):
        ax = fig.add_subplot(grid[0, column])
        result = moving.sample(column)
        extent = np.vstack([_snapshot(ax, result, medium) for medium in ('air', 'water')])
        ax.plot(0.0, 0.0, 'k+', ms=12, mew=2, label='zero acceleration')
        figures = {m: result.media[m].capability.guaranteed_acceleration
                   for m in ('water', 'air')}
        guaranteed = {m: math.nan if v is None else float(v) for m, v in figures.items()}
        ax.set_title(f'tip at x = {x:.1f} m, qd = {MOVING_QD} rad/s\nguaranteed '
                     f'{guaranteed["water"]:.0f} m/s$^2$ in water, {guaranteed["air"]:.0f} in air',
                     fontsize=10)
        pad = 0.08 * np.ptp(extent, axis=0).max()
        ax.set_xlim(extent[:, 0].min() - pad, extent[:, 0].max() + pad)
        ax.set_ylim(extent[:, 1].min() - pad, extent[:, 1].max() + pad)
        ax.set_aspect('equal')
        ax.set_xlabel('tool acceleration x (m/s$^2$)')
        ax.set_ylabel('y (m/s$^2$)')
        ax.grid(alpha=0.3)
        if column == 0:
            ax.legend(fontsize=7, loc='lower left')
    ax = fig.add_subplot(grid[1, :])
    q = tip_sweep_joints(SWEEP_X)
    for qd, dashes, text in ((np.zeros(2), (), 'at rest'),
                             (np.array(MOVING_QD), (5, 3), f'moving at {MOVING_QD} rad/s')):
        result = evaluate(arm, q, np.tile(qd, (len(q), 1)))
        for medium in ('water', 'air'):
            style = MEDIUM_STYLE[medium]
            ax.plot(SWEEP_X, np.asarray(result.media[medium].capability.guaranteed_acceleration),
                    color=style['color'], dashes=dashes, lw=1.6, label=f'{medium}, {text}')
    ax.axhline(0.0, color='k', lw=0.8)
    ax.set_xlabel('tip position x along the sweep (m)')
    ax.set_ylabel('guaranteed acceleration (m/s$^2$)')
    ax.set_title('the acceleration the tool can reach in every direction, along the sweep',
                 fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    fig.suptitle(f'{arm.name}: reachable tool accelerations (capability) vs the ellipse')
    return fig

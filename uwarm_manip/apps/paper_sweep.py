"""The paper's Section IV sweep (MODEL.md section 5) as numbers: cases, arm variants, results.

Jun, Lee & Lee (2005), Figs. 3-11: a 2-link arm with unit links moves its tip along the base
x-axis from [0, 0] to [2, 0] (m); at each tip position (x, 0) the joint angles are
q2 = 2 acos(x / 2), q1 = -q2 / 2 (rad). Each figure is one ellipsoid kind, with or without
gravity, at one joint velocity. Every case is one batch `evaluate` call of the arm, plus one of
the same water arm without drag cylinders ("no drag"), so drag can be seen alone.

Units: x in m (base frame), q in rad, qd in rad/s, measures in (m/s^2)^2 (product of the two
semi-axes), ellipsoid centres and semi-axes in m/s^2, torques in N m.
"""
import dataclasses
from dataclasses import dataclass

import numpy as np

from ..model.evaluation import Evaluation, evaluate

# Joint speed of the paper's Figs. 6-11 (Section IV-2), rad/s.
PAPER_SPEED = 0.7
# A faster sweep where drag matters more (MODEL.md 5 asks for one), rad/s.
FAST_SPEED = 1.5
# The tip positions at which MODEL.md 5 states the claims, m.
CLAIM_TIP_X = np.round(np.arange(1, 10) * 0.2, 12)
# Series of a case: the arm in air (rho = 0), in water, and in water without drag cylinders.
SERIES = ('air', 'water', 'water_no_drag')
# A sweep's tip must reach (x, 0) to this accuracy (m) for the arm to be the paper's arm.
TIP_TOLERANCE = 1e-9


ANGLE_DECIMALS = 9           # axis angles rounded to 1e-9 deg: below that it is round-off


def major_axis_angle_deg(axes):
    """The angle of an ellipse's major axis from +x, deg, in [-90, 90): `axes` (..., 2, 2)
    holds the unit axis directions as rows, major first. An axis has no sign (an eigenvector's
    is arbitrary: the same ellipse came out at -7e-15 deg and at 180 deg), so the angle is taken
    modulo 180 deg, and rounded to ANGLE_DECIMALS so that round-off cannot flip it either."""
    axes = np.asarray(axes, dtype=float)
    angle = np.degrees(np.arctan2(axes[..., 0, 1], axes[..., 0, 0]))
    angle = np.round((angle + 90.0) % 180.0 - 90.0, ANGLE_DECIMALS) + 0.0
    return np.where(angle >= 90.0, angle - 180.0, angle)


@dataclass(frozen=True)
class Case:
    """One of the paper's figures: `figure` number, ellipsoid `kind` ('inertia_only' | 'scaled'
    | 'shifted'), `gravity` on or off, `direction` the joint-velocity signs (qd = speed *
    direction; all zero for the static figures)."""
    figure: int
    kind: str
    gravity: bool
    direction: tuple[float, float]

    @property
    def moving(self):
        return any(self.direction)

    def qd(self, speed):
        """Joint velocity (2,), rad/s, of this case at `speed`."""
        return speed * np.array(self.direction, dtype=float)

    def label(self, speed=PAPER_SPEED):
        gravity = 'gravity' if self.gravity else 'no gravity'
        kind = {'inertia_only': 'inertia-only', 'scaled': 'scaled',
                'shifted': 'shifted'}[self.kind]
        if not self.moving:
            return f'Fig. {self.figure}: {kind} ellipse, {gravity}, qd = 0'
        qd = ', '.join(f'{v:+.1f}' for v in self.qd(speed))
        return f'Fig. {self.figure}: {kind} ellipse, {gravity}, qd = [{qd}] rad/s'


CASES = (
    Case(3, 'inertia_only', False, (0.0, 0.0)),
    Case(4, 'scaled', True, (0.0, 0.0)),
    Case(5, 'shifted', True, (0.0, 0.0)),
    Case(6, 'scaled', True, (1.0, 1.0)),
    Case(7, 'shifted', True, (1.0, 1.0)),
    Case(8, 'scaled', True, (-1.0, -1.0)),
    Case(9, 'shifted', True, (-1.0, -1.0)),
    Case(10, 'scaled', True, (1.0, -1.0)),
    Case(11, 'shifted', True, (1.0, -1.0)),
)
CASE_BY_FIGURE = {case.figure: case for case in CASES}


def tip_sweep_joints(x):
    """Joint angles (N, 2), rad, that put the tip of the unit 2-link arm at (x, 0), x in [0, 2]."""
    x = np.asarray(x, dtype=float)
    q2 = 2.0 * np.arccos(np.clip(x / 2.0, -1.0, 1.0))
    return np.stack([-0.5 * q2, q2], -1)


def without_gravity(arm):
    """The same arm with gravity switched off (the paper's Fig. 3)."""
    return dataclasses.replace(arm, gravity=np.zeros(3))


def without_drag(arm):
    """The same arm without drag cylinders. The paper arm's added mass is a ratio of the rigid
    inertia (resolved when the file is read), so this removes drag and nothing else."""
    joints = tuple(dataclasses.replace(j, link=dataclasses.replace(j.link, cylinders=()))
                   for j in arm.joints)
    return dataclasses.replace(arm, joints=joints)


class NotPaperArm(ValueError):
    """The arm is not the paper's planar 2-link arm with unit links (the sweep needs it)."""


def check_paper_arm(arm):
    """Raise NotPaperArm unless `arm` has two joints and the sweep really puts its tip on (x, 0)."""
    if arm.dof != 2 or tuple(arm.task_space) != ('x', 'y'):
        raise NotPaperArm(f'arm {arm.name} is not a planar 2-link arm with task space [x, y] '
                         f'(has {arm.dof} joints, task space {list(arm.task_space)})')
    x = np.linspace(0.0, 2.0, 11)
    tip = evaluate(arm, tip_sweep_joints(x), np.zeros(2)).ee_position
    error = np.max(np.abs(tip - np.stack([x, 0 * x, 0 * x], -1)))
    if error > TIP_TOLERANCE:
        raise NotPaperArm(f'arm {arm.name} does not have two unit links in the base x-y plane: '
                         f'the sweep tip misses (x, 0) by {error:.3g} m')


@dataclass(frozen=True)
class CaseSweep:
    """One case along the sweep: x (N,), q (N, 2), qd (2,), speed (rad/s, 0 for static cases),
    drag model, and the Evaluation of the arm (water and air) and of the arm without drag."""
    case: Case
    speed: float
    drag: str
    x: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    arm: Evaluation
    no_drag: Evaluation

    def medium(self, series):
        """MediumEvaluation of one of SERIES."""
        if series == 'water_no_drag':
            return self.no_drag.media['water']
        return self.arm.media[series]

    def ellipsoid(self, series):
        return self.medium(series).ellipsoid(self.case.kind)

    def measure(self, series):
        """Measure (N,) of this case's ellipsoid kind, (m/s^2)^2."""
        return self.ellipsoid(series).measure

    def tip_velocity(self):
        """J qd (N, 2), m/s: the tip velocity in the base x-y plane."""
        return self.arm.J @ self.qd

    def drag_shift(self):
        """-J M^-1 D (N, 2), m/s^2: the part of the water ellipse's centre shift due to drag."""
        water = self.arm.media['water']
        return -(self.arm.J @ np.linalg.solve(water.M, water.D[..., None]))[..., 0]


def sweep_case(arm, case, x, speed=PAPER_SPEED, drag='exact'):
    """Evaluate `case` along tip positions `x` (m); `speed` is ignored for static cases."""
    speed = float(speed) if case.moving else 0.0
    model_arm = arm if case.gravity else without_gravity(arm)
    q = tip_sweep_joints(x)
    qd = case.qd(speed)
    with_drag = evaluate(model_arm, q, qd, drag=drag)
    no_drag = evaluate(without_drag(model_arm), q, qd, drag=drag)
    return CaseSweep(case, speed, drag, np.asarray(x, dtype=float), q, qd, with_drag, no_drag)


def sweep_all(arm, x, speeds=(PAPER_SPEED, FAST_SPEED), drag='exact') -> dict:
    """{(figure, speed): CaseSweep} for every case; static cases once, with speed 0."""
    out = {}
    for case in CASES:
        for speed in (speeds if case.moving else (0.0,)):
            out[case.figure, speed] = sweep_case(arm, case, x, speed, drag)
    return out

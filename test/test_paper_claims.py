"""The paper's Section IV (Figs. 3-11) as tests: every claim of docs/model.md section 5, computed
from the library along the tip sweep x = 0.2, 0.4, ..., 1.8 m, for thin-rod and solid-cylinder
inertia.

Oracles: the paper's closed forms for the 2-link arm (eq. 31 mass matrix, eq. 33 gravity minus
buoyancy, planar kinematics; test/oracles.py), docs/model.md section 4 ellipsoids in plain numpy,
the closed-form drag couple of a rod spinning about a still joint, and the qualitative claims
themselves. "No drag" is the same water arm with its drag cylinders removed.
"""
import csv
import os
from pathlib import Path

import numpy as np
import oracles
import pytest

from uwarm_manip.apps.cli import main
from uwarm_manip.apps.paper_sweep import (
    CASE_BY_FIGURE,
    CLAIM_TIP_X,
    FAST_SPEED,
    PAPER_SPEED,
    NotPaperArm,
    check_paper_arm,
    major_axis_angle_deg,
    sweep_case,
    tip_sweep_joints,
    without_drag,
    without_gravity,
)
from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.model.evaluation import evaluate

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

ARMS = ('paper_2link.yaml', 'paper_2link_solid.yaml')
# docs/model.md 5: solid aluminium rods, r = 0.1 m, l = 1 m, specific gravity 2.7, water
# 1000 kg/m^3.
RADIUS, LENGTH = 0.1, 1.0
MASS = 2700.0 * np.pi * RADIUS ** 2 * LENGTH          # 84.823 kg
DISPLACED = 1000.0 * np.pi * RADIUS ** 2 * LENGTH     # kg of water
TAU_MAX = np.array([5000.0, 1500.0])                  # N m
ADDED_FACTOR = 1.1                                    # rigid + 10 % added inertia (docs/model.md 6)
CD = 1.1
ROUND_OFF = 1e-9


@pytest.fixture(scope='module', params=ARMS)
def arm(request):
    return load_arm(oracles.arm_path(request.param))


@pytest.fixture(scope='module')
def sweeps(arm):
    """{figure: CaseSweep} at the paper's 0.7 rad/s along CLAIM_TIP_X."""
    return {f: sweep_case(arm, CASE_BY_FIGURE[f], CLAIM_TIP_X) for f in range(3, 12)}


def _extra_inertia(arm):
    """In-plane inertia about the COM beyond the thin rod's m l^2 / 12 (solid: m r^2 / 4)."""
    return MASS * RADIUS ** 2 / 4.0 if arm.name.endswith('solid') else 0.0


def _gram(ellipsoid):
    """A A^T (N, 2, 2) rebuilt from semi-axes and axes (rows = unit vectors)."""
    axes = ellipsoid.axes
    return np.swapaxes(axes, -1, -2) @ (ellipsoid.semi_axes[..., :, None] ** 2 * axes)


# --------------------------------------------------------------------------- the sweep itself
def test_sweep_puts_the_tip_on_the_x_axis(arm, sweeps):
    for sweep in sweeps.values():
        expected = np.stack([CLAIM_TIP_X, 0 * CLAIM_TIP_X, 0 * CLAIM_TIP_X], -1)
        np.testing.assert_allclose(sweep.arm.ee_position, expected, atol=1e-12)
        for k, q in enumerate(sweep.q):
            tip, jac, _ = oracles.planar_2link_kinematics(q, sweep.qd)
            np.testing.assert_allclose(tip, [CLAIM_TIP_X[k], 0.0], atol=1e-12)
            np.testing.assert_allclose(sweep.arm.J[k], jac, atol=1e-12)
    check_paper_arm(arm)


def test_sweep_joint_formula_covers_the_ends():
    np.testing.assert_allclose(tip_sweep_joints([0.0, 2.0]), [[-np.pi / 2, np.pi], [0.0, 0.0]],
                               atol=1e-12)


def test_a_non_paper_arm_is_refused():
    with pytest.raises(NotPaperArm, match='not a planar 2-link arm'):
        check_paper_arm(load_arm(oracles.arm_path('rov_arm_6dof.yaml')))


def test_no_drag_arm_differs_only_by_drag(arm):
    q = tip_sweep_joints(CLAIM_TIP_X)
    qd = [PAPER_SPEED, -PAPER_SPEED]
    full, bare = evaluate(arm, q, qd), evaluate(without_drag(arm), q, qd)
    for name in ('M', 'C', 'G'):
        np.testing.assert_array_equal(getattr(bare.media['water'], name),
                                      getattr(full.media['water'], name))
    assert np.all(bare.media['water'].D == 0.0)
    assert np.min(np.abs(full.media['water'].D[:, 0])) > 1.0      # N m: the arm has drag
    assert np.all(without_gravity(arm).gravity == 0.0) and np.any(arm.gravity != 0.0)


# --------------------------------------------------------------------------- closed-form oracles
def test_static_figures_match_the_paper_closed_forms(arm, sweeps):
    """Figs. 3-5 from eq. (31) and (33) with docs/model.md 4 ellipsoids (independent of the
    library)."""
    extra = _extra_inertia(arm)
    for k, q in enumerate(sweeps[3].q):
        _, jac, _ = oracles.planar_2link_kinematics(q, np.zeros(2))
        for medium, factor, displaced in (('air', 1.0, 0.0), ('water', ADDED_FACTOR, DISPLACED)):
            mass = oracles.planar_2link_mass(q, MASS, LENGTH, extra, factor)
            gravity = oracles.planar_2link_gravity(q, MASS, displaced, LENGTH)
            free = oracles.ellipsoid_matrices(jac, mass, TAU_MAX, np.zeros(2), np.zeros(2))
            held = oracles.ellipsoid_matrices(jac, mass, TAU_MAX, gravity, np.zeros(2))
            fig3 = sweeps[3].ellipsoid(medium)
            fig4 = sweeps[4].ellipsoid(medium)
            fig5 = sweeps[5].ellipsoid(medium)
            assert oracles.relative_error(fig3.measure[k], oracles.gram_measure(free['a0'])) < \
                ROUND_OFF
            assert oracles.relative_error(fig4.measure[k], oracles.gram_measure(held['a_s'])) < \
                ROUND_OFF
            assert oracles.relative_error(fig5.center[k], held['shifted_center']) < ROUND_OFF


# --------------------------------------------------------------------------- Fig. 3
def test_fig3_water_ellipse_inside_air_ellipse(sweeps):
    air, water = sweeps[3].ellipsoid('air'), sweeps[3].ellipsoid('water')
    difference = _gram(air) - _gram(water)
    scale = np.max(np.abs(_gram(air)))
    assert np.all(np.linalg.eigvalsh(difference) > -ROUND_OFF * scale)
    assert np.all(water.measure < air.measure)


# --------------------------------------------------------------------------- Fig. 4
def test_fig4_gravity_lowers_the_measure_and_buoyancy_narrows_the_gap(sweeps):
    for medium in ('air', 'water'):
        assert np.all(sweeps[4].measure(medium) < sweeps[3].measure(medium))
    gap3 = sweeps[3].measure('air') - sweeps[3].measure('water')
    gap4 = np.abs(sweeps[4].measure('air') - sweeps[4].measure('water'))
    assert np.all(gap4 < gap3)


def test_fig4_measure_falls_beyond_x_0_8(sweeps):
    reach = CLAIM_TIP_X >= 0.8 - 1e-12
    for medium in ('air', 'water'):
        assert np.all(np.diff(sweeps[4].measure(medium)[reach]) < 0.0)


# --------------------------------------------------------------------------- Fig. 5
def test_fig5_shifted_measure_equals_fig3_and_centre_sits_below_the_tip(sweeps):
    for medium in ('air', 'water'):
        np.testing.assert_allclose(sweeps[5].measure(medium), sweeps[3].measure(medium),
                                   rtol=1e-12)
        assert np.all(sweeps[5].ellipsoid(medium).center[:, 1] < 0.0)
    distance = {m: np.linalg.norm(sweeps[5].ellipsoid(m).center, axis=1) for m in ('air', 'water')}
    assert np.all(distance['water'] < distance['air'])


# --------------------------------------------------------------------------- Figs. 6 and 8
def test_figs6_8_air_equal_water_different(sweeps):
    np.testing.assert_allclose(sweeps[6].measure('air'), sweeps[8].measure('air'), rtol=1e-12)
    water6, water8 = sweeps[6].measure('water'), sweeps[8].measure('water')
    assert np.all(np.abs(water6 - water8) > 1e-4 * water6)
    # The reasons: C is quadratic in qd, D odd.
    m6, m8 = sweeps[6].arm.media['water'], sweeps[8].arm.media['water']
    np.testing.assert_allclose(m6.C, m8.C, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(m6.D, -m8.D, rtol=1e-12, atol=1e-9)


def test_fig6_drag_lowers_the_water_measure_more_with_reach(sweeps):
    water, bare = sweeps[6].measure('water'), sweeps[6].measure('water_no_drag')
    from_04 = CLAIM_TIP_X >= 0.4 - 1e-12
    assert np.all(water[from_04] < bare[from_04])
    from_06 = CLAIM_TIP_X >= 0.6 - 1e-12
    assert np.all(np.diff((bare - water)[from_06]) > 0.0)


def test_fig8_drag_opposing_gravity_raises_the_water_measure(sweeps):
    water, bare = sweeps[8].measure('water'), sweeps[8].measure('water_no_drag')
    from_06 = CLAIM_TIP_X >= 0.6 - 1e-12
    assert np.all(water[from_06] > bare[from_06])


# --------------------------------------------------------------------------- Fig. 10
def test_fig10_air_measure_is_the_largest_of_the_three(sweeps):
    air10 = sweeps[10].measure('air')
    assert np.all(air10 > sweeps[6].measure('air'))
    assert np.all(air10 > sweeps[8].measure('air'))


# --------------------------------------------------------------------------- Figs. 7, 9, 11
def test_figs7_9_11_drag_shift_points_against_the_tip_velocity(sweeps):
    for figure in (7, 9, 11):
        shift, velocity = sweeps[figure].drag_shift(), sweeps[figure].tip_velocity()
        cosine = np.sum(shift * velocity, 1) / (np.linalg.norm(shift, axis=1)
                                                * np.linalg.norm(velocity, axis=1))
        assert np.all(cosine < -0.85), (figure, cosine)
        # The drag part is what separates the water centre from the no-drag water centre.
        separation = (sweeps[figure].ellipsoid('water').center
                      - sweeps[figure].ellipsoid('water_no_drag').center)
        np.testing.assert_allclose(separation, shift, rtol=1e-9, atol=1e-12)


def test_fig11_drag_shift_is_smallest_from_x_0_8(sweeps):
    size = {f: np.linalg.norm(sweeps[f].drag_shift(), axis=1) for f in (7, 9, 11)}
    reach = CLAIM_TIP_X >= 0.8 - 1e-12
    assert np.all(size[11][reach] < size[7][reach])
    assert np.all(size[11][reach] < size[9][reach])


# --------------------------------------------------------------------------- how big drag is
def test_drag_is_small_at_the_paper_speed_and_large_at_1_5_rad_s(arm, sweeps):
    """docs/model.md 5: at 0.7 rad/s drag torques are a few per cent of the limits and take up to
    ~15 % of the scaled measure at full reach; at 1.5 rad/s drag dominates there."""
    for figure in (6, 8, 10):
        drag = np.abs(sweeps[figure].arm.media['water'].D) / TAU_MAX
        assert np.max(drag) < 0.10
    reach = -1                                            # x = 1.8
    loss = 1.0 - sweeps[6].measure('water')[reach] / sweeps[6].measure('water_no_drag')[reach]
    assert 0.10 < loss < 0.20
    fast = sweep_case(arm, CASE_BY_FIGURE[6], CLAIM_TIP_X, FAST_SPEED)
    fast_loss = 1.0 - fast.measure('water')[reach] / fast.measure('water_no_drag')[reach]
    assert fast_loss > 0.4


# --------------------------------------------------------------------------- drag models
def test_paper_drag_is_exact_for_the_first_moving_link(arm):
    """Joint 1 still, link 2 spinning about joint 2: both drag models give the closed-form couple
    int_0^l s rho Cd r w|w| s^2 ds = 1/4 rho Cd r l^4 w|w| on joint 2 (eq. 18-20)."""
    q = tip_sweep_joints(CLAIM_TIP_X)
    for rate in (0.7, -1.5):
        couple = 0.25 * 1000.0 * CD * RADIUS * LENGTH ** 4 * rate * abs(rate)
        for drag in ('exact', 'paper'):
            d = evaluate(arm, q, [0.0, rate], drag=drag).media['water'].D
            np.testing.assert_allclose(d[:, 1], couple, rtol=1e-12)


def test_paper_drag_is_the_couple_of_each_link_spin(arm):
    """The closed form as the library offers it: per link the couple k w_link |w_link| with
    k = 1/4 rho Cd r l^4, w_1 = qd1, w_2 = qd1 + qd2, independent of the configuration."""
    k = 0.25 * 1000.0 * CD * RADIUS * LENGTH ** 4
    for figure in (6, 8, 10):
        sweep = sweep_case(arm, CASE_BY_FIGURE[figure], CLAIM_TIP_X, drag='paper')
        w1, w2 = sweep.qd[0], sweep.qd[0] + sweep.qd[1]
        expected = k * np.array([w1 * abs(w1) + w2 * abs(w2), w2 * abs(w2)])
        np.testing.assert_allclose(sweep.arm.media['water'].D,
                                   np.broadcast_to(expected, (len(CLAIM_TIP_X), 2)), rtol=1e-12)


# --------------------------------------------------------------------------- the command
def test_paper_command_writes_every_figure_and_the_numbers(tmp_path, capsys):
    out = tmp_path / 'figures'
    assert main(['paper', '--out', str(out)]) == 0
    names = sorted(os.listdir(out))
    expected = [f'fig{f:02d}.png' for f in range(3, 12)] + [
        'summary.png', 'drag_models.png', 'capability.png', 'paper_sweep.csv', 'drag_models.csv']
    assert names == sorted(expected)
    for name in names:
        data = (out / name).read_bytes()
        assert 0 < len(data) < 200_000, name
        if name.endswith('.png'):
            assert data[:8] == b'\x89PNG\r\n\x1a\n'
    # The CSV holds the plotted numbers: check a row against a direct evaluation.
    with open(out / 'paper_sweep.csv', newline='') as stream:
        rows = list(csv.DictReader(stream))
    row = next(r for r in rows if r['figure'] == '6' and r['speed_rad_s'] == '1.5'
               and r['x_m'] == '1.4')
    arm = load_arm(oracles.arm_path('paper_2link.yaml'))
    direct = evaluate(arm, tip_sweep_joints(1.4), [1.5, 1.5]).media['water'].scaled
    assert float(row['water_measure']) == pytest.approx(float(direct.measure), rel=1e-5)
    assert float(row['water_semi_major']) == pytest.approx(float(direct.semi_axes[0]), rel=1e-5)
    figures = {int(r['figure']) for r in rows}
    assert figures == set(range(3, 12))
    # a fresh run reproduces the committed docs/figures: the numbers to round-off of their
    # column, the figures byte for byte (no metadata, angles that cannot flip)
    committed = os.path.join(ROOT, 'docs', 'figures')
    for name in ('paper_sweep.csv', 'drag_models.csv'):
        fresh, kept = (_read_csv(os.path.join(folder, name)) for folder in (out, committed))
        assert fresh[0] == kept[0] and len(fresh[1]) == len(kept[1]), name
        for column, (got, want) in enumerate(zip(fresh[1].T, kept[1].T)):
            scale = max(np.max(np.abs(want)), 1.0)
            np.testing.assert_allclose(got, want, rtol=2e-6, atol=1e-9 * scale,
                                       err_msg=f'{name} column {fresh[0][column]}')
    # A drift alarm, not a check of the physics (the code regenerates these files): a changed
    # pixel says "run make paper and look"; test_committed_figure_numbers_hold_the_claims
    # checks what the figures show.
    for name in names:
        if name.endswith('.png'):
            assert (out / name).read_bytes() == \
                Path(os.path.join(committed, name)).read_bytes(), f'{name}: run make paper'


def _committed_sweep():
    """docs/figures/paper_sweep.csv (what the figures plot; the thin-rod arm) as {(figure,
    speed rad/s): {column: (N,) values along CLAIM_TIP_X}}."""
    with open(os.path.join(ROOT, 'docs', 'figures', 'paper_sweep.csv'), newline='') as stream:
        rows = list(csv.DictReader(stream))
    out = {}
    for key in {(int(r['figure']), float(r['speed_rad_s'])) for r in rows}:
        chosen = {float(r['x_m']): r for r in rows
                  if (int(r['figure']), float(r['speed_rad_s'])) == key}
        picked = [chosen[float(x)] for x in CLAIM_TIP_X]
        out[key] = {column: np.array([float(r[column]) for r in picked])
                    for column in picked[0] if column != 'ellipsoid'}
    return out


def test_committed_figure_numbers_hold_the_claims():
    """The numbers of docs/figures (6 significant digits) against the closed forms of eq. (31)
    and (33) and against docs/model.md section 5's claims, as a reader of the figures sees
    them: independent of the code that drew them."""
    sweep = _committed_sweep()
    digits = 2e-5                                         # %g: 6 significant digits
    fig = {f: sweep[(f, 0.0 if f <= 5 else PAPER_SPEED)] for f in range(3, 12)}
    for k, x in enumerate(CLAIM_TIP_X):
        q = tip_sweep_joints(x)
        _, jac, _ = oracles.planar_2link_kinematics(q, np.zeros(2))
        for medium, factor, displaced in (('air', 1.0, 0.0), ('water', ADDED_FACTOR, DISPLACED)):
            mass = oracles.planar_2link_mass(q, MASS, LENGTH, 0.0, factor)
            gravity = oracles.planar_2link_gravity(q, MASS, displaced, LENGTH)
            free = oracles.ellipsoid_matrices(jac, mass, TAU_MAX, np.zeros(2), np.zeros(2))
            held = oracles.ellipsoid_matrices(jac, mass, TAU_MAX, gravity, np.zeros(2))
            assert fig[3][f'{medium}_measure'][k] == pytest.approx(
                oracles.gram_measure(free['a0']), rel=digits)
            assert fig[4][f'{medium}_measure'][k] == pytest.approx(
                oracles.gram_measure(held['a_s']), rel=digits)
            assert fig[5][f'{medium}_center_y'][k] == pytest.approx(
                held['shifted_center'][1], rel=digits)
    air, water = ({f: fig[f][f'{m}_measure'] for f in fig} for m in ('air', 'water'))
    bare = {f: fig[f]['water_no_drag_measure'] for f in fig}
    assert np.all(water[3] < air[3])                                      # Fig. 3
    assert np.all(air[4] < air[3]) and np.all(water[4] < water[3])        # Fig. 4
    assert np.all(np.abs(air[4] - water[4]) < air[3] - water[3])
    assert np.all(np.diff(water[4][CLAIM_TIP_X >= 0.8 - 1e-12]) < 0.0)
    np.testing.assert_allclose(water[5], water[3], rtol=digits)          # Fig. 5
    assert np.all(fig[5]['water_center_y'] < 0.0) and np.all(fig[5]['air_center_y'] < 0.0)
    np.testing.assert_allclose(air[6], air[8], rtol=digits)              # Figs. 6 and 8
    assert np.all(np.abs(water[6] - water[8]) > 1e-4 * water[6])
    assert np.all((water[6] < bare[6])[CLAIM_TIP_X >= 0.4 - 1e-12])
    assert np.all((water[8] > bare[8])[CLAIM_TIP_X >= 0.6 - 1e-12])
    assert np.all(air[10] > air[6]) and np.all(air[10] > air[8])         # Fig. 10
    for f in (7, 9, 11):                                                  # Figs. 7, 9, 11
        shift = np.stack([fig[f]['drag_shift_x'], fig[f]['drag_shift_y']], 1)
        velocity = np.stack([fig[f]['tip_vx_m_s'], fig[f]['tip_vy_m_s']], 1)
        cosine = np.sum(shift * velocity, 1) / (np.linalg.norm(shift, axis=1)
                                                * np.linalg.norm(velocity, axis=1))
        assert np.all(cosine < -0.85), (f, cosine)


def _read_csv(path):
    """(header, (rows, columns) float array; the ellipsoid kind column as 0/1) of a CSV."""
    with open(path, newline='') as stream:
        header, *rows = list(csv.reader(stream))
    kinds = {'inertia_only': 0.0, 'scaled': 1.0, 'shifted': 2.0}
    return header, np.array([[kinds[v] if v in kinds else float(v) for v in row]
                             for row in rows])


@pytest.mark.parametrize('degrees', [-90.0, -89.999, -45.0, -7e-15, 0.0, 3.3, 89.999])
def test_major_axis_angle_is_one_value_per_ellipse(degrees):
    """The axis and its opposite, and the angle +-180 deg, give the same angle in [-90, 90)."""
    expected = round(degrees, 9) + 0.0
    for turned in (degrees, degrees + 180.0, degrees - 180.0, degrees + 360.0):
        t = np.radians(turned)
        axes = np.array([[np.cos(t), np.sin(t)], [-np.sin(t), np.cos(t)]])
        for sign in (1.0, -1.0):
            got = float(major_axis_angle_deg(sign * axes))
            assert -90.0 <= got < 90.0
            assert got == pytest.approx(expected, abs=1e-9), (turned, sign)


@pytest.mark.parametrize('args, message', [
    (['--arm', oracles.arm_path('rov_arm_6dof.yaml')], 'not a planar 2-link arm'),
    (['--arm', 'no_such_arm.yaml'], 'no_such_arm.yaml'),
])
def test_paper_command_rejects_a_wrong_arm(tmp_path, capsys, args, message):
    assert main(['paper', '--out', str(tmp_path / 'out')] + args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err
    assert not (tmp_path / 'out').exists() or not os.listdir(tmp_path / 'out')


def test_paper_command_rejects_a_file_as_output(tmp_path, capsys):
    target = tmp_path / 'taken'
    target.write_text('keep me')
    assert main(['paper', '--out', str(target)]) == 2
    assert '--out' in capsys.readouterr().err
    assert target.read_text() == 'keep me'

"""The paper's planar 2-link arm (docs/model.md section 5) against its closed forms.

Oracles: paper eq. (31) for M (thin rod; a solid cylinder adds m r^2/4 to each link's in-plane
inertia), eq. (33) for G (holding torques of gravity minus buoyancy), the textbook planar
kinematics for the tip, J and Jdot qd, and the single-rod drag couple rho Cd r l^4 w|w|/4.
"""
import math

import numpy as np
import oracles
import pytest

from uwarm_manip.description.arm import Arm
from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.model.evaluation import evaluate

RADIUS = 0.1
MASS = 2700.0 * math.pi * RADIUS ** 2 * 1.0        # 84.823 kg (docs/model.md section 5)
DISPLACED = 1000.0 * math.pi * RADIUS ** 2 * 1.0   # rho V = 31.416 kg
RTOL = 1e-12


def _states(rng, count):
    q = rng.uniform(-math.pi, math.pi, (count, 2))
    qd = rng.uniform(-1.5, 1.5, (count, 2))
    return q, qd


@pytest.fixture(scope='module')
def arms():
    return {'thin_rod': load_arm(oracles.arm_path('paper_2link.yaml')),
            'solid': load_arm(oracles.arm_path('paper_2link_solid.yaml'))}


def test_link_mass_is_the_papers():
    arm = load_arm(oracles.arm_path('paper_2link.yaml'))
    for joint in arm.joints:
        assert joint.link.mass == pytest.approx(84.823, abs=5e-4)
        assert joint.link.volume == pytest.approx(math.pi * 0.01, rel=1e-14)


@pytest.mark.parametrize('kind, extra', [('thin_rod', 0.0), ('solid', MASS * RADIUS ** 2 / 4)])
def test_mass_matrix_and_gravity_closed_forms_air_and_water(arms, kind, extra):
    rng = np.random.default_rng(31)
    q, qd = _states(rng, 12)
    result = evaluate(arms[kind], q, qd)
    for k in range(len(q)):
        for medium, factor, displaced in (('air', 1.0, 0.0), ('water', 1.1, DISPLACED)):
            terms = result.media[medium]
            mass = oracles.planar_2link_mass(q[k], MASS, extra_inertia=extra,
                                             inertia_factor=factor)
            assert oracles.relative_error(terms.M[k], mass) < RTOL
            gravity = oracles.planar_2link_gravity(q[k], MASS, displaced)
            assert oracles.relative_error(terms.G[k], gravity) < RTOL


def test_paper_equation_31_at_a_printed_state(arms):
    """Eq. (31) with m_hat = 1.1 m, l = 1, theta2 = pi/2 (cos = 0):
    [[5/3, 1/3], [1/3, 1/3]] m_hat."""
    m_hat = 1.1 * MASS
    result = evaluate(arms['thin_rod'], [0.3, math.pi / 2], [0.0, 0.0])
    expected = m_hat * np.array([[5.0 / 3.0, 1.0 / 3.0], [1.0 / 3.0, 1.0 / 3.0]])
    np.testing.assert_allclose(result.media['water'].M, expected, rtol=1e-13, atol=1e-12)


def test_gravity_horizontal_arm_by_hand(arms):
    """q = 0 (arm along +x), net weight W = (m - rho V) g per link: joint 1 holds W (0.5 + 1.5) m,
    joint 2 holds W 0.5 m."""
    result = evaluate(arms['thin_rod'], [0.0, 0.0], [0.0, 0.0])
    for medium, net in (('air', MASS), ('water', MASS - DISPLACED)):
        np.testing.assert_allclose(result.media[medium].G, [2.0 * net * 9.81, 0.5 * net * 9.81],
                                   rtol=1e-13)


@pytest.mark.parametrize('kind', ['thin_rod', 'solid'])
def test_tip_jacobian_and_jdot_qd_closed_form(arms, kind):
    rng = np.random.default_rng(5)
    q, qd = _states(rng, 16)
    result = evaluate(arms[kind], q, qd)
    for k in range(len(q)):
        tip, jac, jdot_qd = oracles.planar_2link_kinematics(q[k], qd[k])
        np.testing.assert_allclose(result.ee_position[k], [tip[0], tip[1], 0.0], rtol=0,
                                   atol=1e-14)
        np.testing.assert_allclose(result.J[k], jac, rtol=0, atol=1e-14)
        np.testing.assert_allclose(result.Jdot_qd[k], jdot_qd, rtol=0, atol=1e-13)
        assert result.kinematic_measure[k] == pytest.approx(abs(np.linalg.det(jac)), abs=1e-13)


def test_tip_sweep_of_the_papers_figures(arms):
    """Tip at (x, 0) for q2 = 2 acos(x/2), q1 = -q2/2 (docs/model.md section 5)."""
    x = np.arange(0.2, 1.81, 0.2)
    q2 = 2.0 * np.arccos(x / 2.0)
    q = np.stack([-q2 / 2.0, q2], 1)
    result = evaluate(arms['thin_rod'], q, np.zeros_like(q))
    np.testing.assert_allclose(result.ee_position[:, :2], np.stack([x, 0 * x], 1), atol=1e-14)


def test_coriolis_closed_form(arms):
    """Planar 2-link C(q, qd) qd: -h (2 qd1 qd2 + qd2^2), h qd1^2 with h = m_hat l1 lc2 sin q2."""
    rng = np.random.default_rng(7)
    q, qd = _states(rng, 10)
    result = evaluate(arms['solid'], q, qd)
    for medium, factor in (('air', 1.0), ('water', 1.1)):
        h = factor * MASS * 1.0 * 0.5 * np.sin(q[:, 1])
        expected = np.stack([-h * (2 * qd[:, 0] * qd[:, 1] + qd[:, 1] ** 2), h * qd[:, 0] ** 2], 1)
        np.testing.assert_allclose(result.media[medium].C, expected, rtol=1e-12, atol=1e-11)


def _first_link_only(arm):
    return Arm(name='one_link', base_frame=arm.base_frame, gravity=arm.gravity,
               task_space=arm.task_space, tool=arm.tool, fluid_density=arm.fluid_density,
               current=arm.current, joints=arm.joints[:1])


@pytest.mark.parametrize('rate', [0.7, -0.7, 1.5, -3.0, 1e-3])
def test_single_link_drag_closed_form(arms, rate):
    """One rod spinning about its end: D = rho Cd r l^4 w|w| / 4 (paper eq. 18-20), exact and
    paper drag models alike."""
    arm = _first_link_only(arms['thin_rod'])
    expected = 1000.0 * 1.1 * RADIUS * 1.0 ** 4 * rate * abs(rate) / 4.0
    for drag in ('exact', 'paper'):
        result = evaluate(arm, [0.4], [rate], drag=drag)
        assert result.media['water'].D[0] == pytest.approx(expected, rel=1e-13)
        assert result.media['air'].D[0] == 0.0


def test_distal_link_drag_closed_form_with_proximal_joint_still(arms):
    """qd = [0, w]: link 2 spins about joint 2, so D2 = rho Cd r l^4 w|w|/4; joint 1 carries that
    couple plus the moment of the drag force: with q2 = 0 (stretched) the force density at
    distance x from joint 2 is rho Cd r (w x)^2 (per unit length), at lever 1 + x from joint 1."""
    rate = 0.9
    result = evaluate(arms['thin_rod'], [0.2, 0.0], [0.0, rate])
    gain = 1000.0 * 1.1 * RADIUS
    d2 = gain * rate * abs(rate) / 4.0
    d1 = gain * rate * abs(rate) * (1.0 / 3.0 + 1.0 / 4.0)   # int_0^1 x^2 (1 + x) dx
    np.testing.assert_allclose(result.media['water'].D, [d1, d2], rtol=1e-13)
    paper = evaluate(arms['thin_rod'], [0.2, 0.0], [0.0, rate], drag='paper')
    assert paper.media['water'].D[1] == pytest.approx(d2, rel=1e-13)


def test_paper_drag_differs_when_proximal_joint_moves(arms):
    """The paper's closed form is only a labelled comparison: with joint 1 moving it is not the
    exact strip integral (docs/model.md section 3)."""
    q, qd = [-0.5, 1.0], [0.7, 0.7]
    exact = evaluate(arms['thin_rod'], q, qd).media['water'].D
    paper = evaluate(arms['thin_rod'], q, qd, drag='paper').media['water'].D
    reference = oracles.drag_torques(arms['thin_rod'], q, qd, np.zeros(3))
    assert oracles.relative_error(exact, reference) < 1e-12
    assert oracles.relative_error(paper, reference) > 1e-2


@pytest.mark.parametrize('kind, extra', [('thin_rod', 0.0), ('solid', MASS * RADIUS ** 2 / 4)])
def test_square_jacobian_measures_closed_form(arms, kind, extra):
    """For the square 2x2 case det(A A^T) = det(J)^2 prod(tau)^2 / det(M)^2, so
    w0 = |sin q2| tau1 tau2 / det M and w_s = |sin q2| tau0_1 tau0_2 / det M, with the margins
    tau0 = tau_max - |h - M J^-1 Jdot qd| from the closed-form M, G, C, J, Jdot qd (drag from
    the brute-force oracle). Includes elbow angles down to 1e-3 rad (near the stretched pose the
    measure's relative accuracy is ~1e-16 cond(J)^2)."""
    rng = np.random.default_rng(41)
    q = np.column_stack([rng.uniform(-3, 3, 8), [1.0, -2.0, 0.5, 2.9, 1e-1, -1e-2, 1e-3, 0.3]])
    qd = rng.uniform(-1.5, 1.5, (8, 2))
    result = evaluate(arms[kind], q, qd)
    tau_max = np.array([5000.0, 1500.0])
    for k in range(len(q)):
        _, jac, jdot_qd = oracles.planar_2link_kinematics(q[k], qd[k])
        sample = result.sample(k)
        for medium, factor, displaced in (('air', 1.0, 0.0), ('water', 1.1, DISPLACED)):
            terms = sample.media[medium]
            mass = oracles.planar_2link_mass(q[k], MASS, extra_inertia=extra,
                                             inertia_factor=factor)
            h = factor * MASS * 0.5 * np.sin(q[k, 1])
            coriolis = np.array([-h * (2 * qd[k, 0] * qd[k, 1] + qd[k, 1] ** 2),
                                 h * qd[k, 0] ** 2])
            drag = oracles.drag_torques(arms[kind], q[k], qd[k], np.zeros(3)) \
                if medium == 'water' else 0.0
            bias = coriolis + drag + oracles.planar_2link_gravity(q[k], MASS, displaced)
            det_j, det_m = abs(np.sin(q[k, 1])), np.linalg.det(mass)
            assert terms.inertia_only.measure == pytest.approx(
                det_j * np.prod(tau_max) / det_m, rel=1e-9)
            margin = tau_max - np.abs(bias - mass @ np.linalg.solve(jac, jdot_qd))
            np.testing.assert_allclose(terms.scaled.torque_margin, margin, rtol=1e-9)
            expected = det_j * np.prod(margin) / det_m if np.all(margin > 0) else 0.0
            assert terms.scaled.measure == pytest.approx(expected, rel=1e-9)

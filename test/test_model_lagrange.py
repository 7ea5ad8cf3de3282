"""Recursive library vs the direct Lagrange-Euler / Christoffel oracle (test/oracles.py).

Random spatial arms: arbitrary joint placements and axes (URDF-like, not only D-H), revolute and
prismatic joints, random masses, COMs, PD inertias, symmetric PSD added-mass matrices, volumes,
centres of buoyancy, cylinders, tool offsets, gravity directions. The oracle builds 4x4
transforms per sample, M = sum Jb^T (S + MA) Jb, C qd from complex-step derivatives of M, G from
the gradient of the potential energy; it shares no code with the library's recursion.
"""
import numpy as np
import oracles
import pytest

from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.model.evaluation import evaluate

RTOL = 1e-9
TYPES = {
    'RPRP': ['revolute', 'prismatic', 'revolute', 'prismatic'],
    'PRRPR': ['prismatic', 'revolute', 'revolute', 'prismatic', 'revolute'],
    'RRRRRR': ['revolute'] * 6,
    'PPP': ['prismatic'] * 3,
}


def _compare(arm, q, qd, current=None):
    """All model terms of one batch against the oracle, sample by sample."""
    current = np.broadcast_to(arm.current if current is None else current, (len(q), 3))
    result = evaluate(arm, q, qd, current=current)
    for k in range(len(q)):
        assert oracles.relative_error(result.ee_position[k], oracles.tool_point(arm, q[k])) < RTOL
        assert oracles.relative_error(result.J[k], oracles.tool_jacobian(arm, q[k])) < RTOL
        assert oracles.relative_error(result.Jdot_qd[k],
                                      oracles.tool_jdot_qd(arm, q[k], qd[k])) < RTOL
        for medium, water in (('water', True), ('air', False)):
            terms = result.media[medium]
            density = arm.fluid_density if water else 0.0
            mass = oracles.mass_matrix(arm, q[k], water)
            assert oracles.relative_error(terms.M[k], mass) < RTOL, medium
            # natural scales where a term is ~0 (e.g. C of a single joint): M qd (qd + c / 1 m)
            # (the current enters through the twists relative to the water), m g
            rate = np.abs(qd[k]).max()
            speed2 = np.abs(mass).max() * (rate * (rate + np.linalg.norm(current[k])) + 1e-300)
            weight = sum(j.link.mass for j in arm.joints) * np.linalg.norm(arm.gravity)
            # The water flows past the still base: nu_0 = [-current; 0] (MODEL.md section 7).
            base_twist = np.concatenate([-current[k], np.zeros(3)])
            expected = oracles.moving_base_coriolis(arm, q[k], qd[k], base_twist, np.zeros(6),
                                                    water)
            assert oracles.relative_error(terms.C[k], expected, 1e-6 * speed2) < RTOL, medium
            assert oracles.relative_error(terms.G[k], oracles.gravity_torques(arm, q[k], density),
                                          1e-6 * weight) < RTOL, medium
            drag = oracles.drag_torques(arm, q[k], qd[k], current[k], density) if water \
                else np.zeros(arm.dof)
            assert oracles.relative_error(terms.D[k], drag) < RTOL, medium
            np.testing.assert_allclose(terms.bias[k], terms.C[k] + terms.D[k] + terms.G[k],
                                       rtol=1e-14, atol=1e-14 * np.abs(terms.bias[k]).max())


@pytest.mark.parametrize('label', sorted(TYPES))
def test_random_spatial_arms_match_lagrange_euler(label):
    rng = np.random.default_rng(sum(map(ord, label)))
    arm = oracles.random_arm(rng, types=TYPES[label])
    q = rng.uniform(-2.0, 2.0, (3, arm.dof))
    qd = rng.uniform(-1.5, 1.5, (3, arm.dof))
    _compare(arm, q, qd)


@pytest.mark.parametrize('kind', ['revolute', 'prismatic'])
def test_single_joint_arms_match_lagrange_euler(kind):
    rng = np.random.default_rng(len(kind))
    arm = oracles.random_arm(rng, types=[kind])
    _compare(arm, rng.uniform(-2, 2, (3, 1)), rng.uniform(-1, 1, (3, 1)))


def test_random_dh_arm_matches_lagrange_euler():
    """Pure D-H (all axes z) placements, as the arm files produce."""
    rng = np.random.default_rng(11)
    arm = oracles.random_arm(rng, n=5, general_axes=False)
    _compare(arm, rng.uniform(-3, 3, (3, 5)), rng.uniform(-2, 2, (3, 5)))


def test_rov_arm_file_matches_lagrange_euler():
    arm = load_arm(oracles.arm_path('rov_arm_6dof.yaml'))
    rng = np.random.default_rng(6)
    q = rng.uniform(-2.5, 2.5, (3, 6))
    qd = rng.uniform(-1.0, 1.0, (3, 6))
    _compare(arm, q, qd)
    _compare(arm, q, qd, current=[0.4, -0.3, 0.1])


def test_rov_arm_zero_pose_tool_point_from_its_file_comments():
    """The file's comment: tool at x = 1.02 m, z = 0.20 m at q = 0, straight along +x."""
    arm = load_arm(oracles.arm_path('rov_arm_6dof.yaml'))
    result = evaluate(arm, np.zeros(6), np.zeros(6))
    np.testing.assert_allclose(result.ee_position, [1.02, 0.0, 0.20], atol=1e-12)


def test_mass_matrix_is_symmetric_positive_definite_and_water_heavier():
    """M symmetric PD in both media; in water M - M_air = sum Jb^T MA Jb is PSD (MA PSD)."""
    rng = np.random.default_rng(3)
    arm = oracles.random_arm(rng, n=5)
    result = evaluate(arm, rng.uniform(-3, 3, (20, 5)), np.zeros((20, 5)))
    water, air = result.media['water'].M, result.media['air'].M
    np.testing.assert_allclose(water, np.swapaxes(water, 1, 2), rtol=0, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(air) > 0)
    assert np.all(np.linalg.eigvalsh(water - air) > -1e-12 * np.abs(water).max())


def test_coriolis_is_quadratic_in_qd_and_passive():
    """In still water C(q, qd) qd is homogeneous of degree 2 in qd, and qd^T (1/2 Mdot - C) qd
    = 0 with Mdot from the oracle (the skew-symmetry / energy identity)."""
    rng = np.random.default_rng(4)
    arm = oracles.random_arm(rng, n=4)
    q, qd = rng.uniform(-2, 2, 4), rng.uniform(-1, 1, 4)
    still = np.zeros(3)
    for medium, water in (('water', True), ('air', False)):
        base = evaluate(arm, q, qd, current=still).media[medium].C
        np.testing.assert_allclose(evaluate(arm, q, -2.5 * qd, current=still).media[medium].C,
                                   6.25 * base, rtol=1e-12)
        m_dot = oracles.mass_matrix_rate(arm, q, qd, water)
        assert abs(qd @ (0.5 * m_dot @ qd - base)) < 1e-12 * np.abs(m_dot @ qd).max() * \
            np.abs(qd).max()

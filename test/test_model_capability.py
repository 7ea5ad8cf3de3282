"""The exact acceleration capability (docs/model.md 4.5), the zonotope Z of tool accelerations
reachable within the torque box, against brute force.

Oracles (test/oracles.py): all 2^n corners of the torque box through Jdot qd + J M^-1 (tau - h)
(numpy.linalg.solve), built from the evaluation's J, M, h, Jdot qd and, for one random arm, from
the oracle's own Lagrange-Euler M, product-rule J and complex-step bias; their convex hull by
Qhull (scipy.spatial.ConvexHull: facet offsets = support values along the unit facet normals,
hull volume / area / length); the largest corner projection for support values; a linear
programme (HiGHS) for "some torque in the box holds the tool at zero acceleration"; numpy's SVD
of J for the direction a singular J loses.

Which implications between `guaranteed_acceleration` (g) and the scaled ellipsoid's `saturated`
flag are true: the scaled ellipsoid tests one particular torque, h_s = h - M J+ Jdot qd, the
least-joint-acceleration torque that holds the tool at zero acceleration. If it is inside the box
(not saturated) and J has full row rank, zero acceleration is an interior point of Z: g > 0. For
n = m that torque is the only one, so g > 0 <=> not saturated. For n > m other torques (moving
in J's null space) may hold zero acceleration when h_s does not: saturated with g > 0 happens
(shown below), so "g > 0 implies not saturated" is not asserted there. At a singular J, Z is
flat: g <= 0 even when not saturated.
"""
import dataclasses
import math

import numpy as np
import oracles
import pytest

from uwarm_manip import evaluate, load_arm
from uwarm_manip.model.evaluation import MEDIA

# Round-off relative to the zonotope's size sum_i |g_i| + |c| (observed: ~3e-15).
RTOL = 1e-10
# |J qd| below this (m/s) has no braking direction (docs/model.md 4.5).
STILL = 1e-9


def _arm(name):
    return load_arm(oracles.arm_path(name))


def _limits(arm):
    return np.array([j.effort_limit for j in arm.joints])


def _size(capability):
    """The zonotope's natural scale (m/s^2): sum_i |g_i| + |c|."""
    return float(np.linalg.norm(capability.generators, axis=1).sum()
                 + np.linalg.norm(capability.center))


def _full_rank(sample):
    return np.linalg.matrix_rank(sample.J, tol=1e-9 * np.linalg.norm(sample.J, 2)) \
        == sample.J.shape[0]


def _arm_id(value):
    """Test id of a random arm's joint count (n3) or task rows (xyz)."""
    return ''.join(value) if isinstance(value, tuple) else f'n{value}'


def _check_capability(sample, tau_max, dynamics=None):
    """Every capability field of one sample, both media, against the torque-box corners (from
    `dynamics[medium]` = (J, M, h, Jdot qd) when given, else from the sample's own), their hull,
    the LP on zero acceleration and the true implication between `saturated` and g > 0."""
    for medium in MEDIA:
        terms, cap = sample.media[medium], sample.media[medium].capability
        jac, mass, bias, jdot_qd = (dynamics[medium] if dynamics else
                                    (sample.J, terms.M, terms.bias, sample.Jdot_qd))
        signs, corners = oracles.torque_box_corners(jac, mass, bias, jdot_qd, tau_max)
        size = _size(cap)
        tol = (1e-8 if dynamics else RTOL) * size
        generators = (jac @ np.linalg.inv(mass) * tau_max).T
        np.testing.assert_allclose(cap.generators, generators, rtol=0, atol=tol)
        np.testing.assert_allclose(cap.center, corners.mean(axis=0), rtol=0, atol=tol)
        np.testing.assert_allclose(corners, cap.center + signs @ cap.generators, rtol=0,
                                   atol=tol)
        _, offsets, measure, _ = oracles.corner_hull(corners)
        assert cap.guaranteed_acceleration == pytest.approx(offsets.min(), abs=tol), medium
        assert cap.volume == pytest.approx(measure, rel=1e-8 if dynamics else RTOL), medium
        speed = np.linalg.norm(sample.J @ sample.qd)
        if speed < STILL:
            assert cap.max_deceleration is None
        else:
            brake = corners @ (-(sample.J @ sample.qd) / speed)
            assert cap.max_deceleration == pytest.approx(brake.max(), abs=tol), medium
        # Zero acceleration inside Z (LP slack > 0) <=> g > 0, away from the boundary.
        if abs(cap.guaranteed_acceleration) > 1e-6 * size:
            slack = oracles.zero_acceleration_slack(jac, mass, bias, jdot_qd, tau_max)
            inside = slack is not None and slack > 0
            assert inside == (cap.guaranteed_acceleration > 0), (medium, slack)
        if not terms.scaled.saturated and _full_rank(sample):
            assert cap.guaranteed_acceleration > 0, medium


def _check_states(arm, q, qd):
    """Batch evaluation of the states, each sample checked; batch = single call."""
    batch = evaluate(arm, q, qd)
    tau_max = _limits(arm)
    for k in range(len(q)):
        sample = batch.sample(k)
        assert _full_rank(sample)
        _check_capability(sample, tau_max)
        single = evaluate(arm, q[k], qd[k])
        for medium in MEDIA:
            a, b = sample.media[medium].capability, single.media[medium].capability
            np.testing.assert_array_equal(a.generators, b.generators)
            assert a.guaranteed_acceleration == b.guaranteed_acceleration
            assert a.volume == b.volume and a.max_deceleration == b.max_deceleration
    return batch


@pytest.mark.parametrize('name', ['paper_2link.yaml', 'paper_2link_solid.yaml',
                                  'rov_arm_6dof.yaml'])
def test_bundled_arms_capability_is_the_torque_box_image(name):
    """Planar (m = n = 2) and spatial redundant (m = 3, n = 6) arms; the 6-joint arm also with a
    weak shoulder (25 N m), so that some states saturate in one medium or both."""
    arm = _arm(name)
    rng = np.random.default_rng(len(name))
    q, qd = rng.uniform(-3, 3, (8, arm.dof)), rng.uniform(-1.5, 1.5, (8, arm.dof))
    _check_states(arm, q, qd)
    if arm.dof == 6:
        weak = oracles.with_limits(arm, [60.0, 25.0, 60.0, 15.0, 15.0, 15.0])
        batch = _check_states(weak, q, qd)
        assert batch.media['water'].scaled.saturated.any()


@pytest.mark.parametrize('n, task', [
    (3, ('x', 'y', 'z')),            # spatial, square
    (5, ('x', 'y', 'z')),            # spatial, redundant
    (2, ('y', 'x')),                 # planar, square, rows swapped
    (4, ('x', 'z')),                 # planar, redundant
    (1, ('z',)),                     # one row, one joint: Z a segment
    (3, ('y',)),                     # one row, redundant
], ids=_arm_id)
def test_random_arms_capability_is_the_torque_box_image(n, task):
    rng = np.random.default_rng(7 * n + len(task))
    arm = dataclasses.replace(oracles.random_arm(rng, n=n), task_space=task)
    _check_states(arm, rng.uniform(-3, 3, (8, n)), rng.uniform(-1, 1, (8, n)))


def test_capability_from_the_oracle_dynamics():
    """One random spatial arm (R P R P, water current): the corners built from the oracle's
    Lagrange-Euler M, product-rule J, complex-step Jdot qd and C, potential-gradient G and
    quadrature drag, not from the evaluation's own terms."""
    rng = np.random.default_rng(41)
    arm = oracles.random_arm(rng, n=4)
    q, qd = rng.uniform(-2, 2, (2, 4)), rng.uniform(-1, 1, (2, 4))
    result = evaluate(arm, q, qd)
    base_twist = np.concatenate([-np.asarray(arm.current), np.zeros(3)])
    for k in range(2):
        jac = oracles.tool_jacobian(arm, q[k])
        jdot_qd = oracles.tool_jdot_qd(arm, q[k], qd[k])
        dynamics = {}
        for medium, water in (('water', True), ('air', False)):
            density = arm.fluid_density if water else 0.0
            bias = (oracles.moving_base_coriolis(arm, q[k], qd[k], base_twist, np.zeros(6), water)
                    + oracles.gravity_torques(arm, q[k], density))
            if water:
                bias = bias + oracles.drag_torques(arm, q[k], qd[k], arm.current)
            dynamics[medium] = (jac, oracles.mass_matrix(arm, q[k], water), bias, jdot_qd)
        _check_capability(result.sample(k), _limits(arm), dynamics)


def _unit_directions(m, count, rng):
    """`count` random unit vectors in R^m (+-1 for m = 1)."""
    u = rng.normal(size=(count, m))
    return u / np.linalg.norm(u, axis=1, keepdims=True)


def _sphere(m, count):
    """Dense unit vectors covering the unit sphere of R^m: a Fibonacci lattice (m = 3), equal
    angles (m = 2), the two ends (m = 1)."""
    if m == 1:
        return np.array([[-1.0], [1.0]])
    if m == 2:
        angle = np.linspace(0.0, 2.0 * np.pi, count, endpoint=False)
        return np.column_stack([np.cos(angle), np.sin(angle)])
    k = np.arange(count) + 0.5
    z = 1.0 - 2.0 * k / count
    angle = np.pi * (1.0 + 5.0 ** 0.5) * k
    r = np.sqrt(1.0 - z * z)
    return np.column_stack([r * np.cos(angle), r * np.sin(angle), z])


@pytest.mark.parametrize('case', ['rov_arm_6dof', 'paper_2link', 'random_planar_4',
                                  'random_row_3', 'random_spatial_3'])
def test_shifted_ellipsoid_lies_inside_the_zonotope(case):
    """Every boundary point c + axes^T diag(semi_axes) z (|z| = 1, sampled densely) of the shifted
    ellipsoid the library reports satisfies every facet inequality of the corners' hull, and
    h_E(u) = u.c + |A0^T u| <= h_Z(u) = max corner projection for many random unit u. For n = m
    the ellipsoid touches every facet (the image of the unit ball touches the image of the
    cube's facets): h_E = h_Z along the facet normals."""
    rng = np.random.default_rng(len(case))
    if case in ('rov_arm_6dof', 'paper_2link'):
        arm = _arm(case + '.yaml')
    else:
        n, task = {'random_planar_4': (4, ('x', 'y')), 'random_row_3': (3, ('z',)),
                   'random_spatial_3': (3, ('x', 'y', 'z'))}[case]
        arm = dataclasses.replace(oracles.random_arm(rng, n=n), task_space=task)
    tau_max, m = _limits(arm), len(arm.task_space)
    batch = evaluate(arm, rng.uniform(-3, 3, (4, arm.dof)), rng.uniform(-1, 1, (4, arm.dof)))
    for k in range(4):
        sample = batch.sample(k)
        for medium in MEDIA:
            terms = sample.media[medium]
            ellipsoid, size = terms.shifted, _size(terms.capability)
            _, corners = oracles.torque_box_corners(sample.J, terms.M, terms.bias,
                                                    sample.Jdot_qd, tau_max)
            boundary = ellipsoid.center + (_sphere(m, 4000) * ellipsoid.semi_axes) @ \
                ellipsoid.axes
            normals, offsets, _, _ = oracles.corner_hull(corners)
            assert np.max(boundary @ normals.T - offsets) <= RTOL * size
            a0 = sample.J @ np.linalg.inv(terms.M) * tau_max
            u = _unit_directions(m, 2000, rng)
            support_e = u @ ellipsoid.center + np.linalg.norm(u @ a0, axis=1)
            support_z = np.max(u @ corners.T, axis=1)
            assert np.all(support_e <= support_z + RTOL * size)
            if arm.dof == m:
                touching = normals @ ellipsoid.center + np.linalg.norm(normals @ a0, axis=1)
                np.testing.assert_allclose(touching, offsets, rtol=0, atol=1e-9 * size)


def test_square_arm_guaranteed_positive_exactly_when_not_saturated():
    """n = m: h_s is the only torque that holds zero acceleration, so the two tests agree (the
    paper's arm and a random 3-joint spatial arm, limits lowered to get both outcomes)."""
    rng = np.random.default_rng(3)
    random3 = oracles.random_arm(rng, n=3)
    cases = [(oracles.with_limits(_arm('paper_2link.yaml'), [1500.0, 400.0]), 60),
             (oracles.with_limits(random3, 0.3 * _limits(random3)), 60)]
    for arm, count in cases:
        batch = evaluate(arm, rng.uniform(-3, 3, (count, arm.dof)),
                         rng.uniform(-1.5, 1.5, (count, arm.dof)))
        for medium in MEDIA:
            cap, scaled = batch.media[medium].capability, batch.media[medium].scaled
            clear = np.abs(cap.guaranteed_acceleration) > 1e-6 * np.abs(cap.generators).sum((1, 2))
            assert 0 < scaled.saturated[clear].sum() < clear.sum()      # both outcomes occur
            np.testing.assert_array_equal((cap.guaranteed_acceleration > 0)[clear],
                                          ~scaled.saturated[clear])


def test_redundant_arm_saturated_yet_holding_zero_acceleration():
    """n > m: the direction that can differ. The scaled ellipsoid is saturated (h_s needs more
    than a limit), yet another torque inside the box holds the tool at zero acceleration (LP)
    and the guaranteed acceleration is positive: 'g > 0 implies not saturated' is false here."""
    rng = np.random.default_rng(12)
    arm = oracles.random_arm(rng, n=5)
    tau_max = _limits(arm)
    batch = evaluate(arm, rng.uniform(-3, 3, (40, 5)), rng.uniform(-1, 1, (40, 5)))
    found = 0
    for k in range(40):
        sample = batch.sample(k)
        for medium in MEDIA:
            terms = sample.media[medium]
            if terms.scaled.saturated and terms.capability.guaranteed_acceleration > 0:
                assert terms.scaled.torque_margin.min() <= 0.0
                slack = oracles.zero_acceleration_slack(sample.J, terms.M, terms.bias,
                                                        sample.Jdot_qd, tau_max)
                assert slack > 0
                _check_capability(sample, tau_max)
                found += 1
    assert found >= 3


def test_paper_arm_holds_in_water_what_it_cannot_hold_in_air():
    """Link 2 horizontal at rest (q = [-0.6, 0.6]) with a 300 N m elbow: holding it takes
    0.5 (m - rho V) g l = 262 N m in water, 416 N m in air. Air: saturated, zero acceleration
    outside Z (g < 0, the LP finds no torque); water: g > 0."""
    arm = oracles.with_limits(_arm('paper_2link.yaml'), [5000.0, 300.0])
    sample = evaluate(arm, [-0.6, 0.6], [0.0, 0.0])
    water, air = sample.media['water'], sample.media['air']
    assert air.scaled.saturated and not water.scaled.saturated
    assert air.capability.guaranteed_acceleration < 0 < water.capability.guaranteed_acceleration
    slack = oracles.zero_acceleration_slack(sample.J, air.M, air.bias, sample.Jdot_qd,
                                            _limits(arm))
    assert slack < 0
    _check_capability(sample, _limits(arm))


def test_paper_arm_water_capability_is_the_air_one_rescaled():
    """The paper's arm: added mass 10 % of each link's inertia, no armature, so M_water =
    1.1 M_air: water generators = air / 1.1, volume = air / 1.1^2. At rest the bias is G only,
    and buoyancy leaves (2700 - 1000) / 2700 of the weight: c_water = c_air (17 / 27) / 1.1."""
    arm = _arm('paper_2link.yaml')
    rng = np.random.default_rng(2)
    batch = evaluate(arm, rng.uniform(-3, 3, (10, 2)), np.zeros((10, 2)))
    water, air = batch.media['water'].capability, batch.media['air'].capability
    np.testing.assert_allclose(water.generators, air.generators / 1.1, rtol=1e-12)
    np.testing.assert_allclose(water.volume, air.volume / 1.21, rtol=1e-12)
    np.testing.assert_allclose(water.center, air.center * (17.0 / 27.0) / 1.1, rtol=1e-12,
                               atol=1e-12 * np.abs(air.center).max())
    assert np.all(water.guaranteed_acceleration != air.guaranteed_acceleration)


def _wrist_centre_arm():
    """The 6-joint arm with the tool at the wrist centre (joints 4-6 do not move it)."""
    return dataclasses.replace(_arm('rov_arm_6dof.yaml'), tool=np.array([0.0, 0.0, -0.12]))


STRETCHED_ELBOW = math.atan2(0.35, 0.05) - math.pi / 2.0
SINGULAR = {
    # paper arm stretched (q2 = 0): J has rank 1
    'paper_stretched_moving': ('paper', [0.4, 0.0], [0.7, 0.7]),
    'paper_stretched_rest': ('paper', [0.4, 0.0], [0.0, 0.0]),
    'paper_stretched_rest_2': ('paper', [-1.3, 0.0], [0.0, 0.0]),
    # wrist centre at the stretched elbow: J (3 x 6) has rank 2
    'rov_stretched_elbow_moving': ('rov', [0.2, 0.5, STRETCHED_ELBOW, 0.4, 0.7, 0.1],
                                   [0.3, 0.3, 0.3, 0.3, 0.3, 0.3]),
    'rov_stretched_elbow_rest': ('rov', [0.2, 0.5, STRETCHED_ELBOW, 0.4, 0.7, 0.1], [0.0] * 6),
}


@pytest.mark.parametrize('case', sorted(SINGULAR))
def test_singular_pose_gives_a_flat_zonotope(case):
    """Rank-deficient J (the library's own verdict: kinematic measure exactly 0): Z is flat, so
    g <= 0 (docs/model.md 4.5: "0 or negative, never NaN") and equals -|n.c|, n the direction J
    loses (numpy SVD); the volume is ~0; nothing is NaN; max_deceleration still the corners'.
    Not saturated does not give g > 0 here."""
    kind, q, qd = SINGULAR[case]
    arm = _arm('paper_2link.yaml') if kind == 'paper' else _wrist_centre_arm()
    sample = evaluate(arm, q, qd)
    assert sample.kinematic_measure == 0.0
    left, _, _ = np.linalg.svd(sample.J)
    lost = left[:, -1]
    m = sample.J.shape[0]
    for medium in MEDIA:
        cap = sample.media[medium].capability
        size = _size(cap)
        for value in (cap.generators, cap.center, cap.guaranteed_acceleration, cap.volume):
            assert np.all(np.isfinite(value))
        assert cap.volume <= 1e-9 * size ** m
        assert cap.guaranteed_acceleration == pytest.approx(-abs(lost @ cap.center),
                                                            abs=1e-9 * size)
        assert cap.guaranteed_acceleration <= 0.0, (medium, cap.guaranteed_acceleration)
        _, corners = oracles.torque_box_corners(sample.J, sample.media[medium].M,
                                                sample.media[medium].bias, sample.Jdot_qd,
                                                _limits(arm))
        if np.any(qd):
            speed = np.linalg.norm(sample.J @ sample.qd)
            brake = corners @ (-(sample.J @ sample.qd) / speed)
            assert cap.max_deceleration == pytest.approx(brake.max(), abs=RTOL * size)
    assert not sample.media['water'].scaled.saturated


@pytest.mark.parametrize('n, task', [(2, ('x', 'y', 'z')), (1, ('x', 'y', 'z')), (1, ('x', 'z'))],
                         ids=_arm_id)
def test_fewer_joints_than_task_rows_give_a_flat_zonotope(n, task):
    """n < m: no m generators to span a volume (volume exactly 0) and g <= 0: -|n.c| with n the
    normal of the generators' plane (n = 2, m = 3; one generator in the plane, m = 2), or 0 when
    a single generator in space has no facet at all."""
    rng = np.random.default_rng(n + 3 * len(task))
    arm = dataclasses.replace(oracles.random_arm(rng, n=n), task_space=task)
    batch = evaluate(arm, rng.uniform(-3, 3, (5, n)), rng.uniform(-1, 1, (5, n)))
    for k in range(5):
        sample = batch.sample(k)
        for medium in MEDIA:
            cap = sample.media[medium].capability
            assert cap.volume == 0.0
            g = cap.guaranteed_acceleration
            assert np.isfinite(g) and g <= 0.0
            if n == len(task) - 1:
                normal = np.linalg.svd(cap.generators.T)[0][:, -1]
                assert g == pytest.approx(-abs(normal @ cap.center), abs=RTOL * _size(cap))
            else:
                assert g == 0.0


def test_still_tool_has_no_max_deceleration():
    """max_deceleration is None (one sample) / NaN (batch) exactly where |J qd| < 1e-9 m/s: at
    rest, at tool speeds of 0.5e-9 m/s (still) and 2e-9 m/s (moving), and for joint motion that
    does not move the tool (the wrist joints when the tool is at the wrist centre)."""
    arm = _wrist_centre_arm()
    q = np.array([0.3, -0.4, 0.6, 0.8, 0.5, -0.5])
    direction = np.array([0.2, -0.5, 0.4, 0.0, 0.0, 0.0])
    speed = np.linalg.norm(evaluate(arm, q, direction).J @ direction)
    qd = np.array([np.zeros(6), direction * 0.5e-9 / speed, direction * 2e-9 / speed, direction,
                   [0.0, 0.0, 0.0, 1.0, -1.0, 0.5]])
    batch = evaluate(arm, np.tile(q, (5, 1)), qd)
    tool_speed = np.linalg.norm(np.einsum('kij,kj->ki', batch.J, batch.qd), axis=1)
    still = tool_speed < STILL
    np.testing.assert_array_equal(still, [True, True, False, False, True])
    for medium in MEDIA:
        values = batch.media[medium].capability.max_deceleration
        np.testing.assert_array_equal(np.isnan(values), still)
    for k in range(5):
        single = evaluate(arm, q, qd[k])
        for medium in MEDIA:
            assert (single.media[medium].capability.max_deceleration is None) == still[k]
        _check_capability(batch.sample(k), _limits(arm))

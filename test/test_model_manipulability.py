"""Dynamic manipulability ellipsoids (docs/model.md section 4), saturation, singularities, neutral
buoyancy, batch = single, and the paper's qualitative claims (docs/model.md section 5).

Oracle: the definitions applied literally with numpy.linalg (inv, pinv, det) to the library's
J, Jdot qd, M, h (those are checked against independent oracles elsewhere), and to the oracle's
own M, G in the neutral-buoyancy and saturation cases.
"""
import dataclasses
import math

import numpy as np
import oracles
import pytest

from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.model.compiled import compiled_model
from uwarm_manip.model.errors import StateError
from uwarm_manip.model.evaluation import ELLIPSOIDS, MEDIA, evaluate

# A singular configuration's measure relative to a regular one's: the eigenvalues of J J^T resolve
# a zero singular value only to ~sqrt(eps) of the largest (see the elbow-singularity test).
SINGULAR_RTOL = 1e-6


def _arm(name):
    return load_arm(oracles.arm_path(name))


def _check_ellipsoid_shape(ellipsoid, a_matrix, measure_rtol=1e-9):
    """semi-axes (descending) and unit axes reproduce A A^T; measure = sqrt(det(A A^T))."""
    gram = a_matrix @ a_matrix.T
    axes, semi = ellipsoid.axes, ellipsoid.semi_axes
    np.testing.assert_allclose(axes @ axes.T, np.eye(len(semi)), atol=1e-12)
    assert np.all(np.diff(semi) <= 0) and np.all(semi >= 0)
    np.testing.assert_allclose(axes.T @ np.diag(semi ** 2) @ axes, gram, rtol=0,
                               atol=1e-11 * np.abs(gram).max())
    # a singular A has measure ~0: compare against sqrt(eps)-level round-off of its scale
    scale = np.linalg.norm(a_matrix, 2) ** len(semi)
    assert ellipsoid.measure == pytest.approx(oracles.gram_measure(a_matrix), rel=measure_rtol,
                                              abs=1e-7 * scale)


def _check_definitions(result, tau_max):
    jac_scale = np.linalg.norm(result.J, 2) ** result.J.shape[0]
    np.testing.assert_allclose(result.kinematic_measure, oracles.gram_measure(result.J),
                               rtol=1e-10, atol=1e-7 * jac_scale)
    for medium in MEDIA:
        terms = result.media[medium]
        ref = oracles.ellipsoid_matrices(result.J, terms.M, tau_max, terms.bias, result.Jdot_qd)
        _check_ellipsoid_shape(terms.inertia_only, ref['a0'])
        _check_ellipsoid_shape(terms.shifted, ref['a0'])
        assert terms.shifted.measure == terms.inertia_only.measure
        np.testing.assert_allclose(terms.inertia_only.center, 0.0)
        np.testing.assert_allclose(terms.inertia_only.torque_margin, tau_max)
        scale = np.abs(ref['shifted_center']).max()
        np.testing.assert_allclose(terms.shifted.center, ref['shifted_center'], rtol=0,
                                   atol=1e-11 * scale)
        np.testing.assert_allclose(terms.scaled.torque_margin, ref['margin'], rtol=0,
                                   atol=1e-11 * np.abs(tau_max).max())
        np.testing.assert_allclose(terms.scaled.center, ref['scaled_center'], rtol=0,
                                   atol=1e-11 * max(np.abs(result.Jdot_qd).max(), 1.0))
        assert not terms.inertia_only.saturated and not terms.shifted.saturated
        assert bool(terms.scaled.saturated) == (ref['a_s'] is None)
        if ref['a_s'] is None:
            assert terms.scaled.measure == 0.0
            np.testing.assert_array_equal(terms.scaled.semi_axes, 0.0)
        else:
            _check_ellipsoid_shape(terms.scaled, ref['a_s'])


@pytest.mark.parametrize('name', ['paper_2link.yaml', 'paper_2link_solid.yaml',
                                  'rov_arm_6dof.yaml'])
def test_ellipsoids_follow_the_definitions(name):
    arm = _arm(name)
    rng = np.random.default_rng(len(name))
    q = rng.uniform(-2.5, 2.5, (6, arm.dof))
    qd = rng.uniform(-1.5, 1.5, (6, arm.dof))
    result = evaluate(arm, q, qd)
    tau_max = np.array([j.effort_limit for j in arm.joints])
    for k in range(len(q)):
        _check_definitions(result.sample(k), tau_max)


def test_random_redundant_arm_follows_the_definitions():
    rng = np.random.default_rng(23)
    arm = oracles.random_arm(rng, n=5)
    result = evaluate(arm, rng.uniform(-2, 2, (4, 5)), rng.uniform(-1, 1, (4, 5)))
    tau_max = np.array([j.effort_limit for j in arm.joints])
    for k in range(4):
        sample = result.sample(k)
        _check_definitions(sample, tau_max)
        np.testing.assert_allclose(sample.media['water'].scaled.center, 0.0, atol=1e-12)


@pytest.mark.parametrize('task', [('z',), ('y', 'x'), ('x', 'z'), ('x', 'y', 'z')])
@pytest.mark.parametrize('types', [['prismatic'], ['revolute', 'prismatic'],
                                   ['revolute', 'revolute', 'prismatic', 'revolute']])
def test_task_space_selections_follow_the_definitions(task, types):
    """Any selection and order of task rows, including more rows than joints (J never has full
    row rank: measures 0, scaled centre (I - J J+) Jdot qd not zero)."""
    rng = np.random.default_rng(len(task) + 10 * len(types))
    arm = dataclasses.replace(oracles.random_arm(rng, types=types), task_space=task)
    q, qd = rng.uniform(-2, 2, (3, len(types))), rng.uniform(-1, 1, (3, len(types)))
    result = evaluate(arm, q, qd)
    rows = ['xyz'.index(axis) for axis in task]
    tau_max = np.array([j.effort_limit for j in arm.joints])
    for k in range(3):
        sample = result.sample(k)
        np.testing.assert_allclose(sample.J, oracles.tool_jacobian(arm, q[k])[rows], atol=1e-13)
        np.testing.assert_allclose(sample.Jdot_qd, oracles.tool_jdot_qd(arm, q[k], qd[k])[rows],
                                   atol=1e-13)
        _assert_all_finite(sample)
        _check_definitions(sample, tau_max)
        if len(task) > len(types):
            assert sample.kinematic_measure < SINGULAR_RTOL * np.linalg.norm(sample.J, 2) ** 3
            scaled = sample.media['air'].scaled
            assert scaled.measure < SINGULAR_RTOL * scaled.semi_axes[0] ** 3


def test_scaled_centre_is_zero_for_full_rank_jacobian():
    result = evaluate(_arm('paper_2link.yaml'), [0.3, 1.1], [0.7, -0.7])
    for medium in MEDIA:
        np.testing.assert_allclose(result.media[medium].scaled.center, 0.0, atol=1e-12)


def test_saturation_flags_per_medium():
    """Paper arm at rest with link 2 horizontal (q1 + q2 = 0, elbow bent): joint 2 holds
    0.5 (m - rho V) g = 262 N m in water and 416 N m in air. With a 300 N m limit only the air
    ellipsoid saturates."""
    arm = oracles.with_limits(_arm('paper_2link.yaml'), [5000.0, 300.0])
    q = [-0.6, 0.6]
    result = evaluate(arm, q, [0.0, 0.0])
    water, air = result.media['water'], result.media['air']
    g2_water = oracles.gravity_torques(arm, q, 1000.0)[1]
    g2_air = oracles.gravity_torques(arm, q, 0.0)[1]
    assert g2_water < 300.0 < g2_air
    assert air.scaled.saturated and not water.scaled.saturated
    assert air.scaled.measure == 0.0 and water.scaled.measure > 0.0
    np.testing.assert_array_equal(air.scaled.semi_axes, 0.0)
    assert np.all(np.isfinite(air.scaled.axes))
    assert air.scaled.torque_margin[1] == pytest.approx(300.0 - g2_air, rel=1e-12)
    assert air.scaled.torque_margin[1] <= 0.0 < water.scaled.torque_margin[1]
    assert air.inertia_only.measure > 0 and not air.inertia_only.saturated
    assert air.shifted.measure == air.inertia_only.measure


def test_saturation_exactly_at_the_limit_counts_as_saturated():
    """tau0 = 0 (the arm can just hold its bias) is degenerate: docs/model.md says tau0_i <= 0."""
    arm = _arm('paper_2link.yaml')
    g2_air = oracles.gravity_torques(arm, [-0.6, 0.6], 0.0)[1]
    exact = oracles.with_limits(arm, [5000.0, g2_air])
    result = evaluate(exact, [-0.6, 0.6], [0.0, 0.0])
    margin = result.media['air'].scaled.torque_margin[1]
    assert bool(result.media['air'].scaled.saturated) == (margin <= 0.0)
    assert abs(margin) < 1e-12 * g2_air


def test_stretched_2link_arm_is_singular_without_nan():
    """q2 = 0: J has rank 1, every measure is 0, the axes stay unit vectors, nothing is NaN."""
    arm = _arm('paper_2link.yaml')
    q = np.array([[0.4, 0.0], [-1.3, 0.0], [0.4, 0.9]])
    qd = np.array([[0.7, 0.7], [0.0, 0.0], [0.7, 0.7]])
    result = evaluate(arm, q, qd)
    regular = result.sample(2)
    for k in (0, 1):
        sample = result.sample(k)
        assert sample.kinematic_measure < SINGULAR_RTOL * regular.kinematic_measure
        _assert_all_finite(sample)
        for medium in MEDIA:
            terms = sample.media[medium]
            for kind in ELLIPSOIDS:
                ellipsoid = terms.ellipsoid(kind)
                reference = regular.media[medium].inertia_only.measure
                assert ellipsoid.measure < SINGULAR_RTOL * reference
                np.testing.assert_allclose(ellipsoid.axes @ ellipsoid.axes.T, np.eye(2),
                                           atol=1e-12)
            # J+ drops the singular direction: the scaled centre is the part of Jdot qd outside
            # the range of J (along the stretched arm), i.e. all of it here (centripetal).
            ref = oracles.ellipsoid_matrices(sample.J, terms.M,
                                             np.array([5000.0, 1500.0]), terms.bias,
                                             sample.Jdot_qd)
            np.testing.assert_allclose(terms.scaled.center, ref['scaled_center'], atol=1e-10)
            np.testing.assert_allclose(terms.scaled.torque_margin, ref['margin'], rtol=1e-10)
    np.testing.assert_allclose(result.sample(0).media['water'].scaled.center,
                               result.sample(0).Jdot_qd, atol=1e-12)


def _assert_all_finite(sample):
    arrays = [sample.ee_position, sample.J, sample.Jdot_qd, sample.kinematic_measure]
    for terms in sample.media.values():
        arrays += [terms.M, terms.C, terms.D, terms.G, terms.bias]
        for kind in ELLIPSOIDS:
            e = terms.ellipsoid(kind)
            arrays += [e.measure, e.semi_axes, e.axes, e.center, e.torque_margin]
    for array in arrays:
        assert np.all(np.isfinite(array))


def test_rov_arm_wrist_singularity_is_finite_and_follows_definitions():
    """q5 = 0 aligns the forearm-roll and wrist-roll axes (wrist singularity)."""
    arm = _arm('rov_arm_6dof.yaml')
    q = np.array([0.3, -0.4, 0.6, 0.8, 0.0, -0.5])
    result = evaluate(arm, q, np.full(6, 0.5))
    _assert_all_finite(result)
    _check_definitions(result, np.array([j.effort_limit for j in arm.joints]))


def test_rov_arm_wrist_centre_at_elbow_singularity_has_measure_zero():
    """With the tool point at the wrist centre (tool = -0.12 m along z6), joints 4-6 do not move
    it, and the stretched elbow tan(theta3) = d4 / a3 = 0.35 / 0.05 (theta3 = q3 + pi/2) puts
    the wrist centre at its farthest from the shoulder: J (3x6) has rank 2."""
    arm = dataclasses.replace(_arm('rov_arm_6dof.yaml'), tool=np.array([0.0, 0.0, -0.12]))
    q3 = math.atan2(0.35, 0.05) - math.pi / 2.0
    q = np.array([[0.2, 0.5, q3, 0.4, 0.7, 0.1], [0.2, 0.5, q3 + 0.5, 0.4, 0.7, 0.1]])
    result = evaluate(arm, q, np.full((2, 6), 0.3))
    singular, regular = result.sample(0), result.sample(1)
    np.testing.assert_allclose(singular.J[:, 3:], 0.0, atol=1e-15)
    assert np.linalg.matrix_rank(singular.J, tol=1e-9) == 2
    # The library takes measures from the eigenvalues of J J^T (A A^T): the round-off of a zero
    # eigenvalue is ~eps of the largest, so a singular measure comes out ~sqrt(eps) ~ 1e-8
    # relative, not 1e-16 (an SVD of J would give ~eps). 1e-6 is that resolution with margin.
    assert singular.kinematic_measure < SINGULAR_RTOL * regular.kinematic_measure
    _assert_all_finite(singular)
    for medium in MEDIA:
        for kind in ELLIPSOIDS:
            ellipsoid = singular.media[medium].ellipsoid(kind)
            assert ellipsoid.measure < SINGULAR_RTOL * regular.media[medium].inertia_only.measure
            np.testing.assert_allclose(ellipsoid.axes @ ellipsoid.axes.T, np.eye(3), atol=1e-12)


def test_neutral_buoyancy_gives_zero_gravity_torque():
    """rho V = m and COB = COM on every link: G = 0 in water (not in air), to round-off."""
    rng = np.random.default_rng(9)
    arm = oracles.random_arm(rng, n=5, density=1025.0)
    neutral = dataclasses.replace(arm, joints=tuple(
        dataclasses.replace(j, link=dataclasses.replace(j.link, volume=j.link.mass / 1025.0,
                                                        cob=j.link.com))
        for j in arm.joints))
    q = rng.uniform(-3, 3, (10, 5))
    result = evaluate(neutral, q, np.zeros((10, 5)))
    air = result.media['air'].G
    assert np.abs(air).max() > 1.0
    np.testing.assert_allclose(result.media['water'].G, 0.0, atol=1e-13 * np.abs(air).max())
    for k in range(3):
        np.testing.assert_allclose(air[k], oracles.gravity_torques(neutral, q[k], 0.0), rtol=1e-12)


def test_buoyancy_at_a_separate_centre_gives_a_pure_couple():
    """rho V = m but COB above the COM: no net force, so G does not depend on where the link is,
    only on its orientation; for the paper arm with link 1 neutral and COB = COM G1 matches
    eq. (33) with link 1's net weight zero."""
    arm = _arm('paper_2link.yaml')
    link1 = arm.joints[0].link
    neutral1 = dataclasses.replace(arm.joints[0], link=dataclasses.replace(
        link1, volume=link1.mass / 1000.0))
    arm = dataclasses.replace(arm, joints=(neutral1,) + arm.joints[1:])
    q = np.array([0.7, -0.4])
    g = evaluate(arm, q, [0.0, 0.0]).media['water'].G
    net2 = (arm.joints[1].link.mass - 1000.0 * arm.joints[1].link.volume) * 9.81
    c1, c12 = math.cos(q[0]), math.cos(q[0] + q[1])
    np.testing.assert_allclose(g, [net2 * (c1 + 0.5 * c12), net2 * 0.5 * c12], rtol=1e-13)


def test_batch_equals_single_calls():
    arm = _arm('rov_arm_6dof.yaml')
    rng = np.random.default_rng(77)
    q = rng.uniform(-2, 2, (7, 6))
    qd = rng.uniform(-1, 1, (7, 6))
    current = rng.uniform(-0.5, 0.5, (7, 3))
    batch = evaluate(arm, q, qd, current=current)
    assert batch.q.shape == (7, 6)
    for k in range(7):
        single = evaluate(arm, q[k], qd[k], current=current[k])
        picked = batch.sample(k)
        for name in ('ee_position', 'J', 'Jdot_qd', 'kinematic_measure', 'q', 'qd', 'current'):
            np.testing.assert_allclose(getattr(picked, name), getattr(single, name), rtol=1e-13,
                                       atol=1e-15)
        for medium in MEDIA:
            a, b = picked.media[medium], single.media[medium]
            for term in ('M', 'C', 'D', 'G', 'bias'):
                np.testing.assert_allclose(getattr(a, term), getattr(b, term), rtol=1e-13,
                                           atol=1e-13 * np.abs(getattr(b, term)).max())
            for kind in ELLIPSOIDS:
                ea, eb = a.ellipsoid(kind), b.ellipsoid(kind)
                np.testing.assert_allclose(ea.measure, eb.measure, rtol=1e-12)
                np.testing.assert_allclose(ea.semi_axes, eb.semi_axes, rtol=1e-12)
                np.testing.assert_allclose(np.abs(np.sum(ea.axes * eb.axes, -1)), 1.0, atol=1e-9)
                np.testing.assert_allclose(ea.center, eb.center, rtol=1e-12, atol=1e-13)
                np.testing.assert_allclose(ea.torque_margin, eb.torque_margin, rtol=1e-12)
                assert ea.saturated == eb.saturated


def _assert_same_ellipsoids(batch_sample, single, semi_rtol=1e-9):
    for medium in MEDIA:
        for kind in ELLIPSOIDS:
            ea = batch_sample.media[medium].ellipsoid(kind)
            eb = single.media[medium].ellipsoid(kind)
            scale = max(eb.semi_axes[0], 1e-300)
            np.testing.assert_allclose(ea.semi_axes, eb.semi_axes, rtol=semi_rtol,
                                       atol=1e-7 * scale)
            np.testing.assert_allclose(ea.measure, eb.measure, rtol=semi_rtol,
                                       atol=1e-7 * scale ** len(eb.semi_axes))
            distinct = np.abs(np.diff(eb.semi_axes)) > 1e-6 * scale
            for k in range(len(eb.semi_axes)):       # directions of distinct semi-axes, up to sign
                if (k == 0 or distinct[k - 1]) and (k == len(distinct) or distinct[k]):
                    assert abs(ea.axes[k] @ eb.axes[k]) == pytest.approx(1.0, abs=1e-8)
            centre_scale = max(1.0, np.abs(single.Jdot_qd).max(), np.abs(eb.center).max())
            np.testing.assert_allclose(ea.center, eb.center, rtol=0, atol=1e-11 * centre_scale)
            assert ea.saturated == eb.saturated


def test_large_6dof_batch_follows_definitions_and_equals_single_calls():
    """Large stacks of 3x3 Gram matrices may be decomposed differently from single samples (a
    closed form instead of LAPACK): a 300-sample batch of the 6-joint arm, with singular
    (wrist centre at the stretched elbow) and saturating samples mixed in, against the
    definitions and against single calls."""
    arm = dataclasses.replace(_arm('rov_arm_6dof.yaml'), tool=np.array([0.0, 0.0, -0.12]))
    arm = oracles.with_limits(arm, [60.0, 25.0, 60.0, 15.0, 15.0, 15.0])
    rng = np.random.default_rng(300)
    q = rng.uniform(-2.5, 2.5, (300, 6))
    qd = rng.uniform(-1.5, 1.5, (300, 6))
    singular = np.arange(7, 300, 50)
    q[singular, 2] = math.atan2(0.35, 0.05) - math.pi / 2.0
    batch = evaluate(arm, q, qd)
    tau_max = np.array([j.effort_limit for j in arm.joints])
    saturated = batch.media['water'].scaled.saturated
    assert 0 < saturated.sum() < 300                   # both kinds are in the batch
    for k in sorted(set(range(0, 300, 23)) | set(singular) | set(np.flatnonzero(saturated)[:3])):
        sample = batch.sample(k)
        _assert_all_finite(sample)
        single = evaluate(arm, q[k], qd[k])
        _assert_same_ellipsoids(sample, single)
        if k in singular:
            assert sample.kinematic_measure == 0.0 or \
                sample.kinematic_measure < SINGULAR_RTOL * np.linalg.norm(sample.J, 2) ** 3
        else:
            _check_definitions(sample, tau_max)


def test_large_batch_equals_single_calls_across_internal_chunks():
    """Large batches may be evaluated in pieces: samples on both sides of any piece boundary
    (every index of a 1100-sample batch is checked against the oracle-free single call)."""
    arm = _arm('paper_2link.yaml')
    rng = np.random.default_rng(78)
    q = rng.uniform(-3, 3, (1100, 2))
    qd = rng.uniform(-1, 1, (1100, 2))
    batch = evaluate(arm, q, qd)
    assert batch.q.shape == (1100, 2)
    assert batch.media['water'].scaled.measure.shape == (1100,)
    for k in (0, 255, 256, 511, 512, 513, 1023, 1024, 1099):
        single = evaluate(arm, q[k], qd[k])
        np.testing.assert_allclose(batch.media['water'].M[k], single.media['water'].M, rtol=1e-13)
        np.testing.assert_allclose(batch.media['water'].D[k], single.media['water'].D, rtol=1e-13)
        np.testing.assert_allclose(batch.media['air'].scaled.measure[k],
                                   single.media['air'].scaled.measure, rtol=1e-12)
        np.testing.assert_allclose(batch.J[k], single.J, rtol=1e-13, atol=1e-15)
    for k in range(0, 1100, 37):
        tip, jac, _ = oracles.planar_2link_kinematics(q[k], qd[k])
        np.testing.assert_allclose(batch.J[k], jac, atol=1e-14)


def test_single_sample_has_no_batch_axis_and_bad_shapes_raise():
    arm = _arm('paper_2link.yaml')
    single = evaluate(arm, [0.1, 0.2], [0.0, 0.0])
    assert single.q.shape == (2,) and single.J.shape == (2, 2)
    assert single.media['water'].scaled.semi_axes.shape == (2,)
    for q, qd in (([0.1, 0.2, 0.3], [0.0, 0.0]), ([0.1, 0.2], [0.0]),
                  ([[0.1, 0.2]] * 3, [[0.0, 0.0]] * 2), ([np.nan, 0.2], [0.0, 0.0])):
        with pytest.raises(ValueError):
            evaluate(arm, q, qd)
    with pytest.raises(ValueError):
        evaluate(arm, [0.1, 0.2], [0.0, 0.0], drag='quadratic')


def test_arm_model_input_and_sub_batches():
    """evaluate accepts the CompiledModel as well as the Arm; sample(slice) gives a sub-batch."""
    arm = _arm('rov_arm_6dof.yaml')
    rng = np.random.default_rng(4)
    q, qd = rng.uniform(-1, 1, (5, 6)), rng.uniform(-1, 1, (5, 6))
    from_arm, from_model = evaluate(arm, q, qd), evaluate(compiled_model(arm), q, qd)
    np.testing.assert_array_equal(from_arm.media['water'].bias, from_model.media['water'].bias)
    part = from_arm.sample(slice(1, 4))
    assert part.q.shape == (3, 6) and part.media['air'].scaled.axes.shape == (3, 3, 3)
    np.testing.assert_array_equal(part.media['air'].M, from_arm.media['air'].M[1:4])
    with pytest.raises(TypeError):
        evaluate('rov_arm_6dof.yaml', q, qd)


def test_single_q_with_batched_qd_or_current_loses_no_sample():
    """A single q (n,) with N velocities or currents must not silently return only the first
    sample: it is a StateError that says how to give q; q as (N, n) gives all N."""
    arm = _arm('paper_2link.yaml')
    batch_qd = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, -1.0]])
    for kwargs in ({'qd': batch_qd}, {'qd': [0.5, 0.5], 'current': np.eye(3)}):
        with pytest.raises(StateError, match=r'q is one sample but another input has 3 '
                                             r'samples: give q as \(N, n\)'):
            evaluate(arm, [0.1, 0.2], **kwargs)
        assert evaluate(arm, np.tile([0.1, 0.2], (3, 1)), **kwargs).q.shape == (3, 2)


# --------------------------------------------------------------------------- paper claims
X_SWEEP = np.arange(0.2, 1.81, 0.2)


def _sweep(arm, qd):
    q2 = 2.0 * np.arccos(X_SWEEP / 2.0)
    q = np.stack([-q2 / 2.0, q2], 1)
    return evaluate(arm, q, np.broadcast_to(np.asarray(qd, float), q.shape))


@pytest.fixture(scope='module', params=['paper_2link.yaml', 'paper_2link_solid.yaml'])
def paper_arm(request):
    return _arm(request.param)


def test_fig3_water_ellipse_inside_air_ellipse(paper_arm):
    weightless = dataclasses.replace(paper_arm, gravity=np.zeros(3))
    result = _sweep(weightless, [0.0, 0.0])
    for k in range(len(X_SWEEP)):
        sample = result.sample(k)
        grams = {}
        for medium in MEDIA:
            e = sample.media[medium].inertia_only
            grams[medium] = e.axes.T @ np.diag(e.semi_axes ** 2) @ e.axes
        assert np.linalg.eigvalsh(grams['air'] - grams['water']).min() > 0
        water, air = (sample.media[m].inertia_only.measure for m in ('water', 'air'))
        assert water < air


def test_fig4_fig5_gravity_scaled_and_shifted(paper_arm):
    fig3 = _sweep(dataclasses.replace(paper_arm, gravity=np.zeros(3)), [0.0, 0.0])
    result = _sweep(paper_arm, [0.0, 0.0])
    w3, a3 = fig3.media['water'].inertia_only.measure, fig3.media['air'].inertia_only.measure
    w4, a4 = result.media['water'].scaled.measure, result.media['air'].scaled.measure
    assert np.all(w4 < w3) and np.all(a4 < a3)
    assert np.all(np.abs(a4 - w4) < np.abs(a3 - w3))
    beyond = X_SWEEP >= 0.8 - 1e-9
    assert np.all(np.diff(w4[beyond]) < 0) and np.all(np.diff(a4[beyond]) < 0)
    for medium, fig3_measure in (('water', w3), ('air', a3)):
        np.testing.assert_allclose(result.media[medium].shifted.measure, fig3_measure, rtol=1e-12)
    y_water = result.media['water'].shifted.center[:, 1]
    y_air = result.media['air'].shifted.center[:, 1]
    assert np.all(y_water < 0) and np.all(y_air < 0)
    assert np.all(np.linalg.norm(result.media['water'].shifted.center, axis=1)
                  < np.linalg.norm(result.media['air'].shifted.center, axis=1))


def test_fig6_fig8_fig10_velocity_cases(paper_arm):
    plus, minus = _sweep(paper_arm, [0.7, 0.7]), _sweep(paper_arm, [-0.7, -0.7])
    cross = _sweep(paper_arm, [0.7, -0.7])
    np.testing.assert_allclose(plus.media['air'].scaled.measure,
                               minus.media['air'].scaled.measure, rtol=1e-12)
    assert np.all(np.abs(plus.media['water'].scaled.measure
                         - minus.media['water'].scaled.measure) > 1e-6)
    assert np.all(cross.media['air'].scaled.measure > plus.media['air'].scaled.measure)
    no_drag = dataclasses.replace(paper_arm, joints=tuple(
        dataclasses.replace(j, link=dataclasses.replace(j.link, cylinders=()))
        for j in paper_arm.joints))
    plus_dry, minus_dry = _sweep(no_drag, [0.7, 0.7]), _sweep(no_drag, [-0.7, -0.7])
    from_04, from_06 = X_SWEEP >= 0.4 - 1e-9, X_SWEEP >= 0.6 - 1e-9
    assert np.all(plus.media['water'].scaled.measure[from_04]
                  < plus_dry.media['water'].scaled.measure[from_04])
    assert np.all(minus.media['water'].scaled.measure[from_06]
                  > minus_dry.media['water'].scaled.measure[from_06])

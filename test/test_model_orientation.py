"""Orientation rows (docs/model.md, "Orientation rows"; MODEL.md section 8): task spaces that
select rows of the tool's 6 x n geometric Jacobian [J_v; J_w], against independent oracles.

Oracles:
- the angular rows of J: the tool rotation's rate, w = vee(Rdot R^T), with Rdot = dR/dq_j by one
  complex step of the oracle's product-rule link transforms (test/oracles.py); and Pinocchio's
  frame Jacobian (LOCAL_WORLD_ALIGNED) of the tip link on the bundled URDF arms;
- Jdot qd: (d/dt J) qd by a complex step of the oracle's 6-row Jacobian along qd, and central
  differences of it; Pinocchio's frame acceleration at qdd = 0 for its angular part;
- the ellipsoids over mixed rows: numpy's SVD of J M^-1 diag(tau) (oracles.ellipsoid_matrices);
- the capability figures: the 2^n corners of the torque box, their convex hull by Qhull (facet
  normals and offsets, volume, support function = the largest corner projection) and linear
  programmes (HiGHS): the largest t with t u in Z for directions u of the linear (angular)
  subspace, the other rows at zero.
Redundant arms (7 joints, 6 rows) and rank-deficient ones (the Alpha 5's 4 joints asked for 6
rows): measures 0, guaranteed figures <= 0, never NaN (MODEL.md 4.6).
"""
import dataclasses

import numpy as np
import oracles
import pytest
from scipy.optimize import linprog
from test_real_arms import ALPHA5, ALPHA5_HYDRO, OBERON7, OBERON7_HYDRO

from uwarm_manip import evaluate, load_arm
from uwarm_manip.description.arm import angular_rows, task_rows
from uwarm_manip.description.urdf import load_urdf_arm
from uwarm_manip.model.evaluation import MEDIA

SIX = ('x', 'y', 'z', 'rx', 'ry', 'rz')
STEP = 1e-30              # complex step
TOL = 1e-12


def _quiet(line):
    pass


def _vee(skew):
    return np.array([skew[2, 1], skew[0, 2], skew[1, 0]])


def oracle_jacobian6(arm, q):
    """(6, n) [J_v; J_w] of the tool point and the last link (base frame) from the oracle's
    product-rule transforms: J_v from dT/dq applied to the tool point, J_w = vee(dR/dq_j R^T)
    (complex-safe)."""
    poses, d_poses = oracles.link_transforms(arm, q)
    linear = oracles.point_jacobian(d_poses[-1], arm.tool)
    rotation = poses[-1][:3, :3]
    angular = np.array([_vee(d_poses[-1, j, :3, :3] @ rotation.T) for j in range(arm.dof)]).T
    return np.vstack([linear, angular])


def rotation_rate_by_complex_step(arm, q, qd):
    """w = vee(Rdot R^T) of the last link, Rdot = dR/dt along qd by one complex step."""
    poses, _ = oracles.link_transforms(arm, np.asarray(q) + 1j * STEP * np.asarray(qd))
    rotation = poses[-1][:3, :3]
    rate = np.imag(rotation) / STEP
    return _vee(rate @ np.real(rotation).T)


def oracle_jdot_qd6(arm, q, qd):
    """(d/dt J6) qd by one complex step of the oracle's J6 along qd."""
    jac = oracle_jacobian6(arm, np.asarray(q) + 1j * STEP * np.asarray(qd))
    return (np.imag(jac) / STEP) @ qd


def _random(seed, n, task):
    rng = np.random.default_rng(seed)
    arm = dataclasses.replace(oracles.random_arm(rng, n=n), task_space=task)
    return arm, rng


# ----------------------------------------------------------------------------- J and Jdot qd
@pytest.mark.parametrize('task', [SIX, ('rz', 'x', 'ry'), ('ry',), ('x', 'rx', 'y', 'rz')],
                         ids=lambda t: '-'.join(t))
@pytest.mark.parametrize('n', [3, 6, 7])
def test_rows_of_the_geometric_jacobian_and_its_rate(n, task):
    arm, rng = _random(10 + n, n, task)
    rows = task_rows(task)
    for _ in range(4):
        q, qd = rng.uniform(-2, 2, n), rng.uniform(-1.5, 1.5, n)
        result = evaluate(arm, q, qd)
        jac6 = oracle_jacobian6(arm, q)
        np.testing.assert_allclose(result.J, jac6[rows], rtol=0, atol=TOL * np.abs(jac6).max())
        # the angular velocity the rows give is the tool rotation's rate vee(Rdot R^T)
        omega = rotation_rate_by_complex_step(arm, q, qd)
        np.testing.assert_allclose(jac6[3:] @ qd, omega, rtol=0,
                                   atol=1e-12 * (1 + abs(omega).max()))
        jdot = oracle_jdot_qd6(arm, q, qd)
        np.testing.assert_allclose(result.Jdot_qd, jdot[rows], rtol=0,
                                   atol=1e-11 * (1 + np.abs(jdot).max()))
        # central differences of J6 qd along qd, as a second formulation of the rate
        h = 1e-5
        central = ((oracle_jacobian6(arm, q + h * qd) - oracle_jacobian6(arm, q - h * qd))
                   / (2 * h)) @ qd
        np.testing.assert_allclose(result.Jdot_qd, central[rows], rtol=0,
                                   atol=1e-7 * (1 + np.abs(central).max()))


def test_translational_rows_are_the_same_bits_in_a_six_row_task():
    arm = load_arm(oracles.arm_path('rov_arm_6dof.yaml'))
    six = dataclasses.replace(arm, task_space=SIX)
    rng = np.random.default_rng(3)
    q, qd = rng.uniform(-2, 2, (20, 6)), rng.uniform(-1, 1, (20, 6))
    three, full = evaluate(arm, q, qd), evaluate(six, q, qd)
    np.testing.assert_array_equal(full.J[:, :3], three.J)
    np.testing.assert_array_equal(full.Jdot_qd[:, :3], three.Jdot_qd)
    for medium in MEDIA:
        a, b = full.media[medium], three.media[medium]
        np.testing.assert_array_equal(a.bias, b.bias)
        np.testing.assert_array_equal(a.capability.generators[:, :, :3], b.capability.generators)
        # braking of the tool point with the angular rows free = the 3-row zonotope's support
        np.testing.assert_allclose(a.capability.max_deceleration, b.capability.max_deceleration,
                                   rtol=1e-12)
        assert np.isnan(b.capability.guaranteed_angular_acceleration).all()
        assert np.isnan(b.capability.max_angular_deceleration).all()


# ----------------------------------------------------------------------------- Pinocchio
pin = pytest.importorskip('pinocchio')


@pytest.mark.parametrize('which', ['oberon7', 'alpha5', 'bravo7'])
def test_angular_rows_against_pinocchio_frame_jacobian(which):
    import copy

    from test_real_arms import BRAVO7, BRAVO_HYDRO
    from test_urdf_pinocchio import PinocchioArm

    from uwarm_manip.description.hydro_file import hydrodynamics_from_dict, load_hydrodynamics
    from uwarm_manip.description.urdf import arm_from_urdf
    from uwarm_manip.description.urdf_reader import read_urdf
    if which == 'bravo7':
        path = BRAVO7
        hydro = hydrodynamics_from_dict(copy.deepcopy(BRAVO_HYDRO), 'b.yaml',
                                        default_name='bravo7')
    else:
        path, hydro_path = ((OBERON7, OBERON7_HYDRO) if which == 'oberon7'
                            else (ALPHA5, ALPHA5_HYDRO))
        hydro = load_hydrodynamics(hydro_path)
    robot = read_urdf(path, warn=_quiet)
    arm = arm_from_urdf(robot, hydro, warn=_quiet)
    arm = dataclasses.replace(arm, task_space=('rx', 'ry', 'rz', 'x'))
    model = PinocchioArm(path, robot, arm)
    rng = np.random.default_rng(5)
    for _ in range(6):
        q, qd = rng.uniform(-1.5, 1.5, arm.dof), rng.uniform(-1, 1, arm.dof)
        # the angular acceleration at qdd = 0: Pinocchio's frame acceleration (angular part)
        rotation, theirs, alpha = model.tip_angular(q, qd)
        result = evaluate(arm, q, qd)
        np.testing.assert_allclose(result.J[:3], rotation.T @ theirs, rtol=0, atol=TOL)
        np.testing.assert_allclose(result.Jdot_qd[:3], rotation.T @ alpha, rtol=0, atol=1e-11)


def test_bravo7_route_six_rows_against_pinocchio_frame_jacobian():
    """The bundled Bravo 7 route (config/urdf/bravo7.urdf + bravo7_hydro.yaml) with its own task
    (x, y, z, rx, ry, rz): the angular rows are Pinocchio's LOCAL_WORLD_ALIGNED frame Jacobian
    of the tip link, the linear rows its Jacobian of the tool point, Jdot qd's angular part its
    frame acceleration at qdd = 0."""
    from test_real_arms import BRAVO7_ROUTE, BRAVO7_ROUTE_HYDRO
    from test_urdf_pinocchio import PinocchioArm

    from uwarm_manip.description.urdf_reader import read_urdf
    robot = read_urdf(BRAVO7_ROUTE, warn=_quiet)
    arm = load_urdf_arm(BRAVO7_ROUTE, BRAVO7_ROUTE_HYDRO, warn=_quiet)
    assert arm.task_space == SIX
    model = PinocchioArm(BRAVO7_ROUTE, robot, arm)
    rng = np.random.default_rng(17)
    for _ in range(8):
        q, qd = rng.uniform(-3, 3, arm.dof), rng.uniform(-1, 1, arm.dof)
        rotation, angular, alpha = model.tip_angular(q, qd)
        result = evaluate(arm, q, qd)
        np.testing.assert_allclose(result.J[3:], rotation.T @ angular, rtol=0, atol=TOL)
        np.testing.assert_allclose(result.J[:3],
                                   rotation.T @ model.point_jacobian(model.tip, arm.tool),
                                   rtol=0, atol=TOL)
        np.testing.assert_allclose(result.Jdot_qd[3:], rotation.T @ alpha, rtol=0, atol=1e-11)


# ----------------------------------------------------------------------------- ellipsoids
@pytest.mark.parametrize('n, task', [(7, SIX), (6, SIX), (4, ('x', 'rz', 'y')),
                                     (5, ('rx', 'x', 'ry', 'rz', 'z'))],
                         ids=['n7-six', 'n6-six', 'n4-xrzy', 'n5-five'])
def test_ellipsoids_over_mixed_rows(n, task):
    arm, rng = _random(20 + n, n, task)
    tau = np.array([j.effort_limit for j in arm.joints])
    q, qd = rng.uniform(-2, 2, (5, n)), rng.uniform(-1, 1, (5, n))
    batch = evaluate(arm, q, qd)
    for k in range(5):
        sample = batch.sample(k)
        single = evaluate(arm, q[k], qd[k])
        np.testing.assert_array_equal(sample.values, single.values)
        for medium in MEDIA:
            terms = sample.media[medium]
            ref = oracles.ellipsoid_matrices(sample.J, terms.M, tau, terms.bias, sample.Jdot_qd)
            sigma = np.linalg.svd(ref['a0'], compute_uv=False)
            np.testing.assert_allclose(terms.inertia_only.semi_axes, sigma, rtol=1e-10)
            assert terms.inertia_only.measure == pytest.approx(np.prod(sigma), rel=1e-9)
            np.testing.assert_allclose(terms.shifted.center, ref['shifted_center'], rtol=1e-10,
                                       atol=1e-10 * np.abs(ref['shifted_center']).max())
            if ref['a_s'] is not None:
                np.testing.assert_allclose(terms.scaled.semi_axes,
                                           np.linalg.svd(ref['a_s'], compute_uv=False),
                                           rtol=1e-9)


# ----------------------------------------------------------------------------- capability
def _lp_reach(gain, offset, tau, direction):
    """The largest t with t direction = offset + gain tau, |tau_i| <= tau_i max (None: no such
    t), a linear programme (HiGHS)."""
    n = tau.size
    result = linprog(c=np.append(np.zeros(n), -1.0),
                     A_eq=np.hstack([gain, -direction[:, None]]), b_eq=-offset,
                     bounds=[(-t, t) for t in tau] + [(None, None)], method='highs')
    return float(result.x[-1]) if result.status == 0 else None


def _hull_slice(normals, offsets, keep):
    """Radius of the ball about zero in the slice of the hull that keeps the rows `keep` (the
    others at zero): min b / |P n| over facets with P n != 0, (radius, index of the facet)."""
    along = np.linalg.norm(normals[:, keep], axis=1)
    cut = along > 1e-9
    ratios = np.where(cut, offsets / np.where(cut, along, 1.0), np.inf)
    best = int(np.argmin(ratios))
    empty = bool(np.any(offsets[~cut] < -1e-9))
    return ratios[best], best, empty


def _check_slices(sample, arm, tau):
    angular = np.array(angular_rows(arm.task_space))
    for medium in MEDIA:
        terms, cap = sample.media[medium], sample.media[medium].capability
        signs, corners = oracles.torque_box_corners(sample.J, terms.M, terms.bias,
                                                    sample.Jdot_qd, tau)
        normals, offsets, volume, vertices = oracles.corner_hull(corners)
        size = np.linalg.norm(cap.generators, axis=1).sum() + np.linalg.norm(cap.center)
        assert cap.volume == pytest.approx(volume, rel=1e-8)
        gain = sample.J @ np.linalg.inv(terms.M)
        offset = sample.Jdot_qd - gain @ terms.bias
        for figure, keep in ((cap.guaranteed_acceleration, ~angular),
                             (cap.guaranteed_angular_acceleration, angular)):
            if not keep.any():
                assert figure is None
                continue
            radius, best, empty = _hull_slice(normals, offsets, keep)
            assert not empty
            assert figure == pytest.approx(radius, abs=1e-9 * size), medium
            if figure <= 0:
                continue
            # the ball touches the slice's boundary along the closest facet's direction...
            direction = np.zeros(len(keep))
            direction[keep] = normals[best, keep] / np.linalg.norm(normals[best, keep])
            assert _lp_reach(gain, offset, tau, direction) == pytest.approx(figure, rel=1e-7)
            # ...and every direction of the subspace reaches at least as far
            rng = np.random.default_rng(0)
            for _ in range(25):
                direction = np.zeros(len(keep))
                u = rng.normal(size=int(keep.sum()))
                direction[keep] = u / np.linalg.norm(u)
                assert _lp_reach(gain, offset, tau, direction) >= figure * (1 - 1e-7)
        velocity = sample.J @ sample.qd
        hull_points = corners[vertices]
        for figure, keep in ((cap.max_deceleration, ~angular),
                             (cap.max_angular_deceleration, angular)):
            if not keep.any():
                assert figure is None
                continue
            brake = np.where(keep, velocity, 0.0)
            u = -brake / np.linalg.norm(brake)
            assert figure == pytest.approx((hull_points @ u).max(), abs=1e-9 * size), medium


@pytest.mark.parametrize('n, task', [(6, SIX), (7, SIX), (5, ('x', 'y', 'rx', 'rz')),
                                     (4, ('x', 'rz', 'y')), (3, ('rz', 'x')),
                                     (6, ('z', 'rx', 'ry', 'rz', 'y'))],
                         ids=['n6-six', 'n7-six', 'n5-xyrxrz', 'n4-xrzy', 'n3-rzx', 'n6-five'])
def test_slice_and_braking_figures_against_the_hull_and_linear_programmes(n, task):
    arm, rng = _random(30 + n, n, task)
    tau = np.array([j.effort_limit for j in arm.joints])
    q, qd = rng.uniform(-2, 2, (3, n)), rng.uniform(-1, 1, (3, n))
    batch = evaluate(arm, q, qd)
    for k in range(3):
        sample = batch.sample(k)
        _check_slices(sample, arm, tau)


@pytest.mark.parametrize('n, task', [(6, SIX), (7, SIX), (4, ('x', 'rz', 'y')),
                                     (3, ('rz', 'x'))], ids=['n6', 'n7', 'n4', 'n3'])
def test_positive_slice_radii_are_where_the_linear_programmes_stop(n, task):
    """Without gravity and nearly still, zero acceleration is well inside: positive figures,
    each equal to the LP's reach along the closest facet and below it in every direction."""
    arm, rng = _random(80 + n, n, task)
    arm = dataclasses.replace(arm, gravity=np.zeros(3), current=np.zeros(3))
    tau = np.array([j.effort_limit for j in arm.joints])
    for _ in range(3):
        sample = evaluate(arm, rng.uniform(-2, 2, n), rng.uniform(-0.05, 0.05, n))
        for medium in MEDIA:
            cap = sample.media[medium].capability
            assert cap.guaranteed_acceleration > 0 and cap.guaranteed_angular_acceleration > 0
        _check_slices(sample, arm, tau)


def test_zero_outside_the_slice_gives_a_negative_figure():
    """Heavy links, weak joints, no water: gravity is not held, both figures negative, as the
    hull says."""
    arm, rng = _random(41, 6, SIX)
    weak = oracles.with_limits(arm, [0.5] * 6)
    weak = dataclasses.replace(weak, fluid_density=0.0)
    tau = np.full(6, 0.5)
    sample = evaluate(weak, rng.uniform(-2, 2, 6), rng.uniform(-1, 1, 6))
    cap = sample.media['air'].capability
    assert cap.guaranteed_acceleration < 0 or cap.guaranteed_angular_acceleration < 0
    _check_slices(sample, weak, tau)


def test_translational_task_figures_are_the_zonotope_ones():
    """For [x, y, z] the guaranteed acceleration is the ball inside Z itself (section 4), the
    angular figures absent."""
    arm, rng = _random(50, 6, ('x', 'y', 'z'))
    sample = evaluate(arm, rng.uniform(-2, 2, 6), rng.uniform(-1, 1, 6))
    tau = np.array([j.effort_limit for j in arm.joints])
    for medium in MEDIA:
        cap = sample.media[medium].capability
        terms = sample.media[medium]
        _, corners = oracles.torque_box_corners(sample.J, terms.M, terms.bias, sample.Jdot_qd,
                                                tau)
        _, offsets, _, _ = oracles.corner_hull(corners)
        assert cap.guaranteed_acceleration == pytest.approx(offsets.min(), rel=1e-9)
        assert cap.guaranteed_angular_acceleration is None
        assert cap.max_angular_deceleration is None


def test_still_tool_has_no_braking_figures():
    arm, rng = _random(60, 6, SIX)
    cap = evaluate(arm, rng.uniform(-2, 2, 6), np.zeros(6)).media['water'].capability
    assert cap.max_deceleration is None and cap.max_angular_deceleration is None
    # turning in place (a pure rotation about the tool point): no linear braking direction
    arm = dataclasses.replace(arm, task_space=('rx', 'ry', 'rz'))
    cap = evaluate(arm, rng.uniform(-2, 2, 6), np.zeros(6)).media['air'].capability
    assert cap.guaranteed_acceleration is None and cap.max_deceleration is None
    assert cap.guaranteed_angular_acceleration is not None


# ----------------------------------------------------------------------------- singular
def _assert_degenerate(sample):
    for medium in MEDIA:
        terms = sample.media[medium]
        cap = terms.capability
        for kind in ('inertia_only', 'scaled', 'shifted'):
            assert terms.ellipsoid(kind).measure == 0.0
            assert np.isfinite(terms.ellipsoid(kind).axes).all()
        assert cap.volume == 0.0
        assert cap.guaranteed_acceleration <= 0.0 and cap.guaranteed_angular_acceleration <= 0.0
    # NaN only where documented: a braking figure of a still tool
    assert not [f for f in sample.fields
                if 'deceleration' not in f and np.isnan(sample.view(f)).any()]
    assert sample.kinematic_measure == 0.0


def test_rank_deficient_alpha5_asked_for_six_rows():
    """The Alpha 5's 4 joints cannot span 6 rows: J has rank 4, measures 0, figures <= 0."""
    arm = load_urdf_arm(ALPHA5, ALPHA5_HYDRO, warn=_quiet)
    arm = dataclasses.replace(arm, task_space=SIX)
    rng = np.random.default_rng(7)
    q, qd = rng.uniform(-1, 1, (10, arm.dof)), rng.uniform(-0.5, 0.5, (10, arm.dof))
    batch = evaluate(arm, q, qd)
    for k in range(10):
        sample = batch.sample(k)
        assert np.linalg.matrix_rank(sample.J) == 4
        _assert_degenerate(sample)
        for medium in MEDIA:
            cap = sample.media[medium].capability
            assert cap.max_deceleration is not None and np.isfinite(cap.max_deceleration)


def _strict_json(text):
    """JSON as the standard has it: NaN / Infinity tokens refused."""
    import json

    def refuse(token):
        raise AssertionError(f'{token} in the JSON')
    return json.loads(text, parse_constant=refuse)


def test_rank_deficient_alpha5_six_rows_through_evaluate_json(tmp_path, capsys):
    """The same through the command line: `evaluate --json` of the Alpha 5 with a hydrodynamics
    file asking for x, y, z, rx, ry, rz gives measures 0, volume 0, guaranteed figures <= 0
    (numbers, not null), braking figures that are numbers while the tool moves and null while
    it is still, and no NaN anywhere (the table neither)."""
    import yaml

    from uwarm_manip.apps.cli import main
    with open(ALPHA5_HYDRO) as stream:
        data = yaml.safe_load(stream)
    data['arm']['task_space'] = list(SIX)
    hydro = tmp_path / 'alpha5_six_hydro.yaml'
    hydro.write_text(yaml.safe_dump(data))
    rng = np.random.default_rng(8)
    for k in range(4):
        q = rng.uniform(-1, 1, 4)
        qd = rng.uniform(-0.5, 0.5, 4) if k else np.zeros(4)
        args = ['evaluate', '--urdf', ALPHA5, '--hydro', str(hydro),
                '--q', ','.join(map(repr, q.tolist())), '--qd',
                ','.join(map(repr, qd.tolist()))]
        assert main(args + ['--json']) == 0
        out = _strict_json(capsys.readouterr().out)
        assert out['task_space'] == list(SIX)
        assert np.linalg.matrix_rank(np.array(out['J'])) == 4
        assert out['kinematic_measure'] == 0.0
        for medium in MEDIA:
            terms = out['media'][medium]
            assert [terms[kind]['measure'] for kind in ('inertia_only', 'scaled', 'shifted')] \
                == [0.0, 0.0, 0.0]
            cap = terms['capability']
            assert cap['volume'] == 0.0
            assert cap['guaranteed_acceleration'] <= 0.0
            assert cap['guaranteed_angular_acceleration'] <= 0.0
            for name in ('max_deceleration', 'max_angular_deceleration'):
                assert (cap[name] is None) == (k == 0), name
                assert cap[name] is None or cap[name] > 0.0
        assert main(args) == 0
        table = capsys.readouterr().out
        assert 'nan' not in table.lower() and 'capability guaranteed angular acceleration' in table


def test_redundant_arm_six_rows_full_rank_and_at_a_wrist_singularity():
    arm, rng = _random(70, 7, SIX)
    batch = evaluate(arm, rng.uniform(-2, 2, (10, 7)), rng.uniform(-1, 1, (10, 7)))
    assert np.isfinite(batch.values).all()
    assert (batch.kinematic_measure > 0).all()
    # the 6-joint ROV arm with its wrist straight (q5 = 0: joints 4 and 6 aligned) is singular
    six = dataclasses.replace(load_arm(oracles.arm_path('rov_arm_6dof.yaml')), task_space=SIX)
    q = np.array([0.3, -0.4, 0.8, 0.2, 0.0, -0.5])
    sample = evaluate(six, q, np.full(6, 0.3))
    assert np.linalg.svd(sample.J, compute_uv=False)[-1] < 1e-12
    _assert_degenerate(sample)

"""The compiled core through `evaluate`: batches are the single-sample routine bit for bit, on any
number of threads; inputs broadcast as the docstring says; bad input ends in the documented
ValueError, never in a crash or in silent garbage; near-singular poses keep the accuracy of an
SVD of A = J M^-1 diag(tau) (docs/model.md section 4), checked against mpmath at 50 digits.

"Bit for bit" compares the float64 buffers as unsigned integers, so that NaN (max_deceleration
of a still tool) must match too.
"""
import dataclasses
import math

import mpmath
import numpy as np
import oracles
import pytest

from uwarm_manip import evaluate, load_arm
from uwarm_manip.description.limits import JOINTS
from uwarm_manip.model import _core

BUNDLED = ('paper_2link.yaml', 'paper_2link_solid.yaml', 'rov_arm_6dof.yaml')
INPUT_WIDTHS = (('current', 3), ('gravity', 3), ('base_twist', 6), ('base_accel', 6))


def _bits(values):
    return np.ascontiguousarray(values).view(np.uint64)


def _same_bits(a, b):
    return a.shape == b.shape and np.array_equal(_bits(a), _bits(b))


def _random_states(rng, arm, count, still_every=4):
    """q, qd and per-sample current, gravity, base twist and acceleration; every
    `still_every`-th sample has qd = 0 (a still tool: max_deceleration is NaN)."""
    n = arm.dof
    qd = rng.normal(0.0, 1.0, (count, n))
    qd[::still_every] = 0.0
    gravity = rng.normal(0.0, 1.0, (count, 3))
    gravity *= 9.81 / np.linalg.norm(gravity, axis=1, keepdims=True)
    return dict(q=rng.uniform(-math.pi, math.pi, (count, n)), qd=qd,
                current=rng.uniform(-0.5, 0.5, (count, 3)), gravity=gravity,
                base_twist=rng.normal(0.0, 0.3, (count, 6)),
                base_accel=rng.normal(0.0, 0.5, (count, 6)))


def _random_arms():
    rng = np.random.default_rng(20240610)
    arms = [oracles.random_arm(rng, n=n) for n in (1, 2, 3, 5, 8, 16)]
    arms.append(oracles.random_arm(rng, n=2, types=['revolute', 'revolute']))
    arms.append(oracles.random_arm(rng, n=6, general_axes=False))
    # task spaces of 1 and 2 rows, and fewer joints than task rows
    arms.append(dataclasses.replace(oracles.random_arm(rng, n=4), task_space=('z',)))
    arms.append(dataclasses.replace(oracles.random_arm(rng, n=3), task_space=('y', 'x')))
    return arms


def test_joint_bound_of_arm_files_is_the_core_capacity():
    assert JOINTS.limit == _core.MAX_DOF


# ---------------------------------------------------------------------------- batch = single
@pytest.mark.parametrize('drag', ['exact', 'paper'])
def test_batch_equals_single_samples_bit_for_bit(drag):
    """Bundled and random arms (1 to 16 joints, 1 to 3 task rows, n < m): every row of a batch
    is the single-sample evaluation of that row, to the last bit, moving base and current
    included; the single samples run last first, through one reused workspace."""
    rng = np.random.default_rng(5)
    arms = [load_arm(oracles.arm_path(name)) for name in BUNDLED] + _random_arms()
    for arm in arms:
        states = _random_states(rng, arm, 9)
        batch = evaluate(arm, drag=drag, **states)
        assert batch.values.shape == (9, batch.values.shape[1])
        singles = [evaluate(arm, drag=drag, **{k: v[i] for k, v in states.items()})
                   for i in reversed(range(9))][::-1]
        assert _same_bits(batch.values, np.stack([s.values for s in singles])), arm.name
        assert np.isnan(batch.media['water'].capability.max_deceleration[::4]).all()


def test_threads_do_not_change_a_bit():
    """5000 samples of the 6-joint arm over 1, 2 and 7 threads: the same buffer."""
    arm = load_arm(oracles.arm_path('rov_arm_6dof.yaml'))
    states = _random_states(np.random.default_rng(11), arm, 5000)
    runs = [evaluate(arm, threads=threads, **states).values for threads in (1, 2, 7)]
    assert runs[0].shape[0] == 5000
    assert _same_bits(runs[0], runs[1]) and _same_bits(runs[0], runs[2])


# ---------------------------------------------------------------------------- broadcasting
def test_one_row_of_an_input_serves_every_sample():
    """q (N, n) with qd (n,), one current, gravity, base twist or acceleration for N samples:
    the same as the input repeated N times."""
    arm = load_arm(oracles.arm_path('rov_arm_6dof.yaml'))
    states = _random_states(np.random.default_rng(2), arm, 6)
    for name in ('qd', 'current', 'gravity', 'base_twist', 'base_accel'):
        one = dict(states, **{name: states[name][3]})
        tiled = dict(states, **{name: np.tile(states[name][3], (6, 1))})
        assert _same_bits(evaluate(arm, **one).values, evaluate(arm, **tiled).values), name


def test_a_single_sample_has_no_batch_axis_and_a_batch_of_one_has_one():
    arm = load_arm(oracles.arm_path('paper_2link.yaml'))
    single = evaluate(arm, [0.3, 1.1], [0.7, -0.4])
    assert single.values.ndim == 1 and single.n_samples is None and single.J.shape == (2, 2)
    one = evaluate(arm, [[0.3, 1.1]], [0.7, -0.4])
    assert one.values.shape == (1,) + single.values.shape and one.J.shape == (1, 2, 2)
    assert _same_bits(one.values[0], single.values)


@pytest.mark.parametrize('kwargs, message', [
    (dict(q=np.zeros(2), qd=np.zeros(2), current=np.zeros((3, 3))),
     'q is one sample but another input has 3 samples: give q as (N, n)'),
    (dict(q=np.zeros(2), qd=np.zeros((4, 2))),
     'q is one sample but another input has 4 samples'),
    (dict(q=np.zeros((3, 2)), qd=np.zeros((4, 2))), 'qd has 4 samples, expected 1 or 3'),
    (dict(q=np.zeros((3, 2)), qd=np.zeros((3, 2)), gravity=np.zeros((2, 3))),
     'gravity has 2 samples, expected 1 or 3'),
    (dict(q=np.zeros((3, 2)), qd=np.zeros((3, 2)), base_accel=np.zeros((5, 6))),
     'base_accel has 5 samples, expected 1 or 3'),
])
def test_mismatched_sample_counts_are_refused(kwargs, message):
    arm = load_arm(oracles.arm_path('paper_2link.yaml'))
    with pytest.raises(ValueError, match=message.replace('(', r'\(').replace(')', r'\)')):
        evaluate(arm, **kwargs)


# ---------------------------------------------------------------------------- bad input
def _shapes_for(name, width):
    return [(width + 1,), (width - 1,), (), (1, 1, width), (2, width + 1), (0,)]


@pytest.mark.parametrize('name, width', [('q', 6), ('qd', 6)] + list(INPUT_WIDTHS))
def test_wrong_shapes_name_the_input(name, width):
    arm = load_arm(oracles.arm_path('rov_arm_6dof.yaml'))
    base = dict(q=np.zeros(6), qd=np.zeros(6))
    for shape in _shapes_for(name, width):
        with pytest.raises(ValueError, match=rf'^{name} must have shape \({width},\) or '
                                             rf'\(N, {width}\), got \('):
            evaluate(arm, **dict(base, **{name: np.zeros(shape)}))


@pytest.mark.parametrize('name, width', [('q', 2), ('qd', 2)] + list(INPUT_WIDTHS))
@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
def test_nan_and_inf_in_each_input_are_refused(name, width, bad):
    """One bad value, in a single sample and in the last row of a batch."""
    arm = load_arm(oracles.arm_path('paper_2link.yaml'))
    for q in (np.zeros(2), np.zeros((4, 2))):
        value = np.full(q.shape[:-1] + (width,), 0.1)
        value.flat[-1] = bad
        kwargs = {**dict(q=q, qd=np.zeros(2)), name: value}
        with pytest.raises(ValueError, match=f'^{name} contains NaN or infinite values$'):
            evaluate(arm, **kwargs)


def test_lists_ints_float32_and_strided_arrays_are_their_float64_values():
    """Any array-like of finite numbers is read as float64 (float32 converts exactly): lists,
    ints, float32, non-contiguous views, Fortran order give the contiguous float64 bits."""
    arm = load_arm(oracles.arm_path('rov_arm_6dof.yaml'))
    q = np.array([1.0, -2.0, 0.0, 3.0, 1.0, 0.0])
    qd = np.array([0.5, 0.25, -0.75, 0.0, 1.5, 2.0])       # exact in float32
    reference = evaluate(arm, q, qd, current=np.array([0.5, 0.0, -0.25])).values
    assert _same_bits(evaluate(arm, q.tolist(), qd.tolist(), current=[0.5, 0, -0.25]).values,
                      reference)
    assert _same_bits(evaluate(arm, q.astype(int), qd, current=[0.5, 0, -0.25]).values, reference)
    assert _same_bits(evaluate(arm, q.astype(np.float32), qd.astype(np.float32),
                               current=np.array([0.5, 0, -0.25], np.float32)).values, reference)
    strided = np.zeros((6, 3))
    strided[:, 1] = qd
    assert not strided[:, 1].flags.c_contiguous
    assert _same_bits(evaluate(arm, q, strided[:, 1], current=[0.5, 0, -0.25]).values, reference)
    rng = np.random.default_rng(4)
    batch_q, batch_qd = rng.uniform(-2, 2, (5, 6)), rng.uniform(-1, 1, (5, 6))
    reference = evaluate(arm, batch_q, batch_qd).values
    assert _same_bits(evaluate(arm, np.asfortranarray(batch_q), batch_qd).values, reference)
    wide = np.zeros((5, 12))
    wide[:, ::2] = batch_qd
    assert _same_bits(evaluate(arm, batch_q, wide[:, ::2]).values, reference)
    assert _same_bits(evaluate(arm, batch_q[::-1], batch_qd[::-1]).values, reference[::-1])


def test_non_numbers_are_refused_without_a_crash():
    arm = load_arm(oracles.arm_path('paper_2link.yaml'))
    for q in ('ab', [0.0, [1.0]], {'q': 1}):
        with pytest.raises((TypeError, ValueError)):
            evaluate(arm, q, [0.0, 0.0])
    with pytest.raises(ValueError, match='q and qd are required'):
        evaluate(arm, [0.0, 0.0], None)


def test_an_empty_batch_gives_an_empty_result():
    """N = 0 is a batch of no samples: values (0, size), every field with a leading 0 (the
    extension used to read one sample past the empty buffer and return it as a single-sample
    record of garbage)."""
    arm = load_arm(oracles.arm_path('rov_arm_6dof.yaml'))
    size = evaluate(arm, np.zeros(6), np.zeros(6)).values.shape[0]
    for qd in (np.zeros((0, 6)), np.zeros(6)):
        empty = evaluate(arm, np.zeros((0, 6)), qd, current=[0.1, 0.0, 0.0])
        assert empty.values.shape == (0, size) and empty.n_samples == 0
        assert empty.J.shape == (0, 3, 6) and empty.media['water'].scaled.measure.shape == (0,)
    with pytest.raises(ValueError, match='q is one sample but another input has 0 samples'):
        evaluate(arm, np.zeros(6), np.zeros((0, 6)))
    with pytest.raises(ValueError, match='qd has 2 samples, expected 1 or 0'):
        evaluate(arm, np.zeros((0, 6)), np.zeros((2, 6)))


HUGE = 1e300
BOUNDS = _core.INPUT_BOUNDS


@pytest.mark.parametrize('name', ['q', 'qd', 'current', 'gravity', 'base_twist', 'base_accel'])
@pytest.mark.parametrize('arm_name', ['paper_2link.yaml', 'rov_arm_6dof.yaml'])
def test_huge_inputs_give_finite_outputs_or_a_value_error(name, arm_name):
    """1e300 in one component of one input: either a ValueError or every output finite
    (the braking figures and, without angular task rows, the angular figures aside: NaN is
    their documented 'undefined')."""
    arm = load_arm(oracles.arm_path(arm_name))
    n = arm.dof
    kwargs = dict(q=np.full(n, 0.3), qd=np.full(n, 0.2))
    width = dict(INPUT_WIDTHS, q=n, qd=n)[name]
    value = np.zeros(width) if name not in kwargs else kwargs[name].copy()
    value[0] = HUGE
    kwargs[name] = value
    with pytest.raises(ValueError,
                       match=f"^{name} holds 1e\\+300, beyond the model's bound") as error:
        evaluate(arm, **kwargs)
    assert '\n' not in str(error.value)
    # at the bound itself every output is finite (max_deceleration's NaN means undefined)
    value[0] = BOUNDS[name]
    result = evaluate(arm, **kwargs)
    undefined = ('max_deceleration', 'max_angular_deceleration',
                 'guaranteed_angular_acceleration')      # absent: no angular task rows
    bad = [field for field in result.fields if not field.endswith(undefined)
           and not np.isfinite(result.view(field)).all()]
    assert not bad, f'{name} = {BOUNDS[name]:g}: non-finite {", ".join(bad)}'


# ---------------------------------------------------------------------------- near-singular
mpmath.mp.dps = 50


def _mp_singular_values(jac, mass, scale):
    """Singular values (descending) of A = J M^-1 diag(scale), exact arithmetic on the given
    doubles to 50 digits."""
    a = mpmath.matrix(jac.tolist()) * mpmath.inverse(mpmath.matrix(mass.tolist())) * \
        mpmath.diag([mpmath.mpf(float(s)) for s in scale])
    return np.array(sorted((float(s) for s in mpmath.svd_r(a, compute_uv=False)), reverse=True))


def _eigenvalue_route(jac, mass, scale):
    """The old route, in double: sqrt of the eigenvalues of A A^T (descending)."""
    a = jac @ np.linalg.solve(mass, np.diag(scale))
    return np.sqrt(np.maximum(np.linalg.eigvalsh(a @ a.T), 0.0))[::-1]


def _near_singular_cases():
    paper = load_arm(oracles.arm_path('paper_2link.yaml'))
    # The 6-joint arm with the tool at its wrist centre (joints 4-6 do not move it) and the
    # elbow 1e-7 rad from stretched (test_model_manipulability explains the pose). At its wrist
    # singularity proper (q5 = 0, tool on the jaw) the 3-row J is regular: cond(J) = 7.6.
    rov = dataclasses.replace(load_arm(oracles.arm_path('rov_arm_6dof.yaml')),
                              tool=np.array([0.0, 0.0, -0.12]))
    q3 = math.atan2(0.35, 0.05) - math.pi / 2.0
    return [pytest.param(paper, [0.4, 1e-7], id='2-link, q2 = 1e-7'),
            pytest.param(rov, [0.2, 0.5, q3 + 1e-7, 0.4, 0.7, 0.1],
                         id='6-joint, elbow 1e-7 from stretched')]


@pytest.mark.parametrize('arm, q', _near_singular_cases())
def test_near_singular_semi_axes_match_a_50_digit_svd(arm, q):
    """cond(J) >= 1e6, the arm at rest (with velocity, M J^+ Jdot qd, J^+ ~ 1/sigma_min,
    saturates it). The semi-axes of the inertia-only and scaled ellipsoids in both media match
    the 50-digit SVD of the library's own A (its double J and M; tau_max or its margins) to
    1e-15 x cond(A) relative, each; the kinematic measure likewise with cond(J).

    Measured (cond(J) 5.0e7 and 4.9e7, cond(A) 2.0e7 to 2.5e7): the smallest semi-axis is off
    by 5.1e-10 to 3.4e-9 relative, (2.5e-17 to 1.3e-16) x cond(A). The old route, sqrt(eig(A
    A^T)) in double, is off by 1.4e-4 to 3.5e-2 for the same A (~eps x cond(A)^2; 2-link water
    inertia-only: 2.5e-3 against the SVD route's 8.8e-10), 8.4e4 to 5.9e7 times the SVD
    route's error. Asserted: at least 100 times. Kinematic measure: 6.2e-10 and 4.4e-10."""
    result = evaluate(arm, q, np.zeros(arm.dof))
    sigma_j = np.linalg.svd(result.J, compute_uv=False)
    assert sigma_j[0] / sigma_j[-1] >= 1e6
    tau_max = np.array([j.effort_limit for j in arm.joints])
    for medium in ('water', 'air'):
        terms = result.media[medium]
        for kind, scale in (('inertia_only', tau_max), ('scaled', terms.scaled.torque_margin)):
            assert not terms.scaled.saturated
            exact = _mp_singular_values(result.J, terms.M, scale)
            cond = exact[0] / exact[-1]
            error = np.abs(terms.ellipsoid(kind).semi_axes - exact) / exact
            assert error.max() <= 1e-15 * cond, (medium, kind, error, cond)
            old = np.abs(_eigenvalue_route(result.J, terms.M, scale) - exact) / exact
            assert old[-1] >= 100.0 * error[-1], (medium, kind, old, error)
    # the kinematic measure: the product of J's singular values, to the same accuracy
    exact_j = mpmath.svd_r(mpmath.matrix(result.J.tolist()), compute_uv=False)
    measure = float(mpmath.fprod(exact_j))
    cond_j = sigma_j[0] / sigma_j[-1]
    assert abs(result.kinematic_measure - measure) <= 1e-15 * cond_j * measure

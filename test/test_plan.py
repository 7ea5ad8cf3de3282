"""Plan checks (docs/model.md, "A planned trajectory"): the controller's spline against an
independent Hermite implementation, the torques against the Lagrange-Euler oracle, the uniform
slow-down at its boundary and against the closed form in air, and TOPP-RA as an external
yardstick of the time scaling."""
import dataclasses

import numpy as np
import oracles
import pytest

from uwarm_manip import evaluate, load_arm
from uwarm_manip.inputs.plans import plan_from_data
from uwarm_manip.model.plan import check_plan, joint_torques
from uwarm_manip.model.spline import PlanError, make_plan, sample_plan

RTOL = 1e-9


# ------------------------------------------------------------------ an independent Hermite spline
def _hermite(t, t0, t1, p0, v0, a0, p1, v1, a1, kind):
    """q, qd, qdd of the Hermite interpolant on [t0, t1] in its normalised time u = (t-t0)/h
    from the Hermite basis functions (not the controller's power-basis coefficients)."""
    h = t1 - t0
    u = (t - t0) / h
    if kind == 'linear':
        return p0 + u * (p1 - p0), (p1 - p0) / h, 0.0 * p0
    if kind == 'cubic':
        basis = [(2 * u**3 - 3 * u**2 + 1, 6 * u**2 - 6 * u, 12 * u - 6),
                 (u**3 - 2 * u**2 + u, 3 * u**2 - 4 * u + 1, 6 * u - 4),
                 (-2 * u**3 + 3 * u**2, -6 * u**2 + 6 * u, -12 * u + 6),
                 (u**3 - u**2, 3 * u**2 - 2 * u, 6 * u - 2)]
        values = [p0, h * v0, p1, h * v1]
    else:
        basis = [(1 - 10 * u**3 + 15 * u**4 - 6 * u**5, -30 * u**2 + 60 * u**3 - 30 * u**4,
                  -60 * u + 180 * u**2 - 120 * u**3),
                 (u - 6 * u**3 + 8 * u**4 - 3 * u**5, 1 - 18 * u**2 + 32 * u**3 - 15 * u**4,
                  -36 * u + 96 * u**2 - 60 * u**3),
                 (0.5 * u**2 - 1.5 * u**3 + 1.5 * u**4 - 0.5 * u**5,
                  u - 4.5 * u**2 + 6 * u**3 - 2.5 * u**4, 1 - 9 * u + 18 * u**2 - 10 * u**3),
                 (10 * u**3 - 15 * u**4 + 6 * u**5, 30 * u**2 - 60 * u**3 + 30 * u**4,
                  60 * u - 180 * u**2 + 120 * u**3),
                 (-4 * u**3 + 7 * u**4 - 3 * u**5, -12 * u**2 + 28 * u**3 - 15 * u**4,
                  -24 * u + 84 * u**2 - 60 * u**3),
                 (0.5 * u**3 - u**4 + 0.5 * u**5, 1.5 * u**2 - 4 * u**3 + 2.5 * u**4,
                  3 * u - 12 * u**2 + 10 * u**3)]
        values = [p0, h * v0, h * h * a0, p1, h * v1, h * h * a1]
    q = sum(b[0] * v for b, v in zip(basis, values))
    qd = sum(b[1] * v for b, v in zip(basis, values)) / h
    qdd = sum(b[2] * v for b, v in zip(basis, values)) / h**2
    return q, qd, qdd


def _close(got, want, tol=1e-10):
    assert np.all(np.abs(got - want) <= tol * (1.0 + np.abs(want))), (got, want)


def _random_points(rng, count, n):
    times = np.cumsum(rng.uniform(0.2, 1.0, count)) - 0.1
    return (times, rng.uniform(-1.5, 1.5, (count, n)), rng.uniform(-1.0, 1.0, (count, n)),
            rng.uniform(-2.0, 2.0, (count, n)))


@pytest.mark.parametrize('kind', ['linear', 'cubic', 'quintic'])
def test_spline_equals_an_independent_hermite_interpolant_and_passes_the_knots_exactly(kind):
    rng = np.random.default_rng(3)
    times, pos, vel, acc = _random_points(rng, 6, 3)
    times -= times[0]                                    # the first point at t = 0
    plan = make_plan(times, pos, None if kind == 'linear' else vel,
                     acc if kind == 'quintic' else None)
    inside = np.sort(rng.uniform(0.0, times[-1], 200))
    samples = sample_plan(plan, inside)
    for k, t in enumerate(inside):
        s = np.searchsorted(times, t, side='right') - 1
        expected = _hermite(t, times[s], times[s + 1], pos[s], vel[s], acc[s], pos[s + 1],
                            vel[s + 1], acc[s + 1], kind)
        for got, want in zip((samples.q[k], samples.qd[k], samples.qdd[k]), expected):
            _close(got, want)
    knots = sample_plan(plan, times)
    np.testing.assert_array_equal(knots.q, pos)          # knots exact (segment start)
    if kind != 'linear':
        np.testing.assert_array_equal(knots.qd, vel)
    if kind == 'quintic':
        np.testing.assert_array_equal(knots.qdd, acc)
        # only the start from rest into the first point's velocity jumps
        assert {t for t, _, _ in samples.velocity_jumps} == {0.0}
    if kind == 'linear':                                  # qd jumps at every knot, reported
        assert {t for t, _, _ in knots.velocity_jumps} == set(times)
    # left limits at the knots: the previous segment ends exactly at the next point
    before = sample_plan(plan, times[1:] - 1e-12)
    np.testing.assert_allclose(before.q, pos[1:], rtol=0, atol=1e-9)


def test_spline_segments_take_the_lower_degree_of_their_two_ends_and_the_start_state():
    rng = np.random.default_rng(4)
    times, pos, vel, acc = _random_points(rng, 4, 2)       # first point at t > 0
    plan = make_plan(times, pos, [vel[0], vel[1], vel[2], None], [acc[0], acc[1], None, None])
    start_q, start_qd = np.array([0.2, -0.3]), np.array([0.5, 0.1])
    t = np.array([0.3 * times[0], times[0] + 0.4 * (times[1] - times[0]),
                  times[1] + 0.5 * (times[2] - times[1]), times[2] + 0.7 * (times[3] - times[2]),
                  times[3] + 5.0])
    got = sample_plan(plan, t, start=(start_q, start_qd))
    cases = [(0.0, times[0], start_q, start_qd, np.zeros(2), pos[0], vel[0], acc[0], 'quintic'),
             (times[0], times[1], pos[0], vel[0], acc[0], pos[1], vel[1], acc[1], 'quintic'),
             (times[1], times[2], pos[1], vel[1], acc[1], pos[2], vel[2], acc[2], 'cubic'),
             (times[2], times[3], pos[2], vel[2], acc[2], pos[3], vel[3], acc[3], 'linear')]
    for k, (t0, t1, *ends, kind) in enumerate(cases):
        expected = _hermite(t[k], t0, t1, *ends, kind)
        for value, want in zip((got.q[k], got.qd[k], got.qdd[k]), expected):
            _close(value, want)
    np.testing.assert_array_equal(got.q[-1], pos[-1])      # held after the last point
    np.testing.assert_array_equal(got.qd[-1], 0.0)
    # offline (no start): the first point held still before it
    held = sample_plan(plan, [0.0])
    np.testing.assert_array_equal(held.q[0], pos[0])


# ------------------------------------------------------------------ torques against the oracle
def test_torques_equal_the_lagrange_euler_oracle_on_a_moving_vehicle_in_a_current():
    rng = np.random.default_rng(11)
    arm = oracles.random_arm(rng, n=3, types=['revolute', 'prismatic', 'revolute'])
    arm = dataclasses.replace(arm, joints=tuple(
        dataclasses.replace(j, armature=0.05, damping=0.7, friction=0.3) for j in arm.joints))
    times, pos, vel, acc = _random_points(rng, 3, arm.dof)
    plan = make_plan(times - times[0], pos * 0.5, vel, acc)
    vehicle = dict(current=np.array([0.3, -0.2, 0.1]), gravity=np.array([1.0, -0.5, -9.7]),
                   base_twist=np.array([0.2, -0.1, 0.05, 0.1, -0.2, 0.15]),
                   base_accel=np.array([0.5, 0.2, -0.3, 0.4, 0.1, -0.2]))
    result = check_plan(arm, plan, dt=0.1, **vehicle)
    tilted = dataclasses.replace(arm, gravity=vehicle['gravity'])
    relative = vehicle['base_twist'][:3] - vehicle['current']
    omega = vehicle['base_twist'][3:]
    nu_0 = np.concatenate([relative, omega])
    a_0 = np.concatenate([vehicle['base_accel'][:3] - np.cross(omega, relative),
                          vehicle['base_accel'][3:]])
    s = result.samples
    for k in (1, len(s.time) // 2, len(s.time) - 2):
        q, qd, qdd = s.q[k], s.qd[k], s.qdd[k]
        friction = 0.7 * qd + 0.3 * np.sign(qd)
        for medium, water in (('water', True), ('air', False)):
            density = arm.fluid_density if water else 0.0
            expected = (oracles.mass_matrix(arm, q, water) @ qdd + 0.05 * qdd
                        + oracles.moving_base_coriolis(arm, q, qd, nu_0, a_0, water)
                        + oracles.gravity_torques(tilted, q, density) + friction)
            if water:
                expected = expected + oracles.drag_torques(arm, q, qd, vehicle['current'],
                                                           base_twist=vehicle['base_twist'])
            assert oracles.relative_error(result.media[medium].tau[k], expected) < RTOL, medium
            ratio = np.abs(expected) / [j.effort_limit for j in arm.joints]
            assert result.media[medium].torque_ratio[k] == pytest.approx(ratio.max(), rel=1e-9)


# ------------------------------------------------------------------ slow-down
def _slowed(plan, k):
    """The same path run k times slower: times x k, velocities / k, accelerations / k^2."""
    vel = [v / k if given else None for v, given in zip(plan.velocities, plan.has_velocity)]
    acc = [a / k**2 if given else None
           for a, given in zip(plan.accelerations, plan.has_acceleration)]
    return make_plan(plan.times * k, plan.positions, vel, acc)


def _rov_plan(rng, scale=1.0, count=7, duration=3.0):
    arm = load_arm(oracles.arm_path('rov_arm_6dof.yaml'))
    times = np.linspace(0.0, duration, count)
    pos = rng.uniform(-1.2, 1.2, (count, arm.dof))
    vel = rng.uniform(-0.6, 0.6, (count, arm.dof)) * scale
    vel[0] = vel[-1] = 0.0
    acc = np.zeros((count, arm.dof))
    return arm, make_plan(times, pos, vel, acc)


@pytest.mark.parametrize('case', ['still', 'current+vehicle', 'fast-enough'])
def test_slowdown_is_feasible_just_above_and_not_just_below(case):
    rng = np.random.default_rng(21)
    arm, plan = _rov_plan(rng, scale=0.15 if case == 'fast-enough' else 1.0,
                          duration=20.0 if case == 'fast-enough' else 3.0)
    arm = dataclasses.replace(arm, joints=tuple(
        dataclasses.replace(j, damping=0.4, friction=0.5) for j in arm.joints))
    vehicle = {} if case != 'current+vehicle' else dict(
        current=np.array([0.6, -0.3, 0.2]),
        base_twist=np.array([0.3, 0.0, 0.1, 0.0, 0.05, 0.1]),
        base_accel=np.array([0.2, 0.1, 0.0, 0.0, 0.0, 0.1]))
    dt = 0.02
    result = check_plan(arm, plan, dt=dt, **vehicle)
    for medium in ('water', 'air'):
        k = result.media[medium].slowdown
        assert k is not None
        if case == 'fast-enough':
            assert k < 1.0 and result.media[medium].feasible
        else:
            assert k > 1.0 and not result.media[medium].feasible
        above = check_plan(arm, _slowed(plan, k * (1 + 1e-6)), dt=dt * k * (1 + 1e-6),
                           **vehicle)
        below = check_plan(arm, _slowed(plan, k * (1 - 1e-6)), dt=dt * k * (1 - 1e-6),
                           **vehicle)
        assert above.media[medium].feasible, medium
        assert not below.media[medium].feasible, medium


def test_slowdown_in_air_without_friction_equals_the_closed_form():
    """In air with a still base tau(k) = (M qdd + C qd) / k^2 + G: per sample and joint the root
    of |a_j / k^2 + g_j| = tau_max_j, the largest over them."""
    rng = np.random.default_rng(5)
    arm, plan = _rov_plan(rng)
    result = check_plan(arm, plan, dt=0.01)
    s = result.samples
    terms = evaluate(arm, s.q, s.qd).media['air']
    a = np.einsum('sij,sj->si', terms.M, s.qdd) + terms.C
    g = terms.G
    limit = np.array([j.effort_limit for j in arm.joints])
    room = np.where(a > 0, limit - g, limit + g)
    closed = np.sqrt(np.max(np.abs(a) / room))
    assert result.media['air'].slowdown == pytest.approx(closed, rel=2e-8)


def test_slowdown_is_none_when_the_static_torques_exceed_a_limit():
    rng = np.random.default_rng(6)
    arm, plan = _rov_plan(rng)
    weak = oracles.with_limits(arm, [0.5] * arm.dof)
    result = check_plan(weak, plan, dt=0.05)
    for medium in ('water', 'air'):
        assert result.media[medium].slowdown is None
        assert not result.media[medium].feasible
        first = result.media[medium].first_violation
        assert first.time == 0.0 and first.ratio > 1.0


def test_the_measures_along_the_plan_are_the_evaluation_at_the_planned_states():
    rng = np.random.default_rng(8)
    arm, plan = _rov_plan(rng)
    result = check_plan(arm, plan, dt=0.05)
    s = result.samples
    record = evaluate(arm, s.q, s.qd).media['water']
    part = result.media['water']
    np.testing.assert_array_equal(part.guaranteed_acceleration,
                                  record.capability.guaranteed_acceleration)
    np.testing.assert_array_equal(part.scaled_measure, record.scaled.measure)
    k = int(np.argmin(record.scaled.measure))
    assert part.lowest_scaled_measure.value == record.scaled.measure[k]
    assert part.lowest_scaled_measure.time == s.time[k]


# ------------------------------------------------------------------ TOPP-RA as the yardstick
def test_toppra_time_optimal_grid_is_at_the_library_torque_limits():
    """In still water without a current or viscous friction the drag is homogeneous of degree 2
    in the path speed, so the library's torque constraint has TOPP-RA's form
    a(s) sdd + b(s) sd^2 + c(s): its time-optimal grid must put some joint at its limit."""
    ta = pytest.importorskip('toppra')
    import toppra.algorithm
    import toppra.constraint
    arm = load_arm(oracles.arm_path('rov_arm_6dof.yaml'))
    arm = dataclasses.replace(arm, current=np.zeros(3))
    limits = np.array([j.effort_limit for j in arm.joints])
    rng = np.random.default_rng(2)
    waypoints = rng.uniform(-1.0, 1.0, (5, arm.dof))
    path = ta.SplineInterpolator(np.linspace(0.0, 1.0, 5), waypoints)

    def inverse_dynamics(q, qd, qdd):
        return joint_torques(arm, np.atleast_2d(q), np.atleast_2d(qd),
                             np.atleast_2d(qdd))['water'][0]

    torque = toppra.constraint.JointTorqueConstraint(
        inverse_dynamics, np.column_stack([-limits, limits]), np.zeros(arm.dof),
        discretization_scheme=toppra.constraint.DiscretizationType.Collocation)
    grid = np.linspace(0.0, 1.0, 101)
    instance = toppra.algorithm.TOPPRA([torque], path, gridpoints=grid)
    sdd, sd, _ = instance.compute_parameterization(0.0, 0.0)
    assert np.all(np.isfinite(sdd)) and np.all(np.isfinite(sd))
    s = grid[:-1]
    q = path(s)
    qd = path(s, 1) * sd[:-1, None]
    qdd = path(s, 1) * sdd[:, None] + path(s, 2) * sd[:-1, None] ** 2
    ratio = (np.abs(joint_torques(arm, q, qd, qdd)['water']) / limits).max(axis=1)
    assert ratio.max() <= 1.0 + 1e-9
    assert np.mean(np.abs(ratio - 1.0) < 1e-3) >= 0.95


# ------------------------------------------------------------------ bad plans
ARM = load_arm(oracles.arm_path('paper_2link.yaml'))
NAMES = list(ARM.joint_state_names)


@pytest.mark.parametrize('data, field', [
    ({'joint_names': NAMES + ['gripper'], 'points': [
        {'positions': [0, 0, 0], 'time_from_start': 1}]}, 'joint_names: unknown joint(s) gripper'),
    ({'joint_names': NAMES[:1], 'points': [{'positions': [0], 'time_from_start': 1}]},
     'joint_names: missing arm joint(s)'),
    ({'joint_names': NAMES, 'points': [{'positions': [0, 0], 'time_from_start': 1},
                                       {'positions': [1, 0], 'time_from_start': 1}]},
     'points[1].time_from_start'),
    ({'joint_names': NAMES, 'points': [{'positions': [0, 0], 'time_from_start': 2},
                                       {'positions': [1, 0], 'time_from_start': 1}]},
     'points[1].time_from_start'),
    ({'joint_names': NAMES, 'points': [{'positions': [0, float('nan')],
                                        'time_from_start': 1}]}, 'points[0].positions: NaN'),
    ({'joint_names': NAMES, 'points': [{'positions': [0, 0, 1], 'time_from_start': 1}]},
     'points[0].positions: 3 values for 2'),
    ({'joint_names': NAMES, 'points': [{'positions': [0, 0], 'velocities': [1],
                                        'time_from_start': 1}]}, 'points[0].velocities'),
    ({'joint_names': NAMES, 'points': [{'positions': [0, 0], 'time_from_start': {'s': 1}}]},
     'points[0].time_from_start'),
    ({'joint_names': NAMES, 'points': [{'positions': [0, 0], 'accelerations': [0, 0],
                                        'time_from_start': 1}]}, 'points[0].accelerations'),
    ({'joint_names': NAMES, 'points': []}, 'points'),
    ({'joint_names': NAMES, 'points': [{'positions': [0, 0], 'time_from_start': 1}] * 10001},
     'points: 10001 points'),
])
def test_a_bad_plan_is_one_line_naming_the_field(data, field):
    with pytest.raises(PlanError) as error:
        plan_from_data(data, ARM)
    text = str(error.value)
    assert field in text and '\n' not in text


def test_times_in_sec_nanosec_and_the_name_order_of_the_plan():
    plan = plan_from_data({'joint_names': NAMES[::-1], 'points': [
        {'positions': [0.2, 0.1], 'time_from_start': {'sec': 1, 'nanosec': 500_000_000}}]}, ARM)
    assert plan.times[0] == 1.5
    np.testing.assert_array_equal(plan.positions[0], [0.1, 0.2])


def test_joint_torques_refuses_bad_shapes_and_values_with_one_line():
    from uwarm_manip.model.errors import StateError
    q = np.zeros((3, ARM.dof))
    for args, text in (((q, q, q[:, :1]), 'qdd must have shape'),
                       ((q, q[:2], q), 'qd must have 3 rows'),
                       ((q, q, np.full_like(q, np.nan)), 'qdd contains NaN'),
                       ((q, q, np.full_like(q, 1e9)), 'beyond the model')):
        with pytest.raises(StateError) as error:
            joint_torques(ARM, *args)
        assert text in str(error.value) and '\n' not in str(error.value)
    with pytest.raises(StateError):
        joint_torques(ARM, q, q, q, current=[1.0, 2.0])

"""The arm on a moving vehicle in a current (docs/model.md section 7) against a second formulation.

The library runs a Newton-Euler recursion from the base's initial conditions in the water's frame,
nu_0 = [v_B - c_B; w_B], a_0 = [a_B - w_B x (v_B - c_B); alpha_B]. The oracle (test/oracles.py)
is Lagrange's equations of T = 1/2 sum nu_i^T I_i nu_i for the arm behind the base's six
prescribed coordinates, built from 4x4 link transforms and complex-step derivatives; drag by
quadrature of J_point^T f along each cylinder with the points' velocities relative to the water.
Then the properties of section 7 as physics states them, each with its exact counterpart:
Galilean equivalence of current and vehicle velocity (and what it means for a rotating base),
the equivalence principle in air (and the terms by which it fails in water), "without added
mass a current changes only the drag" (and the Munk moment and d'Alembert's zero force in closed
form for one link), zero motion = fixed base, and the energy balance of the whole system.

Inputs are base-frame coordinates (m, s, rad): base_twist [v_B; w_B], base_accel [a_B; alpha_B]
relative to the world, current c_B (water velocity relative to the world), gravity g_B.
"""
import dataclasses

import numpy as np
import oracles
import pytest

from uwarm_manip import evaluate
from uwarm_manip.description.arm import Arm, Joint, Link
from uwarm_manip.description.arm_file import load_arm

RTOL = 1e-9                # against the oracles (their own round-off and quadrature)
ROUND_OFF = 1e-12          # two evaluations of the library that must agree up to rounding
ECHOES = ('q', 'qd', 'current', 'gravity', 'base_twist', 'base_accel')   # inputs, copied out
# The part of the bias due to the base's own motion: by definition it tells a moving base from
# a still one, where every other output is the same (tested in test_vehicle_bias_*).
VEHICLE_SPLIT = ('water/vehicle_bias', 'water/vehicle_bias_fraction', 'air/vehicle_bias',
                 'air/vehicle_bias_fraction')
MEDIA = (('water', True), ('air', False))
TYPES = {
    'R': ['revolute'],
    'P': ['prismatic'],
    'RPRP': ['revolute', 'prismatic', 'revolute', 'prismatic'],
    'PRRPR': ['prismatic', 'revolute', 'revolute', 'prismatic', 'revolute'],
    'RRRRRR': ['revolute'] * 6,
}


# ----------------------------------------------------------------------------------------- helpers
def _vehicle(rng, count):
    """Random vehicle states of a batch: base twist, base acceleration, current, gravity."""
    gravity = rng.normal(size=(count, 3))
    gravity *= 9.81 / np.linalg.norm(gravity, axis=1, keepdims=True)
    return dict(base_twist=np.hstack([rng.uniform(-1.0, 1.0, (count, 3)),
                                      rng.uniform(-0.8, 0.8, (count, 3))]),
                base_accel=np.hstack([rng.uniform(-3.0, 3.0, (count, 3)),
                                      rng.uniform(-2.0, 2.0, (count, 3))]),
                current=rng.uniform(-0.6, 0.6, (count, 3)), gravity=gravity)


def _through_water(base_twist, base_accel, current):
    """Section 7's initial conditions: the base's body twist relative to the water and its
    body-frame rate (d/dt of the twist's components in the rotating base frame; the water's
    velocity is constant in the world, so its components turn at -w x c)."""
    relative = base_twist[:3] - current
    omega = base_twist[3:]
    return (np.concatenate([relative, omega]),
            np.concatenate([base_accel[:3] - np.cross(omega, relative), base_accel[3:]]))


def _field(result, name):
    offset, shape = result.fields[name]
    size = int(np.prod(shape, dtype=int))
    return result.values[..., offset:offset + size]


def _outputs(result, prefix=''):
    """Every output field (not the echoed inputs) whose name starts with `prefix`."""
    return {name: _field(result, name) for name in result.fields
            if name not in ECHOES + VEHICLE_SPLIT and name.startswith(prefix)}


def _assert_same_outputs(got, expected, prefix='', rtol=0.0):
    """All outputs equal: bit for bit (rtol 0) or to `rtol` of each field's largest value."""
    for name, value in _outputs(expected, prefix).items():
        other = _field(got, name)
        if rtol == 0.0:
            np.testing.assert_array_equal(other, value, err_msg=name)
        else:
            scale = np.nanmax(np.abs(value), initial=0.0)
            np.testing.assert_allclose(other, value, rtol=0.0, atol=rtol * scale + 1e-300,
                                       err_msg=name)


def _inertia_scale(arm, q, speed, accel):
    """A natural size of an inertial torque where a reference is ~0: |M| (speed^2 + accel)
    with lengths of ~1 m."""
    return np.abs(oracles.mass_matrix(arm, q)).max() * (speed ** 2 + accel)


# --------------------------------------------------------------------------- 1. second formulation
@pytest.mark.parametrize('label', sorted(TYPES))
def test_vehicle_terms_match_the_lagrangian_behind_six_virtual_base_coordinates(label):
    """C (water and air) = Lagrange's joint rows for the base's prescribed motion through the
    water, G = gradient of the potential with the vehicle's gravity, D = the strip integral with
    the points' velocities relative to the water; J, Jdot qd, M do not see the base motion."""
    rng = np.random.default_rng(sum(map(ord, label)) + 700)
    arm = oracles.random_arm(rng, types=TYPES[label])
    count = 3
    q = rng.uniform(-2.0, 2.0, (count, arm.dof))
    qd = rng.uniform(-1.5, 1.5, (count, arm.dof))
    vehicle = _vehicle(rng, count)
    result = evaluate(arm, q, qd, **vehicle)
    still = evaluate(arm, q, qd, current=np.zeros(3))
    weight = sum(j.link.mass for j in arm.joints) * 9.81
    for k in range(count):
        twist, accel = vehicle['base_twist'][k], vehicle['base_accel'][k]
        current, gravity = vehicle['current'][k], vehicle['gravity'][k]
        nu_0, a_0 = _through_water(twist, accel, current)
        speed = np.abs(qd[k]).max() + np.linalg.norm(nu_0)
        floor = 1e-6 * _inertia_scale(arm, q[k], speed, np.linalg.norm(a_0))
        tilted = dataclasses.replace(arm, gravity=gravity)
        alone = evaluate(arm, q[k], qd[k], **{key: value[k] for key, value in vehicle.items()})
        np.testing.assert_array_equal(alone.values, result.values[k])     # batch = single
        for medium, water in MEDIA:
            terms = result.media[medium]
            expected = oracles.moving_base_coriolis(arm, q[k], qd[k], nu_0, a_0, water)
            assert oracles.relative_error(terms.C[k], expected, floor) < RTOL, medium
            # the vehicle's motion matters here (not a test of a negligible term)
            assert oracles.relative_error(still.media[medium].C[k], expected) > 1e-2, medium
            density = arm.fluid_density if water else 0.0
            assert oracles.relative_error(terms.G[k], oracles.gravity_torques(
                tilted, q[k], density), 1e-6 * weight) < RTOL, medium
            if water:
                drag = oracles.drag_torques(arm, q[k], qd[k], current, base_twist=twist)
                assert oracles.relative_error(terms.D[k], drag) < RTOL
                assert oracles.relative_error(still.media[medium].D[k], drag) > 1e-2
            else:
                assert np.all(terms.D[k] == 0.0)
            np.testing.assert_allclose(terms.bias[k], terms.C[k] + terms.D[k] + terms.G[k],
                                       rtol=0, atol=1e-14 * np.abs(terms.bias[k]).max())
    for name in ('ee_position', 'J', 'Jdot_qd', 'kinematic_measure', 'water/M', 'air/M',
                 'water/inertia_only/measure', 'water/inertia_only/semi_axes',
                 'air/capability/generators', 'air/capability/volume'):
        np.testing.assert_array_equal(_field(result, name), _field(still, name), err_msg=name)


# ------------------------------------------------------------------------- 2. Galilean equivalence
def test_a_base_moving_through_still_water_is_a_still_base_in_the_opposite_current():
    """No rotation: base at v in still water == base at rest in the current -v (any base
    acceleration a_B, alpha_B), every output bit for bit; and == base at v + c in the current c
    (to rounding, v + c - c is not v in floating point). Only v_B - c_B matters."""
    rng = np.random.default_rng(21)
    arm = oracles.random_arm(rng, n=5)
    count = 4
    q, qd = rng.uniform(-2, 2, (count, 5)), rng.uniform(-1.5, 1.5, (count, 5))
    vehicle = _vehicle(rng, count)
    velocity = vehicle['base_twist'][:, :3]
    still_rotation = np.zeros((count, 3))
    common = dict(gravity=vehicle['gravity'], base_accel=vehicle['base_accel'])
    moving = evaluate(arm, q, qd, current=np.zeros((count, 3)),
                      base_twist=np.hstack([velocity, still_rotation]), **common)
    in_current = evaluate(arm, q, qd, current=-velocity, base_twist=np.zeros((count, 6)),
                          **common)
    _assert_same_outputs(in_current, moving)
    both = evaluate(arm, q, qd, current=vehicle['current'],
                    base_twist=np.hstack([velocity + vehicle['current'], still_rotation]),
                    **common)
    _assert_same_outputs(both, moving, rtol=ROUND_OFF)
    assert not np.allclose(moving.media['water'].C, evaluate(
        arm, q, qd, current=np.zeros(3), **common).media['water'].C, rtol=1e-3)


def test_with_rotation_the_equivalence_holds_at_the_instant_of_equal_water_twist_and_rate():
    """A rotating base: the dynamics see only nu_0 = [v_B - c_B; w_B] and a_0 = [a_B - w_B x
    (v_B - c_B); alpha_B]. So 'base at v through still water' equals 'base at rest (its origin
    momentarily still) in the current -v' at the instant when both have the same w, alpha AND
    the same ordinary acceleration a_B of the base origin: then v_B - c_B and a_0 agree, every
    output bit for bit. A vehicle on a steady turn at constant body speed (a_B = w x v, the
    centripetal acceleration) is NOT a base turning in place in a current -v with a_B = 0: the
    two differ by exactly the load of a base acceleration w x v, Lagrange's term
    d(dT/dqd)/dnu_0 . [w x v; 0] (the oracle's momentum at qd = 0, nu_0 = [w x v; 0])."""
    rng = np.random.default_rng(22)
    arm = oracles.random_arm(rng, n=4)
    count = 3
    q, qd = rng.uniform(-2, 2, (count, 4)), rng.uniform(-1.5, 1.5, (count, 4))
    vehicle = _vehicle(rng, count)
    velocity, omega = vehicle['base_twist'][:, :3], vehicle['base_twist'][:, 3:]
    gravity = vehicle['gravity']
    moving = evaluate(arm, q, qd, current=np.zeros((count, 3)), gravity=gravity,
                      base_twist=vehicle['base_twist'], base_accel=vehicle['base_accel'])
    in_current = evaluate(arm, q, qd, current=-velocity, gravity=gravity,
                          base_twist=np.hstack([np.zeros((count, 3)), omega]),
                          base_accel=vehicle['base_accel'])
    _assert_same_outputs(in_current, moving)

    centripetal = np.cross(omega, velocity)
    turning = evaluate(arm, q, qd, current=np.zeros((count, 3)), gravity=gravity,
                       base_twist=vehicle['base_twist'],
                       base_accel=np.hstack([centripetal, np.zeros((count, 3))]))
    in_place = evaluate(arm, q, qd, current=-velocity, gravity=gravity,
                        base_twist=np.hstack([np.zeros((count, 3)), omega]),
                        base_accel=np.zeros((count, 6)))
    for k in range(count):
        for medium, water in MEDIA:
            gap = turning.media[medium].C[k] - in_place.media[medium].C[k]
            load = oracles.moving_base_momentum(arm, q[k], np.zeros(4),
                                                np.concatenate([centripetal[k], np.zeros(3)]),
                                                water)
            assert oracles.relative_error(gap, load) < RTOL, medium
            assert np.abs(load).max() > 1e-2 * np.abs(turning.media[medium].C[k]).max()
        for name in ('D', 'G'):
            np.testing.assert_array_equal(getattr(turning.media['water'], name)[k],
                                          getattr(in_place.media['water'], name)[k])


def test_in_air_neither_the_base_velocity_nor_the_current_matters():
    """A rigid body's loads depend on the accelerations of its points (a_B, w_B, alpha_B and the
    joint motion), never on the velocity of the inertial frame they are measured in: in air C is
    the same for any v_B and c_B, with the base rotating. (A sign slip in a_0's w x (v_B - c_B)
    would show here.) In water v_B - c_B does matter."""
    rng = np.random.default_rng(23)
    arm = oracles.random_arm(rng, n=5)
    count = 4
    q, qd = rng.uniform(-2, 2, (count, 5)), rng.uniform(-1.5, 1.5, (count, 5))
    vehicle = _vehicle(rng, count)
    reference = evaluate(arm, q, qd, current=np.zeros((count, 3)), gravity=vehicle['gravity'],
                         base_twist=np.hstack([np.zeros((count, 3)),
                                               vehicle['base_twist'][:, 3:]]),
                         base_accel=vehicle['base_accel'])
    moving = evaluate(arm, q, qd, **vehicle)
    _assert_same_outputs(moving, reference, prefix='air/', rtol=ROUND_OFF)
    water_gap = oracles.relative_error(moving.media['water'].C, reference.media['water'].C)
    assert water_gap > 1e-2


# ------------------------------------------------------------------------ 3. equivalence principle
def _accelerating_and_heavier(arm, rng, count):
    """(q, qd, base moving at [v; 0] accelerating at [a; 0] under gravity g) and (the same base
    unaccelerated under gravity g - a)."""
    q, qd = rng.uniform(-2, 2, (count, arm.dof)), rng.uniform(-1.5, 1.5, (count, arm.dof))
    vehicle = _vehicle(rng, count)
    twist = np.hstack([vehicle['base_twist'][:, :3], np.zeros((count, 3))])
    accel = np.hstack([vehicle['base_accel'][:, :3], np.zeros((count, 3))])
    accelerating = evaluate(arm, q, qd, current=vehicle['current'], gravity=vehicle['gravity'],
                            base_twist=twist, base_accel=accel)
    heavier = evaluate(arm, q, qd, current=vehicle['current'],
                       gravity=vehicle['gravity'] - accel[:, :3], base_twist=twist,
                       base_accel=np.zeros((count, 6)))
    return q, accel[:, :3], accelerating, heavier


def test_air_means_rho_zero_and_no_added_mass():
    """The air medium is the arm with rho = 0 and no added mass: a rho = 0 copy of the arm
    without added mass gives, in its 'water' medium, the air medium (moving base, current and
    all; M, C, D, G, bias bit for bit, the measures to rounding: the media's decompositions
    may run in another order). A rho = 0 copy that keeps its added-mass matrices is not air: no
    buoyancy and no drag, but the added inertia stays (a given matrix, not scaled by rho)."""
    rng = np.random.default_rng(31)
    arm = oracles.random_arm(rng, n=4)
    q, qd = rng.uniform(-2, 2, (3, 4)), rng.uniform(-1.5, 1.5, (3, 4))
    vehicle = _vehicle(rng, 3)
    dry_air = oracles.without_added_mass(dataclasses.replace(arm, fluid_density=0.0))
    result = evaluate(dry_air, q, qd, **vehicle)
    air = {name[len('air/'):]: value for name, value in _outputs(result, 'air/').items()}
    for name, value in _outputs(result, 'water/').items():
        expected = air[name[len('water/'):]]
        exact = name.count('/') == 1                     # water/M, water/C, ...
        np.testing.assert_allclose(value, expected, rtol=0, err_msg=name, atol=0.0 if exact
                                   else ROUND_OFF * np.nanmax(np.abs(expected), initial=0.0))
    np.testing.assert_array_equal(result.media['air'].C,
                                  evaluate(arm, q, qd, **vehicle).media['air'].C)
    vacuum = evaluate(dataclasses.replace(arm, fluid_density=0.0), q, qd, **vehicle)
    assert np.all(vacuum.media['water'].D == 0.0)
    np.testing.assert_allclose(vacuum.media['water'].G, vacuum.media['air'].G, rtol=1e-14)
    assert not np.allclose(vacuum.media['water'].C, vacuum.media['air'].C, rtol=1e-3)


def test_in_air_an_accelerating_base_is_gravity_minus_its_acceleration():
    """Einstein's equivalence principle: in air, a base accelerating at a_B (w = alpha = 0)
    under gravity g_B loads the joints as an unaccelerated base under g_B - a_B: C + G agree
    (C and G separately do not), and with them the bias and every measure. Also in the 'water'
    medium of a rho = 0 arm without added mass, which is air."""
    rng = np.random.default_rng(32)
    arm = oracles.random_arm(rng, n=5)
    for case in (arm, oracles.without_added_mass(dataclasses.replace(arm, fluid_density=0.0))):
        q, accel, accelerating, heavier = _accelerating_and_heavier(case, rng, 4)
        media = ('air',) if case is arm else ('air', 'water')
        for medium in media:
            a, b = accelerating.media[medium], heavier.media[medium]
            np.testing.assert_allclose(a.C + a.G, b.C + b.G, rtol=0,
                                       atol=ROUND_OFF * np.abs(a.C).max())
            assert np.abs(a.C - b.C).max() > 1e-2 * np.abs(a.C).max()
            assert np.abs(a.G - b.G).max() > 1e-2 * np.abs(a.G).max()
            for part in ('bias', 'inertia_only', 'scaled', 'shifted', 'capability'):
                _assert_same_outputs(accelerating, heavier, prefix=f'{medium}/{part}',
                                     rtol=1e-9)


def test_in_water_the_equivalence_fails_by_the_added_mass_and_buoyancy_the_water_does_not_share():
    """In water, (C + G)(a_B, g_B) - (C + G)(0, g_B - a_B) = sum Jb_i^T MA_i X_i [a_B; 0]
    + sum J_cob,i^T rho V_i a_B: the water does not accelerate with the vehicle, so neither the
    added mass' inertial load nor the buoyancy follows the fictitious gravity (an accelerating
    water would add exactly these, as a pressure gradient and its added-mass reaction). Each
    term from the oracles: the added part of Lagrange's momentum at qd = 0, nu_0 = [a_B; 0],
    and the buoyancy part of the potential's gradient for 'gravity' a_B."""
    rng = np.random.default_rng(33)
    arm = oracles.random_arm(rng, n=4)
    for case in (arm, dataclasses.replace(arm, fluid_density=0.0)):
        q, accel, accelerating, heavier = _accelerating_and_heavier(case, rng, 3)
        a, b = accelerating.media['water'], heavier.media['water']
        gap = (a.C + a.G) - (b.C + b.G)
        for k in range(len(q)):
            push = np.concatenate([accel[k], np.zeros(3)])
            added = (oracles.moving_base_momentum(case, q[k], np.zeros(4), push, True)
                     - oracles.moving_base_momentum(case, q[k], np.zeros(4), push, False))
            along = dataclasses.replace(case, gravity=accel[k])
            buoyancy = (oracles.gravity_torques(along, q[k], case.fluid_density)
                        - oracles.gravity_torques(along, q[k], 0.0))
            assert oracles.relative_error(gap[k], added + buoyancy) < RTOL
            assert np.abs(added).max() > 1e-2 * np.abs(a.C[k]).max()
            if case.fluid_density > 0:
                assert np.abs(buoyancy).max() > 1e-3 * np.abs(a.G[k]).max()
            else:
                assert np.all(buoyancy == 0.0)


# ----------------------------------------------------------------------- 4. current and added mass
def test_without_added_mass_a_current_changes_only_the_drag():
    """No added mass: C, G (and M, J) in water are the same with and without a current, for any
    vehicle motion (the rigid body is Galilean-invariant); D changes, and is the oracle's.
    With added mass the same current changes C as well."""
    rng = np.random.default_rng(41)
    arm = oracles.random_arm(rng, n=5)
    count = 4
    q, qd = rng.uniform(-2, 2, (count, 5)), rng.uniform(-1.5, 1.5, (count, 5))
    vehicle = _vehicle(rng, count)
    calm = dict(vehicle, current=np.zeros((count, 3)))
    rigid = oracles.without_added_mass(arm)
    flowing, still = evaluate(rigid, q, qd, **vehicle), evaluate(rigid, q, qd, **calm)
    for medium, _ in MEDIA:
        np.testing.assert_allclose(flowing.media[medium].C, still.media[medium].C, rtol=0,
                                   atol=ROUND_OFF * np.abs(still.media[medium].C).max())
        np.testing.assert_array_equal(flowing.media[medium].G, still.media[medium].G)
        np.testing.assert_array_equal(flowing.media[medium].M, still.media[medium].M)
    assert oracles.relative_error(flowing.media['water'].D, still.media['water'].D) > 1e-2
    for k in range(count):
        expected = oracles.drag_torques(rigid, q[k], qd[k], vehicle['current'][k],
                                        base_twist=vehicle['base_twist'][k])
        assert oracles.relative_error(flowing.media['water'].D[k], expected) < RTOL
    with_added = evaluate(arm, q, qd, **vehicle).media['water'].C
    assert oracles.relative_error(with_added, evaluate(arm, q, qd, **calm).media['water'].C) \
        > 1e-2


def _single_link_arm(kind, added_mass, axis=(0.0, 0.0, 1.0)):
    """One joint at the base origin, its link frame = the joint frame (origin on the axis), an
    off-axis COM, a displaced volume, no drag cylinders."""
    link = Link(mass=2.0, com=np.array([0.3, -0.1, 0.05]), inertia=np.diag([0.02, 0.05, 0.04]),
                volume=1.5e-3, cob=np.array([0.25, -0.05, 0.0]), added_mass=added_mass)
    joint = Joint('j0', kind, np.eye(4), np.array(axis), np.eye(4), 100.0, link)
    return Arm(name='one link', base_frame='base', gravity=np.array([0.0, 0.0, -9.81]),
               task_space=('x', 'y', 'z'), tool=np.array([0.5, 0.0, 0.0]), fluid_density=1000.0,
               current=np.zeros(3), joints=(joint,))


def test_munk_moment_of_one_revolute_link_in_a_current_closed_form():
    """A link turning about z (its frame's origin on the axis) with added mass diag(m11 .. m66)
    in its frame, in the current c = s [cos psi, sin psi, 0] + [0, 0, c_z], at any qd: the
    water's velocity in the link frame is -R^T c, T = 1/2 (m11 s^2 cos^2(q - psi) + m22 s^2
    sin^2(q - psi) + m33 c_z^2 + m66 qd^2) + rigid terms that do not depend on q, so
    C = -dT/dq = 1/2 s^2 (m11 - m22) sin 2(q - psi): the Munk moment (with m11 < m22 it turns
    the link broadside to the flow, q - psi -> +-90 deg, where T is largest). In air, and with
    m11 = m22, C = 0."""
    m11, m22 = 0.4, 3.1
    arm = _single_link_arm('revolute', np.diag([m11, m22, 1.7, 0.02, 0.03, 0.05]))
    s, psi, c_z = 0.8, 0.6, -0.3
    current = np.array([s * np.cos(psi), s * np.sin(psi), c_z])
    q = np.linspace(-3.0, 3.0, 13)[:, None]
    qd = np.linspace(-2.0, 2.0, 13)[:, None]
    result = evaluate(arm, q, qd, current=current)
    munk = 0.5 * s ** 2 * (m11 - m22) * np.sin(2.0 * (q[:, 0] - psi))
    np.testing.assert_allclose(result.media['water'].C[:, 0], munk, rtol=0, atol=1e-14)
    np.testing.assert_allclose(result.media['air'].C[:, 0], 0.0, rtol=0, atol=1e-14)
    # the fluid's torque -C turns the link away from q = psi, toward broadside
    assert evaluate(arm, [psi + 0.1], [0.0], current=current).media['water'].C[0] < 0
    # the same flow, made by the base moving the other way through still water
    moving = evaluate(arm, q, qd, current=np.zeros(3),
                      base_twist=np.concatenate([-current, np.zeros(3)]))
    np.testing.assert_allclose(moving.media['water'].C[:, 0], munk, rtol=0, atol=1e-14)
    round_link = _single_link_arm('revolute', np.diag([m22, m22, 1.7, 0.02, 0.03, 0.05]))
    np.testing.assert_allclose(evaluate(round_link, q, qd, current=current).media['water'].C,
                               0.0, rtol=0, atol=1e-14)


def test_a_translating_link_feels_no_current_dalembert():
    """d'Alembert: a body translating at constant velocity through ideal fluid feels no force,
    whatever its added-mass matrix (general symmetric 6x6, coupling terms included). One
    prismatic joint (link does not rotate) in a current, base at rest: C = 0 at any q, qd, in
    water and air; the flow only leaves a moment (v x p, the Munk couple) that the prismatic
    joint does not feel."""
    rng = np.random.default_rng(44)
    factor = rng.normal(size=(6, 6))
    added = factor @ factor.T
    arm = _single_link_arm('prismatic', added, axis=rng.normal(size=3))
    q = rng.uniform(-1, 1, (6, 1))
    qd = rng.uniform(-2, 2, (6, 1))
    current = rng.uniform(-1, 1, (6, 3))
    result = evaluate(arm, q, qd, current=current)
    scale = np.abs(added).max() * 4.0
    for medium, _ in MEDIA:
        np.testing.assert_allclose(result.media[medium].C, 0.0, rtol=0, atol=1e-14 * scale)
    # the same link turning (revolute about the same axis) does feel it
    turning = _single_link_arm('revolute', added, axis=arm.joints[0].axis)
    assert np.abs(evaluate(turning, q, qd, current=current).media['water'].C).max() > 0.1


# ---------------------------------------------------------------------------------- 5. zero motion
def test_explicit_zero_motion_is_bit_identical_to_the_fixed_base():
    """base_twist = base_accel = 0, current and gravity = the arm's own: the same bits as leaving
    them out (single samples and batches, inputs broadcast or per sample)."""
    rng = np.random.default_rng(51)
    arm = oracles.random_arm(rng, n=4)
    q, qd = rng.uniform(-2, 2, (5, 4)), rng.uniform(-1.5, 1.5, (5, 4))
    explicit = dict(current=arm.current, gravity=arm.gravity, base_twist=np.zeros(6),
                    base_accel=np.zeros(6))
    per_sample = {key: np.tile(value, (5, 1)) for key, value in explicit.items()}
    default = evaluate(arm, q, qd)
    np.testing.assert_array_equal(evaluate(arm, q, qd, **explicit).values, default.values)
    np.testing.assert_array_equal(evaluate(arm, q, qd, **per_sample).values, default.values)
    for k in range(5):
        np.testing.assert_array_equal(evaluate(arm, q[k], qd[k], **explicit).values,
                                      default.values[k])


@pytest.mark.parametrize('name', ['paper_2link.yaml', 'rov_arm_6dof.yaml'])
def test_zero_motion_in_still_water_is_sections_3_and_4(name):
    """A bundled arm file (still water): explicit zero current and motion and the file's gravity
    give the file's defaults bit for bit, and the fixed-base oracles (Christoffel C of M,
    potential gradient G, strip drag D with still water)."""
    arm = load_arm(oracles.arm_path(name))
    rng = np.random.default_rng(len(name))
    q = rng.uniform(-2, 2, (2, arm.dof))
    qd = rng.uniform(-1.5, 1.5, (2, arm.dof))
    default = evaluate(arm, q, qd)
    zero = evaluate(arm, q, qd, current=np.zeros(3), gravity=arm.gravity,
                    base_twist=np.zeros(6), base_accel=np.zeros(6))
    np.testing.assert_array_equal(zero.values, default.values)
    for k in range(2):
        for medium, water in MEDIA:
            terms = zero.media[medium]
            floor = 1e-6 * _inertia_scale(arm, q[k], np.abs(qd[k]).max(), 0.0)
            assert oracles.relative_error(terms.C[k], oracles.coriolis(arm, q[k], qd[k], water),
                                          floor) < RTOL
            density = arm.fluid_density if water else 0.0
            assert oracles.relative_error(terms.G[k],
                                          oracles.gravity_torques(arm, q[k], density)) < RTOL
        assert oracles.relative_error(zero.media['water'].D[k], oracles.drag_torques(
            arm, q[k], qd[k], np.zeros(3))) < RTOL


# ------------------------------------------------------------------------------- 6. energy balance
def _steady_motion(arm, kind, rng):
    """A base motion with a constant body twist nu_0 through still water and gravity constant in
    the base frame: 'straight' (constant velocity, no rotation) or 'yawing' (constant body
    velocity while turning about the vertical, w || g_B, so g_B stays put; its origin then
    accelerates at a_B = w x v, and a_0 = a_B - w x v = 0)."""
    velocity = rng.uniform(-1.0, 1.0, 3)
    omega = np.zeros(3) if kind == 'straight' else \
        -0.7 * arm.gravity / np.linalg.norm(arm.gravity)
    return dict(current=np.zeros(3), gravity=arm.gravity,
                base_twist=np.concatenate([velocity, omega]),
                base_accel=np.concatenate([np.cross(omega, velocity), np.zeros(3)]))


def _acceleration(arm, q, qd, motion):
    terms = evaluate(arm, q, qd, **motion).media['water']
    return -np.linalg.solve(terms.M, terms.bias[..., None])[..., 0]


@pytest.mark.parametrize('kind', ['straight', 'yawing'])
def test_energy_balance_with_the_base_moving_through_still_water(kind):
    """Dry arm (no drag) with general added mass and buoyancy, tau = 0, base on a steady motion
    (constant nu_0). With every twist relative to the water, T(q, qd; nu_0) and V(q) have no
    explicit time, so Lagrange's equations keep Jacobi's integral
    E = qd . dT/dqd - T + V = (T + V) - nu_0 . P_0 (P_0 = dT/dnu_0, the arm's momentum seen by
    the base) constant: the power balance of the whole system is d/dt (T + V) = qd . tau +
    nu_0 . dP_0/dt, the last term the power of the drive that keeps the base on its motion (net
    of the work of gravity and buoyancy on the base's own displacement, which no joint feels).
    Checked (a) at single states: dE/dt = dE/dq . qd + dE/dqd . qdd = 0 with the library's
    qdd = -M^-1 (C + G), the time derivative exact by one complex step along (qd, qdd);
    (b) along an RK4 trajectory: the drive's work nu_0 . Delta P_0 = Delta (T + V), which is far
    from 0. The same checks with the base motion left out of the library's C fail by orders of
    magnitude."""
    rng = np.random.default_rng(61 if kind == 'straight' else 62)
    arm = oracles.without_cylinders(oracles.random_arm(rng, n=4))
    motion = _steady_motion(arm, kind, rng)
    nu_0 = motion['base_twist']
    ignored = dict(motion, base_twist=np.zeros(6), base_accel=np.zeros(6))
    step = oracles.COMPLEX_STEP

    def energy_rate(q, qd, qdd):
        return np.imag(oracles.moving_base_jacobi_integral(arm, q + 1j * step * qd,
                                                           qd + 1j * step * qdd, nu_0)) / step

    for _ in range(3):
        q, qd = rng.uniform(-2, 2, 4), rng.uniform(-1.5, 1.5, 4)
        terms = evaluate(arm, q, qd, **motion).media['water']
        power = np.abs(qd * terms.bias).sum()            # size of the joints' power, W
        assert abs(energy_rate(q, qd, _acceleration(arm, q, qd, motion))) < 1e-11 * power
        assert abs(energy_rate(q, qd, _acceleration(arm, q, qd, ignored))) > 1e-3 * power

    def balance(motion_used, steps=150, dt=2e-3):
        """Over an RK4 run (0.3 s) of the library's qdd under `motion_used`: Delta (T + V),
        the drive's work nu_0 . Delta P_0 and a scale (the arm's kinetic energy relative to
        the base, at both ends), all in J."""
        q0, qd0 = rng.uniform(-1.5, 1.5, 4), rng.uniform(-1.0, 1.0, 4)
        qs, qds = oracles.rk4(lambda x, v: _acceleration(arm, x, v, motion_used), q0, qd0, dt,
                              steps)
        q, qd = qs[-1], qds[-1]

        def parts(q, qd):                       # T + V and nu_0 . P_0 = 2 T - qd . dT/dqd
            kinetic = oracles.moving_base_kinetic_energy(arm, q, qd, nu_0)
            joint_momentum = oracles.moving_base_momentum(arm, q, qd, nu_0)
            return (kinetic + oracles.potential_energy(arm, q, arm.fluid_density),
                    2.0 * kinetic - qd @ joint_momentum)

        (start, base_start), (end, base_end) = parts(q0, qd0), parts(q, qd)
        gained, work = end - start, base_end - base_start
        scale = oracles.kinetic_energy(arm, q0, qd0) + oracles.kinetic_energy(arm, q, qd)
        return gained, work, scale

    gained, work, scale = balance(motion)
    # RK4's own error here is ~2e-12 of the scale (15-fold less at half the step); the drive's
    # work is ~0.04-0.4 of it; leaving the base motion out of C breaks the balance by ~1e-3
    assert abs(gained - work) < 1e-9 * scale, (gained - work) / scale
    assert abs(work) > 1e-2 * scale
    gained, work, scale = balance(ignored)
    assert abs(gained - work) > 1e-4 * scale


def test_vehicle_bias_is_the_bias_minus_the_still_base_bias():
    """vehicle_bias = bias(moving base) - bias(still base, same current and gravity), per
    medium, and its fraction the largest |share| of a joint's torque limit; exactly 0 (not
    round-off) for a still base, whatever the current."""
    rng = np.random.default_rng(31)
    arm = oracles.random_arm(rng, n=5)
    count = 6
    q, qd = rng.uniform(-2, 2, (count, 5)), rng.uniform(-1.5, 1.5, (count, 5))
    vehicle = _vehicle(rng, count)
    moving = evaluate(arm, q, qd, **vehicle)
    still = evaluate(arm, q, qd, current=vehicle['current'], gravity=vehicle['gravity'])
    limits = np.array([j.effort_limit for j in arm.joints])
    for medium, _ in MEDIA:
        a, b = moving.media[medium], still.media[medium]
        expected = a.bias - b.bias
        np.testing.assert_allclose(a.vehicle_bias, expected, rtol=0,
                                   atol=1e-12 * np.abs(a.bias).max())
        assert np.abs(a.vehicle_bias).max() > 1e-3 * np.abs(a.bias).max()
        np.testing.assert_allclose(a.vehicle_bias_fraction,
                                   np.abs(a.vehicle_bias / limits).max(axis=1), rtol=1e-13)
        assert np.all(b.vehicle_bias == 0.0) and np.all(b.vehicle_bias_fraction == 0.0)

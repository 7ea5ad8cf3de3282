"""Energy balance of the equation of motion M qdd + C qd + D + G = tau with tau = 0.

Oracle: the total energy E = 1/2 qd^T M qd + V(q) from test/oracles.py (kinetic energy incl.
added mass in water, potential of weight and buoyancy), independent of the library's C and G.
Without drag E is conserved along an RK4 trajectory of the library's qdd = -M^-1 h (relative
drift only the integrator's); with drag it falls, at the rate dE/dt = -qd^T D.
"""
import dataclasses

import numpy as np
import oracles
import pytest

from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.model.evaluation import evaluate


def _acceleration(arm, medium, q, qd):
    terms = evaluate(arm, q, qd).media[medium]
    return -np.linalg.solve(terms.M, terms.bias[..., None])[..., 0]


def _simulate(arm, medium, q, qd, dt, steps):
    """RK4 of (q, qd)' = (qd, -M^-1 h) for a batch of states; returns the trajectory
    (steps + 1, N, n) of q and qd and the drag power qd^T D at every step point."""
    qs, qds = oracles.rk4(lambda x, v: _acceleration(arm, medium, x, v), q, qd, dt, steps)
    drag = evaluate(arm, qs.reshape(-1, arm.dof), qds.reshape(-1, arm.dof)).media[medium].D
    return qs, qds, np.einsum('skj,skj->sk', qds, drag.reshape(qds.shape))


def _energy(arm, medium, q, qd):
    return np.array([oracles.total_energy(arm, q_k, qd_k, medium == 'water')
                     for q_k, qd_k in zip(q, qd)])


CASES = [('paper_2link.yaml', 'air'), ('paper_2link.yaml', 'water'),
         ('rov_arm_6dof.yaml', 'air'), ('rov_arm_6dof.yaml', 'water'),
         ('random RPRP arm', 'air'), ('random RPRP arm', 'water')]


def _case_arm(name):
    """The arm in still water (a current does work on the arm through its added mass)."""
    if name.startswith('random'):      # general PSD added mass, prismatic joints, buoyancy
        arm = oracles.random_arm(np.random.default_rng(5), n=4)
    else:
        arm = load_arm(oracles.arm_path(name))
    return dataclasses.replace(arm, current=np.zeros(3))


@pytest.mark.parametrize('name, medium', CASES)
def test_energy_is_conserved_without_drag(name, medium):
    arm = oracles.without_cylinders(_case_arm(name))
    rng = np.random.default_rng(len(name))
    q0 = rng.uniform(-1.5, 1.5, (3, arm.dof))
    qd0 = rng.uniform(-1.0, 1.0, (3, arm.dof))
    q, qd, power = _simulate(arm, medium, q0, qd0, dt=1e-3, steps=150)
    assert np.all(power == 0.0)
    start, end = _energy(arm, medium, q[0], qd[0]), _energy(arm, medium, q[-1], qd[-1])
    kinetic = np.max([[oracles.kinetic_energy(arm, a, b, medium == 'water')
                       for a, b in zip(qk, vk)] for qk, vk in zip(q[::15], qd[::15])], axis=0)
    assert np.all(kinetic > 0.1)                                  # J: the arms really move
    # RK4 drift here is ~1e-9 of the kinetic energy (it falls 16-fold per halved step, so it is
    # the integrator's); a non-conservative model term would show at ~1e-3 or more.
    assert np.all(np.abs(end - start) < 1e-8 * kinetic), (end - start) / kinetic


@pytest.mark.parametrize('name', ['paper_2link.yaml', 'rov_arm_6dof.yaml'])
def test_drag_dissipates_energy_at_the_rate_of_its_power(name):
    """E(T) - E(0) = -int_0^T qd^T D dt (composite Simpson over the step points) and E falls."""
    arm = load_arm(oracles.arm_path(name))
    rng = np.random.default_rng(7)
    q0 = rng.uniform(-1.5, 1.5, (2, arm.dof))
    qd0 = rng.uniform(-2.0, 2.0, (2, arm.dof))
    steps, dt = 120, 2e-3
    q, qd, power = _simulate(arm, 'water', q0, qd0, dt=dt, steps=steps)
    energy = np.array([_energy(arm, 'water', q[k], qd[k]) for k in range(0, steps + 1, 10)])
    assert np.all(np.diff(energy, axis=0) < 0)
    simpson = np.ones(steps + 1)
    simpson[1:-1:2], simpson[2:-1:2] = 4.0, 2.0
    dissipated = dt / 3.0 * simpson @ power
    assert np.all(dissipated > 0)
    np.testing.assert_allclose(energy[0] - energy[-1], dissipated, rtol=1e-6)


def test_instantaneous_energy_rate_is_minus_drag_power():
    """At any state: dE/dt = qd^T M qdd + 1/2 qd^T Mdot qd + dV/dq qd = -qd^T D exactly, with
    Mdot and dV/dq from the oracle and qdd, D from the library (random arm, with current off)."""
    rng = np.random.default_rng(17)
    arm = oracles.random_arm(rng, n=5)
    for _ in range(3):
        q, qd = rng.uniform(-2, 2, 5), rng.uniform(-1.5, 1.5, 5)
        result = evaluate(arm, q, qd, current=np.zeros(3))
        for medium, water in (('water', True), ('air', False)):
            terms = result.media[medium]
            qdd = -np.linalg.solve(terms.M, terms.bias)
            density = arm.fluid_density if water else 0.0
            rate = (qd @ oracles.mass_matrix(arm, q, water) @ qdd
                    + 0.5 * qd @ oracles.mass_matrix_rate(arm, q, qd, water) @ qd
                    + oracles.gravity_torques(arm, q, density) @ qd)
            scale = np.abs(qd * terms.G).sum() + np.abs(qd * terms.C).sum() + 1.0
            assert rate == pytest.approx(-qd @ terms.D, abs=1e-11 * scale)

"""Morison strip drag (docs/model.md sections 2-3) against brute-force quadrature.

Oracles: mpmath.quad in 20 digits, split at the minimum of |w_n|, for the normal-flow moments
I_k = int_0^1 s^k |a + s b| (a + s b) ds; a tanh-sinh quadrature of J_point^T f(x) along every
cylinder (split at the |w_n| minimum, itself checked against mpmath and for convergence) for the
assembled joint torques D; Galilean invariance (current = relative velocity) and oddness.
"""
import dataclasses

import numpy as np
import oracles
import pytest

from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.model._core import normal_flow_moments
from uwarm_manip.model.evaluation import evaluate

MOMENT_RTOL = 1e-12


def _flow_cases():
    """(label, a, b): w_n(s) = a + s b with the |w_n| minimum s* placed and sized on purpose."""
    rng = np.random.default_rng(18)
    cases = [('pure translation', [0.3, -1.2, 0.5], [0.0, 0.0, 0.0]),
             ('pure rotation about the start', [0.0, 0.0, 0.0], [0.4, -1.0, 2.0]),
             ('zero in the middle, 1-D', [-1.0, 0.0, 0.0], [2.0, 0.0, 0.0]),
             ('zero at the far end', [-1.0, 2.0, 0.5], [1.0, -2.0, -0.5]),
             ('tiny rotation on a translation', [1.0, 0.5, 0.0], [1e-12, 0.0, 3e-13]),
             ('tiny everything', [3e-9, -1e-9, 0.0], [-6e-9, 1e-9, 1e-9])]
    for k in range(7):
        b = rng.normal(size=3)
        side = np.cross(b, rng.normal(size=3))
        side /= np.linalg.norm(side)
        s_star = [0.5, 0.0, 1.0, 0.37, -0.3, 1.4, 0.999][k]
        for h in (0.0, 1e-13, 1e-7, 1e-3, 0.3, 3.0, 100.0):
            a = -s_star * b + h * np.linalg.norm(b) * side
            cases.append((f's*={s_star} h={h:g}', a, b))
    # branch points s* +- i h on Bernstein ellipses of [0, 1] with parameter rho around the
    # library's closed-form / Gauss-Legendre switch (rho = 4): the hardest cases for either side
    b = np.array([0.3, -1.0, 0.7])
    side = np.cross(b, [1.0, 0.0, 0.0])
    side /= np.linalg.norm(side)
    for rho in (1.5, 2.01, 3.0, 3.999, 4.0001, 4.5, 6.0, 10.0):
        for angle in (0.05, 0.8, 1.5, 2.6):
            z = 0.5 * (rho * np.exp(1j * angle) + np.exp(-1j * angle) / rho)   # in [-1, 1] units
            s_star, h = 0.5 * (z.real + 1.0), 0.5 * abs(z.imag)
            cases.append((f'ellipse rho={rho} angle={angle}',
                          -s_star * b + h * np.linalg.norm(b) * side, b))
    return cases


def test_normal_flow_moments_match_mpmath():
    cases = _flow_cases()
    a = np.array([c[1] for c in cases], dtype=float)
    b = np.array([c[2] for c in cases], dtype=float)
    got = normal_flow_moments(a, b)
    assert got.shape == (len(cases), 2, 3)
    for k, (label, a_k, b_k) in enumerate(cases):
        reference = oracles.mp_normal_flow_moments(a_k, b_k)
        assert oracles.relative_error(got[k], reference) < MOMENT_RTOL, label
        # one pair at a time too (small batches may take another code path)
        alone = normal_flow_moments(np.asarray(a_k, float), np.asarray(b_k, float))
        assert oracles.relative_error(alone, reference) < MOMENT_RTOL, label


def test_normal_flow_moments_keep_leading_shape_and_scale_exactly():
    """(..., 3) in, (..., 2, 3) out; I_k(t a, t b) = t |t| I_k(a, b)."""
    rng = np.random.default_rng(2)
    a, b = rng.normal(size=(4, 5, 3)), rng.normal(size=(4, 5, 3))
    got = normal_flow_moments(a, b)
    assert got.shape == (4, 5, 2, 3)
    np.testing.assert_allclose(normal_flow_moments(-2.0 * a, -2.0 * b), -4.0 * got, rtol=1e-13,
                               atol=1e-15)
    np.testing.assert_allclose(got[1, 2], normal_flow_moments(a[1, 2], b[1, 2]), rtol=1e-14)


def test_the_drag_oracle_quadrature_is_converged():
    """The tanh-sinh rule the D oracle uses reproduces mpmath on kink cases and does not change
    when its step is halved (so it is converged to round-off)."""
    for label, a, b in _flow_cases()[:20]:
        a, b = np.asarray(a, float), np.asarray(b, float)
        split = oracles.affine_minimum(a, b)

        def moments(s, a=a, b=b):
            w = a[None, :] + s[:, None] * b[None, :]
            f = np.linalg.norm(w, axis=1)[:, None] * w
            return np.stack([f, s[:, None] * f], 1)

        reference = oracles.mp_normal_flow_moments(a, b)
        fine = oracles.integrate_split(moments, split, oracles.tanh_sinh_rule(1.0 / 64.0, 5.0))
        coarse = oracles.integrate_split(moments, split)
        assert oracles.relative_error(coarse, reference) < 1e-13, label
        assert oracles.relative_error(coarse, fine) < 1e-13, label


@pytest.fixture(scope='module')
def paper_arm():
    return load_arm(oracles.arm_path('paper_2link.yaml'))


@pytest.mark.parametrize('q2, qd', [
    (0.0, [0.5, -1.5]),      # stretched: link 2's normal velocity is exactly 0 at its middle
    (1e-9, [0.5, -1.5]),     # almost stretched: |w_n| has a minimum of ~1e-9 m/s there
    (0.0, [1.0, -1.0]),      # zero exactly at link 2's far end (the tip)
    (0.0, [0.7, -0.7 / (1 + 1e-10) - 0.7]),  # zero 1e-10 inside the tip
    (1.2, [0.7, 0.7]), (1.2, [-0.7, -0.7]), (2.0, [0.7, -0.7]),
    (0.3, [1e-8, 2e-8]),     # nearly at rest
])
def test_paper_arm_drag_near_the_kink_matches_brute_force(paper_arm, q2, qd):
    q = [-0.4, q2]
    got = evaluate(paper_arm, q, qd).media['water'].D
    reference = oracles.drag_torques(paper_arm, q, qd, np.zeros(3))
    assert oracles.relative_error(got, reference) < 1e-12


def test_stretched_arm_with_zero_flow_mid_link_by_hand(paper_arm):
    """q2 = 0, qd = [0.5, -1.5]: at distance x along link 2 the normal speed is
    0.5 (1 + x) - 1.5 x = (1 - 2x)/2, zero at x = 1/2; link 1 moves at 0.5 x'. By hand
    (u = 1 - 2x): int_0^1 x |1-2x|(1-2x) dx = -1/8 and int_0^1 |1-2x|(1-2x) dx = 0, so joint 2
    gets gain (-1/8)/4 and joint 1 gets that plus link 1's int_0^1 x' (0.5 x')^2 dx' = 1/16."""
    got = evaluate(paper_arm, [0.3, 0.0], [0.5, -1.5]).media['water'].D
    gain = 1000.0 * 1.1 * 0.1
    d2 = gain * (-1.0 / 32.0)
    d1 = gain * (1.0 / 16.0) + d2
    np.testing.assert_allclose(got, [d1, d2], rtol=1e-13)


def test_random_arm_drag_with_current_matches_brute_force():
    rng = np.random.default_rng(99)
    arm = oracles.random_arm(rng, n=4)
    q = rng.uniform(-2, 2, (4, 4))
    qd = rng.uniform(-1, 1, (4, 4)) * np.array([[1.0], [1.0], [1e-6], [0.0]])   # incl. at rest
    current = rng.uniform(-0.5, 0.5, (4, 3))
    got = evaluate(arm, q, qd, current=current).media['water'].D
    for k in range(4):
        reference = oracles.drag_torques(arm, q[k], qd[k], current[k])
        assert oracles.relative_error(got[k], reference) < 1e-11


def _gantry_arm(rng):
    """Three prismatic joints along random independent axes (a gantry without cylinders)
    carrying two revolute links with cylinders: the gantry translates the whole wet arm."""
    arm = oracles.random_arm(rng, types=['prismatic'] * 3 + ['revolute'] * 2)
    dry = [dataclasses.replace(j, link=dataclasses.replace(j.link, cylinders=()))
           for j in arm.joints[:3]]
    return dataclasses.replace(arm, joints=tuple(dry) + arm.joints[3:])


def test_current_acts_as_relative_velocity():
    """Galilean invariance: moving the gantry at joint rates d in a current c = A d (A: world
    gantry axes) gives the same drag as moving at qd - d in still water, rotating links too."""
    rng = np.random.default_rng(21)
    arm = _gantry_arm(rng)
    q = rng.uniform(-1.0, 1.0, (6, 5))
    qd = rng.uniform(-1, 1, (6, 5))
    current = rng.uniform(-1, 1, (6, 3))
    axes = evaluate(arm, q, qd).J[:, :, :3]        # tool Jacobian columns of the gantry = axes
    shift = np.linalg.solve(axes, current[..., None])[..., 0]
    relative = qd - np.concatenate([shift, np.zeros((6, 2))], 1)
    with_current = evaluate(arm, q, qd, current=current).media['water'].D
    still = evaluate(arm, q, relative, current=np.zeros(3)).media['water'].D
    np.testing.assert_allclose(with_current, still, rtol=1e-12, atol=1e-12 * np.abs(still).max())
    at_rest = evaluate(arm, q, np.zeros((6, 5)), current=current).media['water'].D
    moving = evaluate(arm, q, -np.concatenate([shift, np.zeros((6, 2))], 1),
                      current=np.zeros(3)).media['water'].D
    np.testing.assert_allclose(at_rest, moving, rtol=1e-12, atol=1e-12 * np.abs(moving).max())
    assert np.all(np.einsum('kj,kj->k', at_rest[:, :3], shift) < 0)  # pushed along c


@pytest.mark.parametrize('motion', ['pure translation', 'nearly pure translation',
                                    'pure rotation', 'mixed'])
@pytest.mark.parametrize('with_current', [False, True])
def test_gantry_arm_drag_matches_brute_force(motion, with_current):
    """Wet links that only translate (gantry moving, wrist still), almost only translate (wrist
    rates 1e-9 rad/s: |w_n| nearly constant along each cylinder), only rotate, or both."""
    rng = np.random.default_rng(31)
    arm = _gantry_arm(rng)
    q = rng.uniform(-1.0, 1.0, (3, 5))
    gantry, wrist = {'pure translation': (1.0, 0.0), 'nearly pure translation': (1.0, 1e-9),
                     'pure rotation': (0.0, 1.0), 'mixed': (1.0, 1.0)}[motion]
    qd = rng.uniform(-1, 1, (3, 5)) * np.array([gantry] * 3 + [wrist] * 2)
    current = rng.uniform(-0.5, 0.5, (3, 3)) if with_current else np.zeros((3, 3))
    got = evaluate(arm, q, qd, current=current).media['water'].D
    for k in range(3):
        reference = oracles.drag_torques(arm, q[k], qd[k], current[k])
        assert oracles.relative_error(got[k], reference) < 1e-12, k


def test_translating_cylinder_closed_form():
    """A cylinder translating at velocity v normal to its axis: D = rho Cd r L |v| v along v."""
    arm = load_arm(oracles.arm_path('paper_2link.yaml'))
    # still arm, current along -y (normal to both links at q = 0): force on each link along -y
    result = evaluate(arm, [0.0, 0.0], [0.0, 0.0], current=[0.0, -0.8, 0.0])
    force = 1000.0 * 1.1 * 0.1 * 1.0 * 0.8 * 0.8         # N per link, pushing along -y
    # holding torques about z of a uniform load along each link: joint 2 F * 0.5, joint 1 F * 2
    np.testing.assert_allclose(result.media['water'].D, [2.0 * force, 0.5 * force], rtol=1e-13)


def test_drag_is_odd_and_dissipative():
    """D(q, -qd, -c) = -D(q, qd, c); with zero current the drag power qd^T D >= 0."""
    rng = np.random.default_rng(12)
    arm = oracles.random_arm(rng, n=5)
    q = rng.uniform(-3, 3, (200, 5))
    qd = rng.uniform(-2, 2, (200, 5))
    current = rng.uniform(-1, 1, (200, 3))
    forward = evaluate(arm, q, qd, current=current).media['water'].D
    backward = evaluate(arm, q, -qd, current=-current).media['water'].D
    np.testing.assert_allclose(backward, -forward, rtol=1e-13, atol=1e-13 * np.abs(forward).max())
    still = evaluate(arm, q, qd, current=np.zeros(3)).media['water'].D
    power = np.einsum('kj,kj->k', qd, still)
    assert np.all(power >= 0.0)
    assert np.all(power[np.abs(qd).sum(1) > 0.1] > 0.0)


def test_no_drag_in_air_and_with_zero_density():
    arm = load_arm(oracles.arm_path('rov_arm_6dof.yaml'))
    result = evaluate(arm, np.full(6, 0.3), np.full(6, 0.8), current=[0.5, 0.0, 0.0])
    assert np.all(result.media['air'].D == 0.0)
    assert np.all(result.media['water'].D[:5] != 0.0)
    # The wrist-roll link's cylinder lies on the roll axis: its cross-flow forces act on that
    # line, so they have no moment about it.
    assert result.media['water'].D[5] == 0.0


@pytest.mark.parametrize('rate', [0.7, 1.5])
def test_paper_figures_drag_opposes_tip_velocity(paper_arm, rate):
    """docs/model.md section 5 (Figs. 7, 9, 11): the drag part of the centre shift -J M^-1 D points
    against the tip velocity J qd (cosine below -0.85) at x = 0.2 ... 1.8, and from x = 0.8 on
    it is smallest for [w, -w] (link 2 moves slowly relative to the water)."""
    x = np.arange(0.2, 1.81, 0.2)
    q2 = 2.0 * np.arccos(x / 2.0)
    q = np.stack([-q2 / 2.0, q2], 1)
    sizes = []
    for qd in ([rate, rate], [-rate, -rate], [rate, -rate]):
        qd = np.broadcast_to(qd, q.shape)
        result = evaluate(paper_arm, q, qd)
        water = result.media['water']
        accel = np.linalg.solve(water.M, water.D[..., None])[..., 0]
        shift = -np.einsum('kij,kj->ki', result.J, accel)
        tip_velocity = np.einsum('kij,kj->ki', result.J, qd)
        cosine = np.einsum('ki,ki->k', shift, tip_velocity) / (
            np.linalg.norm(shift, axis=1) * np.linalg.norm(tip_velocity, axis=1))
        assert np.all(cosine < -0.85), (qd[0], cosine)
        sizes.append(np.linalg.norm(shift, axis=1))
    beyond = x >= 0.8 - 1e-9
    assert np.all(sizes[2][beyond] < np.minimum(sizes[0], sizes[1])[beyond])

"""The large-batch code paths (samples-last body Jacobians, Cholesky substitution) against the
small-batch ones they replace, and a whole batch above every switch against single calls."""
import numpy as np

from uwarm_manip import evaluate, load_arm
from uwarm_manip import kinematics
from uwarm_manip.manipulability import SPD_SUBSTITUTION_MIN, solve_spd

ARM = load_arm('config/arms/rov_arm_6dof.yaml')
RNG = np.random.default_rng(11)


def test_samples_last_body_jacobian_equals_the_stacked_one():
    n_samples = kinematics.SOA_MIN + 5
    q = RNG.uniform(-np.pi, np.pi, (n_samples, ARM.dof))
    rotation, origin = kinematics._poses(ARM.model, q)
    twist_v, twist_w = RNG.normal(size=(2, n_samples, ARM.dof, 3))
    args = (rotation, origin, twist_v, twist_w, ARM.model.moves_columns)
    stacked = kinematics._body_jacobian_stacks(*args)
    soa = kinematics._body_jacobian_soa(*args)
    assert soa.shape == stacked.shape == (n_samples, 6 * ARM.dof, ARM.dof)
    assert np.abs(soa - stacked).max() <= 1e-14 * np.abs(stacked).max()
    # joint j > i leaves frame i alone: the strictly upper blocks are exactly zero
    blocks = soa.reshape(n_samples, ARM.dof, 6, ARM.dof)
    for i in range(ARM.dof):
        assert np.all(blocks[:, i, :, i + 1:] == 0.0)


def test_cholesky_substitution_equals_lu_solve():
    count = SPD_SUBSTITUTION_MIN // 36 + 3
    x = RNG.normal(size=(count, 2, 6, 6))
    matrix = x @ np.swapaxes(x, -1, -2) + 1e-3 * np.eye(6)       # SPD, condition up to ~1e5
    rhs = RNG.normal(size=(count, 1, 6, 3))
    expected = np.linalg.solve(matrix, rhs)
    got = solve_spd(matrix, rhs)
    assert got.shape == expected.shape
    residual = matrix @ got - rhs
    assert np.abs(residual).max() <= 1e-10 * np.abs(rhs).max()
    assert np.abs(got - expected).max() <= 1e-9 * np.abs(expected).max()


def test_batch_above_every_switch_equals_single_calls():
    n_samples = 300                     # SoA Jacobians, Cholesky solves, closed-form eigen
    q = RNG.uniform(-np.pi, np.pi, (n_samples, ARM.dof))
    qd = RNG.uniform(-1.5, 1.5, (n_samples, ARM.dof))
    batch = evaluate(ARM, q, qd)
    for k in range(0, n_samples, 37):
        single = evaluate(ARM, q[k], qd[k])
        for medium in ('water', 'air'):
            b, s = batch.media[medium], single.media[medium]
            for term in ('M', 'C', 'D', 'G', 'bias'):
                scale = np.abs(getattr(s, term)).max() + 1e-12
                assert np.abs(getattr(b, term)[k] - getattr(s, term)).max() <= 1e-12 * scale
            for kind in ('inertia_only', 'scaled', 'shifted'):
                eb, es = b.ellipsoid(kind), s.ellipsoid(kind)
                top = es.semi_axes.max() + 1e-300
                assert abs(eb.measure[k] - es.measure) <= 1e-10 * max(es.measure, top ** 3)
                assert np.abs(eb.semi_axes[k] - es.semi_axes).max() <= 1e-10 * top

"""Batched forward kinematics, Jacobians and velocity-product accelerations of a serial chain.

Everything is vectorized over a leading batch axis N (samples); the only Python loop is the
composition along the chain (n joints). World quantities are in the base frame.
Notation: i indexes links (joint frames after motion), j joints; `d_ij = p_i - p_j`.
Joint j revolute moves frame i (j <= i) with Jacobian column [z_j x d_ij; z_j], prismatic [z_j; 0];
the velocity-product terms differentiate these columns with dz_j/dt = w_j x z_j.
"""
from dataclasses import dataclass

import numpy as np

from .arm import ArmModel
from .spatial import cross


@dataclass(frozen=True)
class ChainKinematics:
    """Kinematic state of every joint frame for N samples.

    rotation (N,n,3,3), origin (N,n,3): world pose of joint frame i (m);
    axis (N,n,3): world unit axis of joint j;
    tip_jac_v, tip_jac_w (N,j,3): world Jacobian columns of the last frame's origin velocity and
      angular velocity;
    velocity, omega (N,n,3): origin velocity (m/s) and angular velocity (rad/s), world;
    accel, alpha (N,n,3): velocity-product accelerations (qdd = 0) of the same, world;
    body_jac (N,i,j,6): Jacobian of the body twist [v; w] of frame i in frame i coordinates;
    stacked_jac (N,6n,n): body_jac of all frames stacked row-wise (frame i in rows 6i..6i+5);
    body_twist, body_twist_rate (N,n,6): body twist and its time derivative in frame i (qdd = 0).
    """
    rotation: np.ndarray
    origin: np.ndarray
    axis: np.ndarray
    tip_jac_v: np.ndarray
    tip_jac_w: np.ndarray
    velocity: np.ndarray
    omega: np.ndarray
    accel: np.ndarray
    alpha: np.ndarray
    body_jac: np.ndarray
    stacked_jac: np.ndarray
    body_twist: np.ndarray
    body_twist_rate: np.ndarray


def _axis_rotations(model: ArmModel, q):
    """Local rotation of each joint (N,n,3,3): placement rotation times the joint's own motion
    (Rodrigues: P (I + sin q K + (1 - cos q) K^2), K the skew matrix of the axis)."""
    s = np.where(model.revolute, np.sin(q), 0.0)[..., None, None]
    c = np.where(model.revolute, np.cos(q), 1.0)[..., None, None]
    return model.placed_rotation + s * model.placed_skew + (1.0 - c) * model.placed_skew2


def chain_kinematics(model: ArmModel, q, qd) -> ChainKinematics:
    """Kinematics of all joint frames for joint positions q and velocities qd, both (N,n).
    Jacobian columns are formed only for the pairs (i, j), j <= i, where joint j moves frame i."""
    n_samples, n = q.shape
    local_rot = _axis_rotations(model, q)
    slide = np.where(model.revolute, 0.0, q)[..., None]
    local_pos = model.placement[:, :3, 3] + slide * model.placed_axis
    rotation = np.empty((n_samples, n, 3, 3))
    origin = np.empty((n_samples, n, 3))
    rot_prev = np.broadcast_to(np.eye(3), (n_samples, 3, 3))
    pos_prev = np.zeros((n_samples, 3))
    for i in range(n):
        pos_prev = pos_prev + (rot_prev @ local_pos[:, i, :, None])[..., 0]
        rot_prev = rot_prev @ local_rot[:, i]
        rotation[:, i] = rot_prev
        origin[:, i] = pos_prev
    axis = (rotation @ model.axis[:, :, None])[..., 0]

    link, joint = model.pair_link, model.pair_joint
    rev, pri = model.pair_revolute, 1.0 - model.pair_revolute
    rates = qd[:, joint, None]
    d = origin[:, link] - origin[:, joint]
    z = axis[:, joint]
    col_v = rev * cross(z, d) + pri * z
    col_w = rev * z
    velocity = model.pair_incidence @ (col_v * rates)
    omega = model.pair_incidence @ (col_w * rates)

    zd = cross(omega, axis)[:, joint]            # z_j fixed in frame j: dz/dt = w_j x z_j
    dv = velocity[:, link] - velocity[:, joint]
    accel = model.pair_incidence @ ((rev * (cross(zd, d) + cross(z, dv)) + pri * zd) * rates)
    alpha = model.pair_incidence @ (rev * zd * rates)

    body_cols = (np.stack([col_v, col_w], 2) @ rotation[:, link]).reshape(n_samples, -1, 6)
    body_jac = np.zeros((n_samples, n, n, 6))
    body_jac[:, link, joint] = body_cols
    world = np.stack([velocity, omega, accel, alpha], 2)                  # (N,n,4,3)
    v_b, w_b, a_b, alpha_b = np.moveaxis(world @ rotation, 2, 0)
    return ChainKinematics(rotation, origin, axis, col_v[:, -n:], col_w[:, -n:], velocity, omega,
                           accel, alpha, body_jac,
                           np.swapaxes(body_jac, -1, -2).reshape(n_samples, 6 * n, n),
                           np.concatenate([v_b, w_b], -1),
                           np.concatenate([a_b - cross(w_b, v_b), alpha_b], -1))


def end_effector(model: ArmModel, kin: ChainKinematics):
    """End-effector point (tool offset on the last link): position (N,3), translational
    Jacobian (N,3,n) and velocity-product acceleration Jdot qd (N,3), all world."""
    last = model.n - 1
    r = (kin.rotation[:, last] @ model.tool[:, None])[..., 0]
    position = kin.origin[:, last] + r
    jac = kin.tip_jac_v + cross(kin.tip_jac_w, r[:, None, :])
    w = kin.omega[:, last]
    jdot_qd = kin.accel[:, last] + cross(kin.alpha[:, last], r) + cross(w, cross(w, r))
    return position, np.swapaxes(jac, -1, -2), jdot_qd

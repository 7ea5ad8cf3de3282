"""Batched forward kinematics, Jacobians and velocity-product accelerations of a serial chain.

Everything is vectorized over a leading batch axis N (samples); the only Python loop is the
composition of poses along the chain (n joints). World quantities are in the base frame.

Velocities are accumulated in spatial (Pluecker) form, referenced at the world origin: joint j
contributes the twist S_j qd_j with S_j = [p_j x z_j; z_j] (revolute about the world axis z_j
through p_j) or [z_j; 0] (prismatic), so frame i moves with V_i = sum_{j<=i} S_j qd_j (a
cumulative sum over joints). S_j is fixed in frame j, so dS_j/dt = V_j x S_j (motion cross
product) and the velocity-product acceleration (qdd = 0) is A_i = sum_{j<=i} (V_j x S_j) qd_j.
A point p fixed to frame i then has velocity v0 + w x p and acceleration a0 + alpha x p + w x v_p.
"""
from dataclasses import dataclass

import numpy as np

from .arm import ArmModel
from .spatial import cross, stack

# Batches of at least this many samples build body Jacobians on samples-last component arrays.
SOA_MIN = 128


@dataclass(frozen=True)
class ChainKinematics:
    """Kinematic state of every joint frame for N samples.

    rotation (N,n,3,3), origin (N,n,3): world pose of joint frame i (m);
    axis (N,n,3): world unit axis of joint j;
    velocity, omega (N,n,3): origin velocity (m/s) and angular velocity (rad/s), world;
    accel, alpha (N,n,3): velocity-product accelerations (qdd = 0) of the same, world;
    stacked_jac (N,6n,n): Jacobian of the body twist [v; w] of every frame i in frame-i
      coordinates, frame i in rows 6i..6i+5;
    tip_jac_v, tip_jac_w (N,n,3): world Jacobian columns of the last frame's origin velocity and
      angular velocity;
    body_twist, body_twist_rate (N,n,6): body twist and its time derivative in frame i (qdd = 0).
    """
    rotation: np.ndarray
    origin: np.ndarray
    axis: np.ndarray
    velocity: np.ndarray
    omega: np.ndarray
    accel: np.ndarray
    alpha: np.ndarray
    stacked_jac: np.ndarray
    tip_jac_v: np.ndarray
    tip_jac_w: np.ndarray
    body_twist: np.ndarray
    body_twist_rate: np.ndarray


def _axis_rotations(model: ArmModel, q):
    """Local rotation of each joint (N,n,3,3): placement rotation times the joint's own motion
    (Rodrigues: P (I + sin q K + (1 - cos q) K^2), K the skew matrix of the axis)."""
    shape = q.shape + (3, 3)
    # sin q and 1 - cos q repeated over the 3x3 entries: plain element-wise products are much
    # faster in numpy than broadcasting a (N, n, 1, 1) factor into the trailing 3x3 block.
    s = np.repeat(np.where(model.revolute, np.sin(q), 0.0), 9).reshape(shape)
    c = np.repeat(np.where(model.revolute, 1.0 - np.cos(q), 0.0), 9).reshape(shape)
    return model.placed_rotation + s * model.placed_skew + c * model.placed_skew2


def _poses(model: ArmModel, q):
    """World rotation (N,n,3,3) and origin (N,n,3) of every joint frame, composed as 4x4
    homogeneous transforms (one matrix product per joint)."""
    n_samples, n = q.shape
    local = np.empty((n_samples, n, 4, 4))
    local[..., :3, :3] = _axis_rotations(model, q)
    slide = np.where(model.revolute, 0.0, q)[..., None]
    local[..., :3, 3] = model.placement[:, :3, 3] + slide * model.placed_axis
    local[..., 3, :] = (0.0, 0.0, 0.0, 1.0)
    pose = np.empty_like(local)
    pose[:, 0] = local[:, 0]
    for i in range(1, n):
        np.matmul(pose[:, i - 1], local[:, i], out=pose[:, i])
    return pose[..., :3, :3], pose[..., :3, 3]


def chain_kinematics(model: ArmModel, q, qd) -> ChainKinematics:
    """Kinematics of all joint frames for joint positions q and velocities qd, both (N,n)."""
    n_samples, n = q.shape
    rotation, origin = _poses(model, q)
    axis = (rotation[..., 0] * model.axis_columns[0] + rotation[..., 1] * model.axis_columns[1]
            + rotation[..., 2] * model.axis_columns[2])                 # R_j axis_j
    rev, pri = model.revolute_column, 1.0 - model.revolute_column
    # Joint twists S_j at the world origin, linear part first: (N, n, 3) each; with the moments
    # about the last frame's origin for its Jacobian (s_v + s_w x p_last).
    moment, tip_moment = cross(stack([origin, np.repeat(origin[:, -1:], n, axis=1)]), axis)
    twist_v = rev * moment + pri * axis
    twist_w = rev * axis
    tip_jac_v = twist_v - rev * tip_moment
    rate = qd[..., None]
    spatial_v = np.cumsum(twist_v * rate, axis=1)          # V_i, linear part (world origin)
    omega = np.cumsum(twist_w * rate, axis=1)
    # dS_j/dt = V_j x S_j = [w_j x s_v + v0_j x s_w; w_j x s_w].
    w_sv, v_sw, w_sw = cross(stack([omega, spatial_v, omega]), stack([twist_v, twist_w, twist_w]))
    spatial_a = np.cumsum((w_sv + v_sw) * rate, axis=1)
    alpha = np.cumsum(w_sw * rate, axis=1)
    # Classical velocity and acceleration of each frame origin.
    w_p, alpha_p = cross(stack([omega, alpha]), origin)
    velocity = spatial_v + w_p
    accel = spatial_a + alpha_p + cross(omega, velocity)

    # Body Jacobians: columns S_j seen from frame i, R_i^T s_v + (R_i^T s_w) x (R_i^T p_i), in the
    # stacked (N, 6n, n) layout (frame i in rows 6i..6i+5), zero where joint j > i.
    body_jacobian = _body_jacobian_soa if n_samples >= SOA_MIN else _body_jacobian_stacks
    stacked = body_jacobian(rotation, origin, twist_v, twist_w, model.moves_columns)

    # Body twists and their rates: R_i^T [v_i; w_i] and R_i^T [a0_i + alpha_i x p_i; alpha_i]
    # (the derivative of body components of v is R^T (a - w x v) = R^T (a0 + alpha x p)).
    world = stack([velocity, omega, spatial_a + alpha_p, alpha], 2)         # (N, n, 4, 3)
    body = (world @ rotation).reshape(n_samples, n, 12)
    return ChainKinematics(rotation, origin, axis, velocity, omega, accel, alpha,
                           stacked, tip_jac_v, twist_w,
                           body[..., :6], body[..., 6:])


def _body_jacobian_stacks(rotation, origin, twist_v, twist_w, moves):
    """Body Jacobians as stacks of small matrices: few numpy calls (best for small batches)."""
    n_samples, n = origin.shape[:2]
    rot_t = np.swapaxes(rotation, -1, -2)
    columns = rot_t @ np.concatenate([twist_v, twist_w, origin], 1).swapaxes(-1, -2)[:, None]
    body_sv, body_sw = columns[..., :n], columns[..., n:2 * n]            # (N, i, 3, j)
    p = np.diagonal(columns[..., 2 * n:], axis1=1, axis2=3)              # R_i^T p_i: (N, 3, i)
    p0, p1, p2 = p[:, 0, :, None], p[:, 1, :, None], p[:, 2, :, None]
    w0, w1, w2 = body_sw[..., 0, :], body_sw[..., 1, :], body_sw[..., 2, :]
    turn = stack([w1 * p2 - w2 * p1, w2 * p0 - w0 * p2, w0 * p1 - w1 * p0], -2)
    stacked = np.concatenate([body_sv + turn, body_sw], 2) * moves         # (N, i, 6, j)
    return stacked.reshape(n_samples, 6 * n, n)


def _body_jacobian_soa(rotation, origin, twist_v, twist_w, moves):
    """The same on component arrays with the samples last, so that every numpy loop runs over
    the batch (best for large batches; more calls, far fewer short inner loops)."""
    n_samples, n = origin.shape[:2]
    rot = np.ascontiguousarray(rotation.transpose(2, 3, 1, 0))            # [k, l] -> (i, N)
    sv, sw, p = (np.ascontiguousarray(x.transpose(2, 1, 0)) for x in (twist_v, twist_w, origin))
    out = np.empty((6, n, n, n_samples))                                  # (row, i, j, N)
    for l in range(3):
        r0, r1, r2 = rot[0, l][:, None], rot[1, l][:, None], rot[2, l][:, None]
        out[l] = r0 * sv[0] + r1 * sv[1] + r2 * sv[2]
        out[3 + l] = r0 * sw[0] + r1 * sw[1] + r2 * sw[2]
    p0, p1, p2 = ((rot[0, l] * p[0] + rot[1, l] * p[1] + rot[2, l] * p[2])[:, None]
                  for l in range(3))
    w0, w1, w2 = out[3], out[4], out[5]
    out[0] += w1 * p2 - w2 * p1
    out[1] += w2 * p0 - w0 * p2
    out[2] += w0 * p1 - w1 * p0
    out *= moves[:, 0, :, None]
    return out.transpose(3, 1, 0, 2).reshape(n_samples, 6 * n, n)


def end_effector(model: ArmModel, kin: ChainKinematics):
    """End-effector point (tool offset on the last link): position (N,3), translational
    Jacobian (N,3,n) and velocity-product acceleration Jdot qd (N,3), all world."""
    last = model.n - 1
    r = (kin.rotation[:, last] @ model.tool[:, None])[..., 0]
    position = kin.origin[:, last] + r
    w = kin.omega[:, last]
    # One cross product for the Jacobian columns w_j x r, alpha x r and w x r.
    spins = np.concatenate([kin.tip_jac_w, kin.alpha[:, last, None], w[:, None]], 1)
    turned = cross(spins, r[:, None, :])
    jac = kin.tip_jac_v + turned[:, :-2]
    jdot_qd = kin.accel[:, last] + turned[:, -2] + cross(w, turned[:, -1])
    return position, np.swapaxes(jac, -1, -2), jdot_qd

"""Inertia, Coriolis/centrifugal and gravity-minus-buoyancy joint torques (MODEL.md section 3).

Each link carries two constant 6x6 inertias about its joint-frame origin: the rigid-body one and
the added-mass one. Both enter the kinetic energy the same way, so every inertial quantity is
linear in them: these functions return the two parts stacked on axis 1 ([rigid, added]), and a
medium is a weighted sum of the parts (air = rigid, water = rigid + added).

All joint-space results are in N m (revolute) or N (prismatic), arrays over N samples.
"""
import numpy as np

from .arm import ArmModel
from .kinematics import ChainKinematics
from .spatial import cross


def joint_torques_of_wrenches(kin: ChainKinematics, wrenches):
    """tau = sum_i Jb_i^T W_i for body wrenches W (N, ..., n, 6) = [force; moment about frame-i
    origin] in frame-i coordinates; axes between N and n are kept: returns (N, ..., n)."""
    flat = wrenches.reshape(wrenches.shape[:-2] + (-1, 1))            # (N, ..., 6n, 1)
    jac_t = np.swapaxes(kin.stacked_jac, -1, -2)                      # (N, n, 6n)
    jac_t = jac_t.reshape(jac_t.shape[:1] + (1,) * (flat.ndim - 3) + jac_t.shape[1:])
    return (jac_t @ flat)[..., 0]


def mass_matrix_parts(model: ArmModel, kin: ChainKinematics):
    """M parts (N,2,n,n): sum_i Jb_i^T I_i Jb_i for I = rigid, added."""
    jac = kin.stacked_jac[:, None]                                     # (N, 1, 6n, n)
    return np.swapaxes(jac, -1, -2) @ (model.inertia_blocks @ jac)


def coriolis_parts(model: ArmModel, kin: ChainKinematics):
    """C(q, qd) qd parts (N,2,n) from the Newton-Euler body wrench with a general 6x6 inertia,
    f = I a + nu x* (I nu) (Kirchhoff's equations), with qdd = 0 and no gravity."""
    n_samples, n = kin.body_twist.shape[:2]
    nu = kin.body_twist
    stacked = np.stack([nu, kin.body_twist_rate], -1).reshape(n_samples, 1, 6 * n, 2)
    momentum, rate = np.moveaxis((model.inertia_blocks @ stacked).reshape(n_samples, 2, n, 6, 2),
                                 -1, 0)
    v, w = nu[:, None, :, :3], nu[:, None, :, 3:]
    p, h = momentum[..., :3], momentum[..., 3:]
    wrench = rate + np.concatenate([cross(w, p), cross(v, p) + cross(w, h)], -1)
    return joint_torques_of_wrenches(kin, wrench)


def gravity_buoyancy(model: ArmModel, kin: ChainKinematics, density):
    """G(q) (N,n): joint torques that hold gravity minus buoyancy (`density` kg/m^3, 0 = air).
    Weight m g acts at the COM, buoyancy -rho V g at the centre of buoyancy."""
    g_body = model.gravity @ kin.rotation                              # R_i^T g, (N, n, 3)
    net_mass = model.mass - density * model.volume
    first_moment = model.mass_com - density * model.volume_cob
    wrench = np.concatenate([net_mass[:, None] * g_body, cross(first_moment, g_body)], -1)
    return -joint_torques_of_wrenches(kin, wrench)

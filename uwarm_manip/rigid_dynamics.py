"""Inertia, Coriolis/centrifugal and gravity-minus-buoyancy joint torques (MODEL.md section 3).

Each link carries two constant 6x6 inertias about its joint-frame origin: the rigid-body one and
the added-mass one. Both enter the kinetic energy the same way, so a medium is just its total
inertia: water = rigid + added, air = rigid. The inertial functions return both media stacked on
axis 1 ([water, air]) from one pass over the chain.

All joint-space results are in N m (revolute) or N (prismatic), arrays over N samples.
"""
import numpy as np

from .arm import ArmModel
from .kinematics import ChainKinematics
from .spatial import cross, stack


def joint_torques_of_wrenches(kin: ChainKinematics, wrenches):
    """tau = sum_i Jb_i^T W_i for body wrenches W (N, ..., n, 6) = [force; moment about frame-i
    origin] in frame-i coordinates; axes between N and n are kept: returns (N, ..., n)."""
    flat = wrenches.reshape(wrenches.shape[:-2] + (-1, 1))            # (N, ..., 6n, 1)
    jac_t = np.swapaxes(kin.stacked_jac, -1, -2)                      # (N, n, 6n)
    jac_t = jac_t.reshape(jac_t.shape[:1] + (1,) * (flat.ndim - 3) + jac_t.shape[1:])
    return (jac_t @ flat)[..., 0]


def mass_matrices(model: ArmModel, kin: ChainKinematics):
    """M (N,2,n,n) per medium [water, air]: sum_i Jb_i^T I_i Jb_i with I = rigid + added (water)
    or rigid (air)."""
    jac = kin.stacked_jac[:, None]                                     # (N, 1, 6n, n)
    return np.swapaxes(jac, -1, -2) @ (model.medium_inertia_blocks @ jac)


def coriolis_torques(model: ArmModel, kin: ChainKinematics):
    """C(q, qd) qd (N,2,n) per medium [water, air] from the Newton-Euler body wrench with a
    general 6x6 inertia, f = I a + nu x* (I nu) (Kirchhoff's equations), qdd = 0, no gravity."""
    n_samples, n = kin.body_twist.shape[:2]
    nu = kin.body_twist
    stacked = stack([nu, kin.body_twist_rate], -1).reshape(n_samples, 1, 6 * n, 2)
    products = (model.medium_inertia_blocks @ stacked).reshape(n_samples, 2, n, 6, 2)
    momentum, rate = products[..., 0], products[..., 1]
    v, w = nu[:, None, :, :3], nu[:, None, :, 3:]
    p, h = momentum[..., :3], momentum[..., 3:]
    wp, vp, wh = cross(stack([w, v, w]), stack([p, p, h]))   # w, v broadcast over media
    wrench = rate + np.concatenate([wp, vp + wh], -1)
    return joint_torques_of_wrenches(kin, wrench)


def gravity_buoyancy(model: ArmModel, kin: ChainKinematics, densities):
    """G(q) (N,k,n) for k fluid `densities` (kg/m^3, 0 = air): joint torques that hold gravity
    minus buoyancy. Weight m g acts at the COM, buoyancy -rho V g at the centre of buoyancy."""
    densities = np.asarray(densities, dtype=float)[:, None]
    g_body = (model.gravity @ kin.rotation)[:, None]                   # R_i^T g, (N, 1, n, 3)
    net_mass = model.mass - densities * model.volume                   # (k, n)
    first_moment = model.mass_com - densities[..., None] * model.volume_cob
    wrench = np.concatenate([net_mass[..., None] * g_body, cross(first_moment, g_body)], -1)
    return -joint_torques_of_wrenches(kin, wrench)

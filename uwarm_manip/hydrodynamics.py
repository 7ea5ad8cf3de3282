"""Hydrodynamic loads on cylinder links: Morison cross-flow drag and strip-theory added mass.

Drag (MODEL.md sections 2-3): at a point of a cylinder axis the normal relative velocity is
w_n(s) = a + s b for s in [0, 1] (a, b vectors), and the fluid force per unit length is
-1/2 rho Cd (2r) |w_n| w_n. The force and moment need the moments
    I_k = int_0^1 s^k |a + s b| (a + s b) ds,   k = 0, 1,
evaluated here exactly to round-off: in closed form where the minimum of |w_n| lies near the
cylinder (the only place where the integrand is not smooth), by Gauss-Legendre quadrature where
the integrand's complex branch points s* +- i h are far from [0, 1] (Bernstein-ellipse parameter
rho >= FAR_ELLIPSE, so GAUSS_NODES nodes are exact to ~rho^(-2 GAUSS_NODES) ~ 5e-19 relative).
"""
import numpy as np

from .arm import ArmModel
from .kinematics import ChainKinematics
from .rigid_dynamics import joint_torques_of_wrenches
from .spatial import cross, skew, stack

GAUSS_NODES = 12
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(GAUSS_NODES)
_NODES, _WEIGHTS = 0.5 * (_NODES + 1.0), 0.5 * _WEIGHTS     # mapped to [0, 1]
_GAUSS_WEIGHTS = np.stack([_WEIGHTS, _WEIGHTS * _NODES])     # rows: k = 0, 1
# Gauss-Legendre is used where the Bernstein-ellipse parameter of the branch points is at least
# this: the error bound ~ rho^(-2 GAUSS_NODES) = 6^-24 ~ 5e-19 of the integrand's scale.
FAR_ELLIPSE = 6.0
_SMALL_BATCH = 64
_ELLIPSE_AXES = (0.5 * (FAR_ELLIPSE + 1.0 / FAR_ELLIPSE), 0.5 * (FAR_ELLIPSE - 1.0 / FAR_ELLIPSE))


def _dot_rows(x, y):
    """Dot products of component-major vectors (3, ...) -> (...)."""
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]


def _sqrt_moments(t, h):
    """Antiderivatives F_m(t) = int t^m sqrt(t^2 + h^2) dt, m = 0, 1, 2 (h >= 0)."""
    r = np.sqrt(t * t + h * h)
    positive = h > 0
    log_term = np.where(positive, np.arcsinh(t / np.where(positive, h, 1.0)), 0.0)
    f0 = 0.5 * (t * r + h * h * log_term)
    f1 = r * r * r / 3.0
    h2 = h * h
    f2 = t * (2.0 * t * t + h2) * r / 8.0 - h2 * h2 * log_term / 8.0
    return f0, f1, f2


def _closed_form(b, beta, s_star, c, h):
    """Moments for w_n = c + t b, t = s - s* in [-s*, 1 - s*], |w_n| = beta sqrt(t^2 + h^2).
    Vectors are component-major (3, K); returns (2, 3, K)."""
    ends = _sqrt_moments(stack([-s_star, 1.0 - s_star]), h)        # each (2, K): lower, upper
    k0, k1, k2 = (beta * (f[1] - f[0]) for f in ends)
    return stack([c * k0 + b * k1, c * (k1 + s_star * k0) + b * (k2 + s_star * k1)])


def _gauss(a, b):
    """Gauss-Legendre moments for component-major (3, K) a, b; returns (2, 3, K)."""
    w = a[:, None, :] + _NODES[:, None] * b[:, None, :]               # (3, nodes, K)
    f = np.sqrt(_dot_rows(w, w)) * w
    return np.swapaxes(_GAUSS_WEIGHTS @ f, 0, 1)                     # (3, 2, K) -> (2, 3, K)


def normal_flow_moments(a, b):
    """I_k = int_0^1 s^k |a + s b| (a + s b) ds, k = 0, 1, for vectors a, b (..., 3);
    returns an array (..., 2, 3) holding I_0 and I_1."""
    shape = a.shape[:-1]
    # Component-major (3, K) copies: every operation below then runs over long contiguous rows.
    a, b = (np.ascontiguousarray(x.reshape(-1, 3).T) for x in (a, b))
    beta2 = _dot_rows(b, b)
    moving = beta2 > 0
    s_star = np.where(moving, -_dot_rows(a, b) / np.where(moving, beta2, 1.0), 0.5)
    c = a + s_star * b                                   # normal velocity at the |w_n| minimum
    beta = np.sqrt(beta2)
    h = np.where(moving, np.sqrt(_dot_rows(c, c)) / np.where(moving, beta, 1.0), 1.0)
    # Near: the branch points s* +- i h lie inside the Bernstein ellipse E_rho (rho = FAR_ELLIPSE)
    # of [0, 1], in z = 2 s - 1 coordinates the ellipse with semi-axes (rho +- 1/rho) / 2.
    x, y = (2.0 * s_star - 1.0) / _ELLIPSE_AXES[0], 2.0 * h / _ELLIPSE_AXES[1]
    near = moving & (x * x + y * y < 1.0)
    if len(near) <= _SMALL_BATCH:       # few cylinders: both branches everywhere beats indexing
        safe = np.where(near, s_star, 0.5), np.where(near, h, 1.0)
        out = np.where(near, _closed_form(b, beta, safe[0], c, safe[1]), _gauss(a, b))
    else:
        out = np.empty((2, 3, len(near)))
        out[..., near] = _closed_form(b[:, near], beta[near], s_star[near], c[:, near], h[near])
        far = ~near
        out[..., far] = _gauss(a[:, far], b[:, far])
    return out.transpose(2, 0, 1).reshape(shape + (2, 3))


def _normal_flow(model: ArmModel, kin: ChainKinematics, current):
    """Normal relative flow of every cylinder: returns (a, b) (N,c,3) in link coordinates."""
    link = model.cylinder_link
    twist = kin.body_twist[:, link]
    v, w = twist[..., :3], twist[..., 3:]
    current_body = (current[:, None, None, :] @ kin.rotation[:, link])[:, :, 0]
    unit = model.cylinder_span / model.cylinder_length[:, None]
    spin_start, rate = cross(w, model.cylinder_ends[:, None])         # w x start, w x span
    start_flow = v + spin_start - current_body
    a = start_flow - np.einsum('nck,ck->nc', start_flow, unit)[..., None] * unit
    return a, rate                         # w x span is normal to the axis already


def _cylinder_torques(model: ArmModel, kin: ChainKinematics, wrench):
    """Joint torques sum_c Jb_link(c)^T W_c of cylinder wrenches W (N,c,6) in link frames."""
    return joint_torques_of_wrenches(kin, model.cylinder_incidence @ wrench)


def drag_torques(model: ArmModel, kin: ChainKinematics, current, density):
    """D(q, qd) (N,n): joint torques that overcome the strip drag of every cylinder, exact
    integral. `current` (N,3) is the water velocity in the base frame (m/s)."""
    if len(model.cylinder_link) == 0 or density == 0.0:
        return np.zeros(kin.origin.shape[:2])
    a, b = _normal_flow(model, kin, current)
    moments = normal_flow_moments(a, b)
    i0, i1 = moments[..., 0, :], moments[..., 1, :]
    gain = (density * model.cylinder_cd * model.cylinder_radius * model.cylinder_length)[:, None]
    force = gain * i0                                    # minus the fluid force on the cylinder
    lever = cross(model.cylinder_ends[:, None], moments.transpose(2, 0, 1, 3))  # start x I0, span x I1
    moment = gain * (lever[0] + lever[1])
    return _cylinder_torques(model, kin, np.concatenate([force, moment], -1))


def paper_drag_torques(model: ArmModel, kin: ChainKinematics, density):
    """The paper's closed form (eq. 18-20), offered only as a labelled comparison: each cylinder
    is taken as a rod spinning about its start point at the normal part of its link's angular
    velocity, giving the couple 1/4 rho Cd r L^4 |w_n| w_n; the water current is ignored. Exact
    only for a link whose proximal joints are still and whose cylinder starts on its joint axis."""
    if len(model.cylinder_link) == 0 or density == 0.0:
        return np.zeros(kin.origin.shape[:2])
    w = kin.body_twist[:, model.cylinder_link, 3:]
    unit = model.cylinder_span / model.cylinder_length[:, None]
    w_n = w - np.sum(w * unit, -1)[..., None] * unit
    gain = 0.25 * density * model.cylinder_cd * model.cylinder_radius * model.cylinder_length ** 4
    couple = gain[:, None] * np.sqrt(np.sum(w_n * w_n, -1))[..., None] * w_n
    return _cylinder_torques(model, kin, np.concatenate([np.zeros_like(couple), couple], -1))


def strip_added_mass(cylinders, density, ca=1.0):
    """6x6 added-mass matrix about the link origin (link frame) from slender-body strip theory:
    per unit length Ca rho pi r^2 on the velocity normal to each cylinder axis, none along it.
    The integrand is quadratic along the axis, so two Gauss points integrate it exactly."""
    out = np.zeros((6, 6))
    nodes, weights = np.polynomial.legendre.leggauss(2)
    for cyl in cylinders:
        span = cyl.end - cyl.start
        length = np.linalg.norm(span)
        unit = span / length
        normal = np.eye(3) - np.outer(unit, unit)
        per_length = ca * density * np.pi * cyl.radius ** 2
        for x, wt in zip(0.5 * (nodes + 1.0), 0.5 * weights):
            point_map = np.hstack([np.eye(3), -skew(cyl.start + x * span)])   # nu -> v_point
            out += wt * per_length * length * point_map.T @ normal @ point_map
    return out

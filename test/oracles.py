"""Independent reference implementations of the model (test-only oracles).

Nothing here imports the library's kinematics, dynamics, hydrodynamics or manipulability code:
only the `Arm` data classes (the description being evaluated). Every oracle is a different
formulation from the library's recursive, vectorized one:

- kinematics: one 4x4 homogeneous transform per link frame, composed straight from each joint's
  (parent_to_joint, motion about/along its axis, joint_to_link), with the exact partial
  derivatives dT_i/dq_j by the product rule; body Jacobian columns are (T_i^-1 dT_i/dq_j)^vee;
- M(q) = sum Jb_i^T (S_i + MA_i) Jb_i in link frames (Lagrange-Euler form);
- C(q, qd) qd = Mdot qd - 1/2 d(qd^T M qd)/dq (Christoffel form), the derivatives of M by
  complex-step differentiation (exact to round-off): every function on the way accepts complex q;
- G(q) = dV/dq of the potential energy (weight at the COM, buoyancy at the centre of buoyancy);
- a base moving through the water (docs/model.md section 7): every link twist is the base's
  body twist carried out to the link, Ad(T_i^-1) nu_0, plus Jb_i qd; C from Lagrange's equations
  of T = 1/2 sum nu_i^T I_i nu_i behind the base's six prescribed coordinates;
- drag: brute-force double-exponential (tanh-sinh) quadrature of J_point^T f(x) along every
  cylinder, split at the minimum of |w_n|, with the points' velocities relative to the water
  (base motion carried to the point + J_point qd - current); normal-flow moments by mpmath.quad
  in 20 digits;
- closed forms of the paper's planar 2-link arm (docs/model.md section 5, paper eq. 31 and 33);
- the acceleration capability (docs/model.md 4.5) by brute force: every corner of the torque box
  through the dynamics map, their convex hull by Qhull (scipy.spatial.ConvexHull), and whether
  some torque in the box holds the tool at zero acceleration by a linear programme (HiGHS).

Units: SI (m, kg, s, rad, N, N m); twists [v_origin; omega] (linear part first) in link frames.
"""
import dataclasses
import itertools
import os

import mpmath
import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

from uwarm_manip.description.arm import Arm, Cylinder, Joint, Link

COMPLEX_STEP = 1e-30


# --------------------------------------------------------------------------- small algebra
def hat(v):
    """3x3 skew matrix of a 3-vector (real or complex), [v] w = v x w."""
    return np.array([[0.0 * v[0], -v[2], v[1]], [v[2], 0.0 * v[0], -v[0]],
                     [-v[1], v[0], 0.0 * v[0]]])


def cross3(a, b):
    """Cross product of two 3-vectors, complex-safe."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def motion(joint, q):
    """4x4 motion of `joint` at coordinate q and its derivative d/dq (complex-safe).
    Revolute: rotation by q about the unit axis (Rodrigues); prismatic: translation q * axis."""
    axis = np.asarray(joint.axis, dtype=float)
    axis = axis / np.sqrt(axis @ axis)
    out = np.eye(4, dtype=complex if np.iscomplexobj(q) else float)
    d_out = np.zeros_like(out)
    if joint.type == 'revolute':
        k = hat(axis)
        out[:3, :3] = np.eye(3) + np.sin(q) * k + (1.0 - np.cos(q)) * (k @ k)
        d_out[:3, :3] = np.cos(q) * k + np.sin(q) * (k @ k)
    else:
        out[:3, 3] = q * axis
        d_out[:3, 3] = axis
    return out, d_out


def link_transforms(arm, q):
    """World poses T_i (n,4,4) of every link frame and their derivatives dT (n,n,4,4),
    dT[i, j] = dT_i/dq_j, by the product rule along the chain."""
    q = np.asarray(q)
    n = arm.dof
    dtype = complex if np.iscomplexobj(q) else float
    poses = np.zeros((n, 4, 4), dtype=dtype)
    d_poses = np.zeros((n, n, 4, 4), dtype=dtype)
    previous = np.eye(4, dtype=dtype)
    d_previous = np.zeros((n, 4, 4), dtype=dtype)
    for i, joint in enumerate(arm.joints):
        mot, d_mot = motion(joint, q[i])
        after = mot @ joint.joint_to_link
        poses[i] = previous @ joint.parent_to_joint @ after
        for j in range(i):
            d_poses[i, j] = d_previous[j] @ joint.parent_to_joint @ after
        d_poses[i, i] = previous @ joint.parent_to_joint @ d_mot @ joint.joint_to_link
        previous, d_previous = poses[i], d_poses[i]
    return poses, d_poses


def inverse_pose(pose):
    """Inverse of a 4x4 rigid transform (complex-safe, plain transposes)."""
    rot, pos = pose[:3, :3], pose[:3, 3]
    out = np.zeros_like(pose)
    out[:3, :3] = rot.T
    out[:3, 3] = -rot.T @ pos
    out[3, 3] = 1.0
    return out


def body_jacobians(arm, q):
    """Body Jacobians Jb (n,6,n): column j of link i is (T_i^-1 dT_i/dq_j)^vee = [v; omega] in
    link frame i."""
    poses, d_poses = link_transforms(arm, q)
    n = arm.dof
    jac = np.zeros((n, 6, n), dtype=poses.dtype)
    for i in range(n):
        inv = inverse_pose(poses[i])
        for j in range(i + 1):
            xi = inv @ d_poses[i, j]
            jac[i, :3, j] = xi[:3, 3]
            jac[i, 3:, j] = [xi[2, 1], xi[0, 2], xi[1, 0]]
    return jac


def spatial_inertia(mass, com, inertia_com):
    """6x6 rigid-body inertia about the frame origin, [v; omega] order: from the kinetic energy
    1/2 m |v - [c] w|^2 + 1/2 w^T I_c w."""
    c = hat(np.asarray(com, dtype=float))
    top = np.hstack([mass * np.eye(3), -mass * c])
    bottom = np.hstack([mass * c, np.asarray(inertia_com) + mass * c.T @ c])
    return np.vstack([top, bottom])


# --------------------------------------------------------------------------- dynamics
def mass_matrix(arm, q, water=True):
    """M(q) = sum Jb_i^T (S_i [+ MA_i]) Jb_i; added mass only in water."""
    jac = body_jacobians(arm, q)
    total = 0.0
    for i, joint in enumerate(arm.joints):
        link = joint.link
        inertia = spatial_inertia(link.mass, link.com, link.inertia)
        if water:
            inertia = inertia + link.added_mass
        total = total + jac[i].T @ inertia @ jac[i]
    return total


def complex_derivatives(func, q):
    """Partial derivatives d func / d q_k (k first axis) by complex steps, exact to round-off."""
    q = np.asarray(q, dtype=float)
    out = []
    for k in range(q.size):
        step = np.zeros(q.size, dtype=complex)
        step[k] = 1j * COMPLEX_STEP
        out.append(np.imag(func(q + step)) / COMPLEX_STEP)
    return np.array(out)


def coriolis(arm, q, qd, water=True):
    """C(q, qd) qd = Mdot qd - 1/2 d(qd^T M qd)/dq, both from dM/dq by complex steps (still
    base, still water)."""
    qd = np.asarray(qd, dtype=float)
    d_mass = complex_derivatives(lambda x: mass_matrix(arm, x, water), q)   # (n, n, n)
    m_dot = np.einsum('kij,k->ij', d_mass, qd)
    return m_dot @ qd - 0.5 * np.einsum('kij,i,j->k', d_mass, qd, qd)


def link_inertias(arm, water=True):
    """6x6 inertia of every link about its own frame origin: rigid [+ added mass in water]."""
    out = []
    for joint in arm.joints:
        link = joint.link
        inertia = spatial_inertia(link.mass, link.com, link.inertia)
        out.append(inertia + link.added_mass if water else inertia)
    return out


def link_twists(arm, q, qd, base_twist):
    """Body twists [v; omega] of every link frame (n, 6), each in its own frame, when the base
    moves with body twist `base_twist` (base-frame coordinates) and the joints with qd: the base
    motion carried out to the link, Ad(T_i^-1) nu_0, plus Jb_i qd (complex-safe)."""
    poses, _ = link_transforms(arm, q)
    jac = body_jacobians(arm, q)
    v0, w0 = np.asarray(base_twist[:3]), np.asarray(base_twist[3:])
    out = []
    for i in range(arm.dof):
        rot, pos = poses[i][:3, :3], poses[i][:3, 3]
        carried = np.concatenate([rot.T @ (v0 + cross3(w0, pos)), rot.T @ w0])
        out.append(carried + jac[i] @ qd)
    return np.array(out), jac


def moving_base_kinetic_energy(arm, q, qd, base_twist, water=True):
    """T = 1/2 sum nu_i^T I_i nu_i with every twist relative to the water."""
    twists, _ = link_twists(arm, q, qd, base_twist)
    return 0.5 * sum(nu @ inertia @ nu for nu, inertia in zip(twists, link_inertias(arm, water)))


def moving_base_momentum(arm, q, qd, base_twist, water=True):
    """dT/dqd = sum Jb_i^T I_i nu_i (n,)."""
    twists, jac = link_twists(arm, q, qd, base_twist)
    return sum(jac[i].T @ inertia @ twists[i]
               for i, inertia in enumerate(link_inertias(arm, water)))


def moving_base_coriolis(arm, q, qd, base_twist, base_rate, water=True):
    """The joint rows of Lagrange's equations, d/dt dT/dqd - dT/dq at qdd = 0, for an arm whose
    base moves through the water with body twist nu_0 = `base_twist` and body-frame rate
    `base_rate` = d nu_0/dt (base coordinates): the Lagrangian of the arm behind the base's six
    (prescribed) virtual coordinates. d/dt dT/dqd = (d p/dq) qd + (d p/d nu_0) rate, p linear in
    nu_0 so the second term is p(q, qd = 0, nu_0 = rate); d/dq by complex steps."""
    q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
    along = np.imag(moving_base_momentum(arm, q + 1j * COMPLEX_STEP * qd, qd, base_twist,
                                         water)) / COMPLEX_STEP
    carried = moving_base_momentum(arm, q, np.zeros_like(qd), base_rate, water)
    gradient = complex_derivatives(
        lambda x: moving_base_kinetic_energy(arm, x, qd, base_twist, water), q)
    return along + carried - gradient


def moving_base_jacobi_integral(arm, q, qd, base_twist, water=True):
    """E = qd . dT/dqd - T + V(q) (J), Jacobi's integral of the joint coordinates when the base
    moves through the water with a constant body twist nu_0 = `base_twist` (base coordinates)
    and gravity `arm.gravity` is constant in the base frame: L = T(q, qd; nu_0) - V(q) has no
    explicit time then, so E is conserved at tau = 0 and dE/dt = qd . tau. Since T is
    quadratic in (qd, nu_0), E = T + V - nu_0 . dT/dnu_0: the energy in the water frame minus
    what the base's drive puts in. Complex-safe in q and qd."""
    density = arm.fluid_density if water else 0.0
    return (qd @ moving_base_momentum(arm, q, qd, base_twist, water)
            - moving_base_kinetic_energy(arm, q, qd, base_twist, water)
            + potential_energy(arm, q, density))


def mass_matrix_rate(arm, q, qd, water=True):
    """Mdot = sum_k dM/dq_k qd_k (complex steps)."""
    d_mass = complex_derivatives(lambda x: mass_matrix(arm, x, water), q)
    return np.einsum('kij,k->ij', d_mass, np.asarray(qd, dtype=float))


def potential_energy(arm, q, density):
    """V(q) = sum -m_i g^T p_com,i + rho V_i g^T p_cob,i (J; gravity and buoyancy)."""
    poses, _ = link_transforms(arm, q)
    g = np.asarray(arm.gravity, dtype=float)
    total = 0.0
    for pose, joint in zip(poses, arm.joints):
        link = joint.link
        p_com = pose[:3, :3] @ link.com + pose[:3, 3]
        p_cob = pose[:3, :3] @ link.cob + pose[:3, 3]
        total = total - link.mass * (g @ p_com) + density * link.volume * (g @ p_cob)
    return total


def gravity_torques(arm, q, density):
    """G(q) = dV/dq (complex steps): the torques that hold gravity minus buoyancy."""
    return complex_derivatives(lambda x: potential_energy(arm, x, density), q)


def tool_point(arm, q):
    """World position of the tool point (origin of the last link frame plus the tool offset)."""
    poses, _ = link_transforms(arm, q)
    return poses[-1][:3, :3] @ arm.tool + poses[-1][:3, 3]


def point_jacobian(d_poses_i, point):
    """(3, n) translational Jacobian of a point fixed in link i, from dT_i/dq_j (n,4,4)."""
    homog = np.append(np.asarray(point, dtype=float), 1.0)
    return (d_poses_i[:, :3, :] @ homog).T


def tool_jacobian(arm, q):
    """Translational Jacobian (3, n) of the tool point, from the product-rule derivatives."""
    _, d_poses = link_transforms(arm, q)
    return point_jacobian(d_poses[-1], arm.tool)


def tool_jdot_qd(arm, q, qd):
    """Velocity-product acceleration (d/dt J) qd, with d/dt J = dJ/dq . qd by one complex step
    along qd."""
    qd = np.asarray(qd, dtype=float)
    q = np.asarray(q, dtype=float)
    jac_dot = np.imag(tool_jacobian(arm, q + 1j * COMPLEX_STEP * qd)) / COMPLEX_STEP
    return jac_dot @ qd


def kinetic_energy(arm, q, qd, water=True):
    qd = np.asarray(qd, dtype=float)
    return 0.5 * qd @ mass_matrix(arm, q, water) @ qd


def total_energy(arm, q, qd, water=True):
    """Kinetic (incl. added mass in water) plus potential (incl. buoyancy in water) energy, J."""
    density = arm.fluid_density if water else 0.0
    return kinetic_energy(arm, q, qd, water) + potential_energy(arm, q, density)


# --------------------------------------------------------------------------- quadrature
def tanh_sinh_rule(level_step=1.0 / 32.0, extent=4.5):
    """Nodes (as distances from both ends, in units of the interval length) and weights of the
    double-exponential rule on [0, 1]: x = 1/2 (1 + tanh(pi/2 sinh t)). Returning the distance
    to each end keeps the clustering at the ends accurate in floating point."""
    t = np.arange(-extent, extent + 0.5 * level_step, level_step)
    u = 0.5 * np.pi * np.sinh(t)
    from_lo = 1.0 / (1.0 + np.exp(-2.0 * u))
    from_hi = 1.0 / (1.0 + np.exp(2.0 * u))
    weights = level_step * 0.25 * np.pi * np.cosh(t) / np.cosh(u) ** 2
    return from_lo, from_hi, weights


def integrate_split(func, split, rule=None):
    """int_0^1 func(s) ds for a vectorized func (s (K,) -> (K, ...)), split at `split` in [0, 1]
    so that a kink there sits at a panel end, where tanh-sinh clusters its nodes."""
    from_lo, from_hi, weights = rule or tanh_sinh_rule()
    total = 0.0
    for lo, hi in ((0.0, split), (split, 1.0)):
        length = hi - lo
        if length <= 0.0:
            continue
        nodes = np.where(from_lo < 0.5, lo + length * from_lo, hi - length * from_hi)
        total = total + length * np.tensordot(weights, func(nodes), axes=(0, 0))
    return total


def affine_minimum(a, b):
    """s in [0, 1] minimizing |a + s b|."""
    bb = float(np.dot(b, b))
    if bb == 0.0:
        return 0.5
    return float(np.clip(-np.dot(a, b) / bb, 0.0, 1.0))


def drag_torques(arm, q, qd, current, density=None, rule=None, base_twist=None):
    """D(q, qd) by brute force: for every cylinder, int_0^L J_p(x)^T rho Cd r |w_n| w_n dx with
    w = v_point - current and w_n its part normal to the cylinder axis (tanh-sinh, split at the
    minimum of |w_n|). v_point is the point's velocity relative to the world in base
    coordinates: J_p qd, plus v_B + w_B x p (p its base-frame position) when the base moves with
    `base_twist` [v_B; w_B] (relative to the world, base frame; None: a still base). Returns
    (n,) in N m / N."""
    density = arm.fluid_density if density is None else density
    qd = np.asarray(qd, dtype=float)
    current = np.asarray(current, dtype=float)
    base_twist = np.zeros(6) if base_twist is None else np.asarray(base_twist, dtype=float)
    poses, d_poses = link_transforms(arm, np.asarray(q, dtype=float))
    total = np.zeros(arm.dof)
    for i, joint in enumerate(arm.joints):
        for cyl in joint.link.cylinders:
            span = cyl.end - cyl.start
            length = np.linalg.norm(span)
            unit = poses[i][:3, :3] @ (span / length)

            def homogeneous_points(s):                            # (K, 4), link frame
                pts = cyl.start[None, :] + s[:, None] * span[None, :]
                return np.hstack([pts, np.ones((len(s), 1))])

            def point_jacs(s):                                    # (K, 3, n)
                return np.einsum('jab,kb->kaj', d_poses[i][:, :3, :], homogeneous_points(s))

            def normal_flow(s):
                in_base = homogeneous_points(s) @ poses[i][:3, :].T   # (K, 3), base frame
                carried = base_twist[:3] + np.cross(base_twist[3:], in_base)
                w = point_jacs(s) @ qd + carried - current
                return w - (w @ unit)[:, None] * unit[None, :]

            ends = normal_flow(np.array([0.0, 1.0]))
            split = affine_minimum(ends[0], ends[1] - ends[0])

            def integrand(s):
                w_n = normal_flow(s)
                force = density * cyl.cd * cyl.radius * np.linalg.norm(w_n, axis=1)[:, None] * w_n
                return np.einsum('kaj,ka->kj', point_jacs(s), force)

            total += length * integrate_split(integrand, split, rule)
    return total


def mp_normal_flow_moments(a, b, digits=20):
    """I_k = int_0^1 s^k |a + s b| (a + s b) ds (k = 0, 1) by mpmath.quad in `digits` digits,
    split at the minimum of |a + s b|; returns a (2, 3) float array. Computed for the unit-scaled
    pair (a, b) / t and multiplied back by t^2 (I_k(t a, t b) = t^2 I_k(a, b), t > 0), since
    mpmath's quadrature tolerance is absolute."""
    scale = float(max(np.max(np.abs(a)), np.max(np.abs(b))))
    if scale == 0.0:
        return np.zeros((2, 3))
    with mpmath.workdps(digits):
        a_mp = [mpmath.mpf(float(x)) / scale for x in a]
        b_mp = [mpmath.mpf(float(x)) / scale for x in b]
        split = mpmath.mpf(affine_minimum(np.asarray(a, float), np.asarray(b, float)))
        bb = sum(x * x for x in b_mp)
        if bb > 0:
            split = -sum(x * y for x, y in zip(a_mp, b_mp)) / bb
            split = min(max(split, mpmath.mpf(0)), mpmath.mpf(1))
        points = [mpmath.mpf(0)] + ([split] if 0 < split < 1 else []) + [mpmath.mpf(1)]
        out = np.zeros((2, 3))
        for k in range(2):
            for c in range(3):
                def f(s, k=k, c=c):
                    w = [x + s * y for x, y in zip(a_mp, b_mp)]
                    return s ** k * mpmath.sqrt(sum(x * x for x in w)) * w[c]
                out[k, c] = float(mpmath.quad(f, points) * mpmath.mpf(scale) ** 2)
    return out


def strip_kinetic_energy(cylinders, density, ca, twist, points=2001):
    """Fluid kinetic energy 1/2 int Ca rho pi r^2 |v_n(x)|^2 dx of a link moving with body twist
    [v; omega], by the composite Simpson rule (exact here: the integrand is quadratic in x)."""
    v, w = np.asarray(twist[:3], float), np.asarray(twist[3:], float)
    total = 0.0
    s = np.linspace(0.0, 1.0, points)
    simpson = np.ones(points)
    simpson[1:-1:2], simpson[2:-1:2] = 4.0, 2.0
    simpson /= 3.0 * (points - 1)
    for cyl in cylinders:
        span = cyl.end - cyl.start
        length = np.linalg.norm(span)
        unit = span / length
        pts = cyl.start[None, :] + s[:, None] * span[None, :]
        vel = v[None, :] + np.cross(w[None, :], pts)
        v_n = vel - (vel @ unit)[:, None] * unit[None, :]
        total += 0.5 * ca * density * np.pi * cyl.radius ** 2 * length * \
            simpson @ np.sum(v_n * v_n, axis=1)
    return total


# --------------------------------------------------------------------------- manipulability
def ellipsoid_matrices(jac, mass, tau_max, bias, jdot_qd):
    """Reference ellipsoid quantities straight from docs/model.md section 4 (numpy.linalg only):
    A0, h_s, margin, A_s (None when saturated), centres of scaled and shifted ellipsoids."""
    minv = np.linalg.inv(mass)
    a0 = jac @ minv @ np.diag(tau_max)
    jpinv = np.linalg.pinv(jac, rcond=1e-10)
    h_s = bias - mass @ jpinv @ jdot_qd
    margin = tau_max - np.abs(h_s)
    a_s = None if np.any(margin <= 0) else jac @ minv @ np.diag(margin)
    scaled_center = (np.eye(jac.shape[0]) - jac @ jpinv) @ jdot_qd
    shifted_center = jdot_qd - jac @ minv @ bias
    return dict(a0=a0, h_s=h_s, margin=margin, a_s=a_s, scaled_center=scaled_center,
                shifted_center=shifted_center)


def gram_measure(a):
    """sqrt(det(A A^T)), 0 for a numerically negative determinant."""
    return float(np.sqrt(max(np.linalg.det(a @ a.T), 0.0)))


# --------------------------------------------------------------------------- capability zonotope
def torque_box_corners(jac, mass, bias, jdot_qd, tau_max):
    """The 2^n corners tau = s * tau_max (s in {-1, 1}^n) of the torque box and the tool
    accelerations they give, Jdot qd + J M^-1 (tau - h) (one linear solve for all corners).
    Returns (signs (2^n, n), accelerations (2^n, m) m/s^2)."""
    tau_max = np.asarray(tau_max, dtype=float)
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=tau_max.size)))
    torques = signs * tau_max
    accelerations = jdot_qd + (jac @ np.linalg.solve(mass, (torques - bias).T)).T
    return signs, accelerations


def corner_hull(points):
    """The convex hull of points (K, m): (normals (F, m), offsets (F,), measure, vertex indices).
    normals are the hull's unit outward facet normals, offsets the support values along them (the
    signed distance of each facet's plane from the origin, negative where the origin is outside
    it), measure its volume (m = 3), area (m = 2) or length (m = 1). Qhull for m >= 2; m = 1 is
    the segment [min, max] with normals +1, -1."""
    points = np.asarray(points, dtype=float)
    if points.shape[1] == 1:
        low, high = int(np.argmin(points[:, 0])), int(np.argmax(points[:, 0]))
        return (np.array([[1.0], [-1.0]]), np.array([points[high, 0], -points[low, 0]]),
                float(points[high, 0] - points[low, 0]), np.array([low, high]))
    hull = ConvexHull(points)
    return hull.equations[:, :-1], -hull.equations[:, -1], float(hull.volume), hull.vertices


def zero_acceleration_slack(jac, mass, bias, jdot_qd, tau_max):
    """The largest s <= 1 such that a torque with |tau_j| <= (1 - s) tau_max_j gives zero tool
    acceleration, Jdot qd + J M^-1 (tau - h) = 0 (a linear programme, scipy's HiGHS): > 0 when
    zero acceleration is inside the capability set (strictly, for a J of full row rank), < 0
    when it is outside, None when no torque at all gives it (J M^-1 not onto)."""
    tau_max = np.asarray(tau_max, dtype=float)
    n = tau_max.size
    gain = jac @ np.linalg.inv(mass)
    eye = np.eye(n)
    bounds_matrix = np.vstack([np.hstack([eye, tau_max[:, None]]),
                               np.hstack([-eye, tau_max[:, None]])])
    result = linprog(c=np.append(np.zeros(n), -1.0), A_ub=bounds_matrix,
                     b_ub=np.concatenate([tau_max, tau_max]),
                     A_eq=np.hstack([gain, np.zeros((gain.shape[0], 1))]),
                     b_eq=gain @ bias - jdot_qd, bounds=[(None, None)] * n + [(None, 1.0)],
                     method='highs')
    return float(result.x[-1]) if result.status == 0 else None


# --------------------------------------------------------------------------- paper 2-link arm
def planar_2link_mass(q, mass, length=1.0, extra_inertia=0.0, inertia_factor=1.0):
    """Paper eq. (31) (docs/model.md 6: "+ l2^2" is OCR noise) for two equal uniform links of
    `mass`, `length`; `extra_inertia` adds to each link's in-plane inertia about its COM
    (m r^2/4 for a solid cylinder); `inertia_factor` is m_hat/m (1.1 in water with 10 % added
    mass)."""
    m, l, c2 = mass * inertia_factor, length, np.cos(q[1])  # noqa: E741 (the link length)
    e = extra_inertia * inertia_factor
    m11 = m * l * l / 3.0 + m * l * l / 3.0 + m * l * l + m * l * l * c2 + 2.0 * e
    m12 = m * l * l / 3.0 + 0.5 * m * l * l * c2 + e
    m22 = m * l * l / 3.0 + e
    return np.array([[m11, m12], [m12, m22]])


def planar_2link_gravity(q, mass, displaced, length=1.0, g=9.81):
    """Paper eq. (33) (docs/model.md 6: nabla = displaced water mass) for gravity -g along y: the
    holding torques 1/2 (m1 - V1) g l c1 + (m2 - V2) g (l c1 + 1/2 l c12), 1/2 (m2 - V2) g l c12.
    (The OCR'd eq. (33) carries mixed signs; these are the physical holding torques of docs/model.md
    section 3, G = -sum J_c^T m g + buoyancy, for gravity along -y.)"""
    net, l = (mass - displaced) * g, length  # noqa: E741
    c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
    return np.array([0.5 * net * l * c1 + net * (l * c1 + 0.5 * l * c12), 0.5 * net * l * c12])


def planar_2link_kinematics(q, qd, length=1.0):
    """Tip position (x, y), J (2x2) and Jdot qd (2,) of the planar 2-link arm."""
    l = length  # noqa: E741
    s1, c1 = np.sin(q[0]), np.cos(q[0])
    s12, c12 = np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
    w1, w12 = qd[0], qd[0] + qd[1]
    tip = np.array([l * c1 + l * c12, l * s1 + l * s12])
    jac = np.array([[-l * s1 - l * s12, -l * s12], [l * c1 + l * c12, l * c12]])
    jdot_qd = -l * np.array([c1 * w1 ** 2 + c12 * w12 ** 2, s1 * w1 ** 2 + s12 * w12 ** 2])
    return tip, jac, jdot_qd


# --------------------------------------------------------------------------- random arms
def random_rotation(rng):
    """Uniformly random rotation matrix (QR of a Gaussian matrix, sign-fixed, det +1)."""
    qmat, rmat = np.linalg.qr(rng.normal(size=(3, 3)))
    qmat = qmat * np.sign(np.diag(rmat))
    if np.linalg.det(qmat) < 0:
        qmat[:, 0] = -qmat[:, 0]
    return qmat


def random_pose(rng, scale=0.4):
    out = np.eye(4)
    out[:3, :3] = random_rotation(rng)
    out[:3, 3] = rng.uniform(-scale, scale, 3)
    return out


def random_link(rng, n_cylinders=2):
    """A link with random mass, COM, PD inertia, volume, COB, symmetric PSD added mass and
    cylinders (all in its own frame)."""
    basis = random_rotation(rng)
    inertia = basis @ np.diag(rng.uniform(0.01, 0.3, 3)) @ basis.T
    factor = rng.normal(size=(6, 6)) * np.array([1.0, 1.0, 1.0, 0.3, 0.3, 0.3])
    added = 0.3 * factor @ factor.T
    cylinders = tuple(Cylinder(rng.uniform(-0.4, 0.4, 3), rng.uniform(-0.4, 0.4, 3),
                               rng.uniform(0.02, 0.1), rng.uniform(0.6, 1.3))
                      for _ in range(n_cylinders))
    return Link(mass=rng.uniform(0.5, 5.0), com=rng.uniform(-0.3, 0.3, 3), inertia=inertia,
                volume=rng.uniform(0.0, 3e-3), cob=rng.uniform(-0.3, 0.3, 3), added_mass=added,
                cylinders=cylinders)


def random_arm(rng, n=4, types=None, density=1000.0, general_axes=True):
    """A random spatial arm: arbitrary joint placements and (optionally) arbitrary joint axes,
    revolute/prismatic mix `types` (default alternating R, P, R, ...)."""
    types = types or ['revolute' if k % 2 == 0 else 'prismatic' for k in range(n)]
    joints = []
    for k, kind in enumerate(types):
        axis = rng.normal(size=3) if general_axes else np.array([0.0, 0.0, 1.0])
        joints.append(Joint(f'j{k}', kind, random_pose(rng), axis, random_pose(rng),
                            rng.uniform(20.0, 200.0), random_link(rng)))
    gravity = rng.normal(size=3)
    gravity *= 9.81 / np.linalg.norm(gravity)
    return Arm(name='random', base_frame='base', gravity=gravity, task_space=('x', 'y', 'z'),
               tool=rng.uniform(-0.2, 0.2, 3), fluid_density=density,
               current=rng.uniform(-0.3, 0.3, 3), joints=tuple(joints))


# --------------------------------------------------------------------------- test helpers
ARMS_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                        'config', 'arms')


def arm_path(name):
    """Absolute path of a bundled arm file, e.g. arm_path('paper_2link.yaml')."""
    return os.path.join(ARMS_DIR, name)


def with_limits(arm, limits):
    """A copy of `arm` with joint effort limits `limits` (N m | N, joint order)."""
    return dataclasses.replace(arm, joints=tuple(
        dataclasses.replace(j, effort_limit=float(t)) for j, t in zip(arm.joints, limits)))


def without_cylinders(arm):
    """The same arm without drag cylinders (added mass and buoyancy kept): a dry arm."""
    return _with_links(arm, cylinders=())


def without_added_mass(arm):
    """The same arm with every link's added-mass matrix zero."""
    return _with_links(arm, added_mass=np.zeros((6, 6)))


def _with_links(arm, **changes):
    return dataclasses.replace(arm, joints=tuple(
        dataclasses.replace(j, link=dataclasses.replace(j.link, **changes)) for j in arm.joints))


def rk4(acceleration, q, qd, dt, steps):
    """Classical Runge-Kutta of (q, qd)' = (qd, acceleration(q, qd)) from (q, qd) (any leading
    batch shape), `steps` steps of `dt` s; returns the trajectories (steps + 1, ...) of q, qd."""
    qs, qds = [q], [qd]
    for _ in range(steps):
        k1q, k1v = qd, acceleration(q, qd)
        k2q = qd + 0.5 * dt * k1v
        k2v = acceleration(q + 0.5 * dt * k1q, k2q)
        k3q = qd + 0.5 * dt * k2v
        k3v = acceleration(q + 0.5 * dt * k2q, k3q)
        k4q = qd + dt * k3v
        k4v = acceleration(q + dt * k3q, k4q)
        q = q + dt / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q)
        qd = qd + dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        qs.append(q)
        qds.append(qd)
    return np.array(qs), np.array(qds)


def relative_error(value, reference, floor=0.0):
    """max |value - reference| / max(max |reference|, floor): relative error, measured against
    `floor` (a natural scale of the quantity) where the reference itself is ~0."""
    value, reference = np.asarray(value, dtype=float), np.asarray(reference, dtype=float)
    scale = max(np.max(np.abs(reference)) if reference.size else 0.0, floor)
    err = np.max(np.abs(value - reference)) if reference.size else 0.0
    return err / scale if scale > 0 else err

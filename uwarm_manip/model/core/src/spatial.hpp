// Small spatial algebra (internal): twists [v; w] and wrenches [f; n] in body coordinates,
// transforms between a frame and its parent, 6x6 inertias about a frame origin.
#pragma once

#include <cmath>

#include "uwarm_manip/core.hpp"

namespace uwarm {
namespace spatial {

inline Mat3 skew(const Vec3& v) {
  Mat3 s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

// Rotation by `angle` about the unit `axis` (Rodrigues).
inline Mat3 axis_rotation(const Vec3& axis, double angle) {
  const Mat3 k = skew(axis);
  return Mat3::Identity() + std::sin(angle) * k + (1.0 - std::cos(angle)) * (k * k);
}

// Motion cross product nu x m = [w x m_v + v x m_w; w x m_w].
inline Vec6 motion_cross(const Vec6& nu, const Vec6& m) {
  Vec6 out;
  out.head<3>() = nu.tail<3>().cross(m.head<3>()) + nu.head<3>().cross(m.tail<3>());
  out.tail<3>() = nu.tail<3>().cross(m.tail<3>());
  return out;
}

// Force cross product nu x* f = [w x f; w x n + v x f].
inline Vec6 force_cross(const Vec6& nu, const Vec6& f) {
  Vec6 out;
  out.head<3>() = nu.tail<3>().cross(f.head<3>());
  out.tail<3>() = nu.tail<3>().cross(f.tail<3>()) + nu.head<3>().cross(f.head<3>());
  return out;
}

// A motion vector (twist or spatial acceleration) of the parent frame seen from a child frame
// placed at (r, p) in it: [r^T (v + w x p); r^T w].
inline Vec6 motion_to_child(const Mat3& r, const Vec3& p, const Vec6& m) {
  Vec6 out;
  out.head<3>().noalias() = r.transpose() * (m.head<3>() + m.tail<3>().cross(p));
  out.tail<3>().noalias() = r.transpose() * m.tail<3>();
  return out;
}

// Wrenches (columns) on a child frame placed at (r, p), added about the parent origin to
// `acc`: [r f; r n + p x (r f)] per column.
template <int Cols>
inline void add_forces_to_parent(const Mat3& r, const Vec3& p,
                                 const Eigen::Matrix<double, 6, Cols>& f,
                                 Eigen::Matrix<double, 6, Cols>& acc) {
  const Eigen::Matrix<double, 3, Cols> force = r * f.template topRows<3>();
  acc.template topRows<3>() += force;
  acc.template bottomRows<3>().noalias() += r * f.template bottomRows<3>();
  for (int c = 0; c < Cols; ++c) {
    acc.template bottomRows<3>().col(c) += p.cross(force.col(c));
  }
}

// r f and r n + p x (r f) of one wrench.
inline Vec6 force_to_parent(const Mat3& r, const Vec3& p, const Vec6& f) {
  Vec6 out;
  out.head<3>().noalias() = r * f.head<3>();
  out.tail<3>().noalias() = r * f.tail<3>();
  out.tail<3>() += p.cross(out.head<3>());
  return out;
}

// X^T I X: a 6x6 inertia about a child frame placed at (r, p) re-expressed about the parent
// origin in parent axes (X maps parent twists to child twists). With I = [[A, B], [B^T, C]]
// rotated to parent axes (A1, B1, C1) and P = [p]x:
// [[A1, B1 - A1 P], [B1^T + P A1, C1 + P B1 - B1^T P - P A1 P]].
inline Mat6 inertia_to_parent(const Mat3& r, const Vec3& p, const Mat6& inertia) {
  const Mat3 a1 = r * inertia.topLeftCorner<3, 3>() * r.transpose();
  const Mat3 b1 = r * inertia.topRightCorner<3, 3>() * r.transpose();
  const Mat3 c1 = r * inertia.bottomRightCorner<3, 3>() * r.transpose();
  const Mat3 px = skew(p);
  const Mat3 a1p = a1 * px;
  const Mat3 pb1 = px * b1;
  Mat6 out;
  out.topLeftCorner<3, 3>() = a1;
  out.topRightCorner<3, 3>() = b1 - a1p;
  out.bottomLeftCorner<3, 3>() = out.topRightCorner<3, 3>().transpose();
  out.bottomRightCorner<3, 3>() = c1 + pb1 + pb1.transpose() - px * a1p;
  return out;
}

// I nu for a rigid body: [m v - h x w; h x v + I_o w].
inline Vec6 times(const RigidBody& body, const Vec6& nu) {
  Vec6 out;
  out.head<3>() = body.mass * nu.head<3>() - body.first_moment.cross(nu.tail<3>());
  out.tail<3>() = body.first_moment.cross(nu.head<3>());
  out.tail<3>().noalias() += body.inertia * nu.tail<3>();
  return out;
}

inline Vec6 times(const Mat6& inertia, const Vec6& nu) { return inertia * nu; }

// The Newton-Euler wrench I a + nu x* (I nu) of an inertia at body twist nu and rate a.
template <typename Inertia>
inline Vec6 newton_euler(const Inertia& inertia, const Vec6& nu, const Vec6& a) {
  return times(inertia, a) + force_cross(nu, times(inertia, nu));
}

// A rigid body about a child frame placed at (r, p), about the parent origin in parent axes:
// m, h' = r h + m p, I_o' = r I_o r^T - ([r h]x [p]x + [p]x [r h]x + m [p]x^2).
inline void add_to_parent(const Mat3& r, const Vec3& p, const RigidBody& child,
                          RigidBody& parent) {
  const Vec3 hr = r * child.first_moment;
  const double m = child.mass;
  // [a]x [b]x + [b]x [a]x = a b^T + b a^T - 2 (a.b) I, [p]x^2 = p p^T - |p|^2 I.
  Mat3 shift = hr * p.transpose();
  shift += shift.transpose().eval();
  shift.diagonal().array() -= 2.0 * hr.dot(p);
  shift.noalias() += m * (p * p.transpose());
  shift.diagonal().array() -= m * p.squaredNorm();
  parent.mass += m;
  parent.first_moment += hr + m * p;
  parent.inertia.noalias() += r * child.inertia * r.transpose();
  parent.inertia -= shift;
}

// An amount and first moment about a child frame placed at (r, p), added about the parent
// origin in parent axes: amount, r h + amount p.
inline void add_to_parent(const Mat3& r, const Vec3& p, const PointMoment& child,
                          PointMoment& parent) {
  parent.amount += child.amount;
  parent.first_moment.noalias() += r * child.first_moment;
  parent.first_moment += child.amount * p;
}

// S . [-m g; -h x g]: the torque along the joint motion S that holds up mass m with first moment
// h (about the frame origin) against gravity g, all in one frame's coordinates.
inline double gravity_torque(const Vec6& s, double mass, const Vec3& first_moment,
                             const Vec3& g) {
  return -(mass * s.head<3>().dot(g) + s.tail<3>().dot(first_moment.cross(g)));
}

}  // namespace spatial
}  // namespace uwarm

// One evaluation: forward kinematics and twists, the Newton-Euler bias, the composite-rigid-body
// mass matrices, then the manipulability of both media (docs/model.md).
//
// Frames: frame i is joint i's frame after its motion (rigidly attached to link i), placed in
// frame i-1 at (local_rotation, local_translation). Twists and accelerations are body
// coordinates [v; w] of frame i. Two sets are propagated from the base: relative to the base
// (J, Jdot qd: what the arm does in the vehicle's frame) and relative to the water (the
// dynamics: the base moves through the water with twist nu_B - [c; 0] and body acceleration
// [a_B - w_B x (v_B - c); alpha_B]).
#include <algorithm>
#include <cmath>
#include <limits>

#include "internal.hpp"
#include "spatial.hpp"

namespace uwarm {

namespace {

using Eigen::Map;
using MapVec = Map<const Eigen::VectorXd>;

// Wrench columns of Data::Frame::wrench (and of Data::torques).
enum Column { kCoriolisWater = 0, kDragWater = 1, kCoriolisAir = 2, kColumns = 3 };

// Twists and accelerations relative to the water (body coordinates), the base moving through it
// with body twist `base_twist` and body-frame rate `base_accel`; needs the frames' placements.
void water_twists(const Model& model, Data& data, const double* qd, const Vec6& base_twist,
                  const Vec6& base_accel) {
  Vec6 twist = base_twist, accel = base_accel;
  for (int i = 0; i < model.dof(); ++i) {
    Data::Frame& f = data.frames[i];
    const Vec6 joint_twist = qd[i] * f.joint_motion;
    twist = spatial::motion_to_child(f.local_rotation, f.local_translation, twist) + joint_twist;
    accel = spatial::motion_to_child(f.local_rotation, f.local_translation, accel) +
            spatial::motion_cross(twist, joint_twist);
    f.twist = twist;
    f.accel = accel;
  }
}

// The frames' placements and the twists and accelerations relative to the base.
void forward(const Model& model, Data& data, const double* q, const double* qd) {
  const auto& joints = model.spec().joints;
  Mat3 rotation = Mat3::Identity();
  Vec3 origin = Vec3::Zero();
  Vec6 twist_base = Vec6::Zero(), accel_base = Vec6::Zero();
  for (int i = 0; i < model.dof(); ++i) {
    const JointSpec& joint = joints[i];
    Data::Frame& f = data.frames[i];
    f.local_translation = joint.placement_translation;
    if (joint.revolute) {
      const double sine = std::sin(q[i]), versine = 1.0 - std::cos(q[i]);
      f.local_rotation = joint.placement_rotation + sine * model.placed_skew()[i] +
                         versine * model.placed_skew2()[i];
      f.joint_motion << Vec3::Zero(), joint.axis;
    } else {
      f.local_rotation = joint.placement_rotation;
      f.local_translation.noalias() += joint.placement_rotation * (q[i] * joint.axis);
      f.joint_motion << joint.axis, Vec3::Zero();
    }
    origin += rotation * f.local_translation;
    rotation = rotation * f.local_rotation;
    f.rotation = rotation;
    f.origin = origin;
    if (joint.revolute) {        // base-frame S_i about the base origin: [o x R a; R a]
      const Vec3 axis = rotation * joint.axis;
      f.axis_base << origin.cross(axis), axis;
    } else {
      f.axis_base << rotation * joint.axis, Vec3::Zero();
    }
    const Vec6 joint_twist = qd[i] * f.joint_motion;
    twist_base = spatial::motion_to_child(f.local_rotation, f.local_translation, twist_base) +
                 joint_twist;
    accel_base = spatial::motion_to_child(f.local_rotation, f.local_translation, accel_base) +
                 spatial::motion_cross(twist_base, joint_twist);
    f.twist_base = twist_base;
    f.accel_base = accel_base;
  }
}

// The twists relative to the water, the base moving through it with body twist `base_twist`
// and rate `base_accel`: still water around a still base makes them those relative to the base.
void relative_to_water(const Model& model, Data& data, const double* qd, const Vec6& base_twist,
                       const Vec6& base_accel) {
  if (base_twist.isZero(0.0) && base_accel.isZero(0.0)) {
    for (Data::Frame& f : data.frames) {
      f.twist = f.twist_base;
      f.accel = f.accel_base;
    }
  } else {
    water_twists(model, data, qd, base_twist, base_accel);
  }
}

// Tool point, task Jacobian and Jdot qd (base frame, task rows): the rows of the 6 x n
// geometric Jacobian [J_v; J_w] of the tool point and the last link, and of its rate.
void tool(const Model& model, Data& data, const double* qd, double* out) {
  const ArmSpec& spec = model.spec();
  const Offsets& o = model.offsets();
  const int n = model.dof(), m = model.task_dim();
  const Data::Frame& last = data.frames[n - 1];
  const Vec3 position = last.origin + last.rotation * spec.tool;
  Map<Vec3>(out + o.ee_position) = position;
  Vec6 column;
  for (int j = 0; j < n; ++j) {       // the tool point's velocity v(0) + w x p per unit qd_j,
    const Vec6& s = data.frames[j].axis_base;           // and the last link's rate w
    column.head<3>() = s.head<3>() + s.tail<3>().cross(position);
    column.tail<3>() = s.tail<3>();
    for (int r = 0; r < m; ++r) data.jac(r, j) = column[spec.task_rows[r]];
  }
  // Classical acceleration of the tool point at qdd = 0, relative to the base, and the last
  // link's angular acceleration (its body-frame rate alpha is R^T dw/dt: w x w = 0).
  const Vec3 v = last.twist_base.head<3>(), w = last.twist_base.tail<3>();
  const Vec3 a = last.accel_base.head<3>(), alpha = last.accel_base.tail<3>();
  const Vec3& p = spec.tool;
  Vec6 accel;
  accel.head<3>() = last.rotation * (a + alpha.cross(p) + w.cross(v + w.cross(p)));
  accel.tail<3>() = last.rotation * alpha;
  for (int r = 0; r < m; ++r) data.jdot_qd[r] = accel[spec.task_rows[r]];
  data.tool_velocity.noalias() = data.jac.lazyProduct(MapVec(qd, n));
  Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      out + o.J, m, n) = data.jac;
  Map<Eigen::VectorXd>(out + o.Jdot_qd, m) = data.jdot_qd;
}

// Body wrenches of every link from its motion relative to the water: Newton-Euler (Kirchhoff)
// at qdd = 0 of the rigid body (air) plus the added mass (water), and drag (water).
void inertial_wrenches(const Model& model, Data& data, DragModel drag) {
  for (int i = 0; i < model.dof(); ++i) {
    Data::Frame& f = data.frames[i];
    const Vec6 rigid = spatial::newton_euler(model.bodies()[i], f.twist, f.accel);
    f.wrench.col(kCoriolisAir) = rigid;
    f.wrench.col(kCoriolisWater) = rigid;
    if (model.has_added_mass()) {
      f.wrench.col(kCoriolisWater) += spatial::newton_euler(model.added_inertia()[i], f.twist,
                                                            f.accel);
    }
    f.wrench.col(kDragWater).setZero();
  }
  add_drag_wrenches(model, data, model.spec().fluid_density, drag, kDragWater);
}

// Joint torques of the link wrenches (backward pass: each link's wrench carried to its parent)
// and, with `masses`, the composites of the subtree beyond each joint: mass matrices by the
// composite-rigid-body algorithm (air from the rigid composites, water = air + the added-mass
// composites') and the torques that hold gravity (air) or gravity minus buoyancy (water) from
// the composite masses, volumes and first moments, `gravity` in the base frame.
void backward(const Model& model, Data& data, bool masses, const Vec3& gravity) {
  const int n = model.dof();
  const bool added = model.has_added_mass();
  const double density = model.spec().fluid_density;
  for (int i = n - 1; i >= 0; --i) {
    Data::Frame& f = data.frames[i];
    const Eigen::Matrix<double, 1, kColumns> torque = f.joint_motion.transpose() * f.wrench;
    for (int c = 0; c < kColumns; ++c) data.torques[c][i] = torque[c];
    if (i > 0) {
      spatial::add_forces_to_parent<kColumns>(f.local_rotation, f.local_translation, f.wrench,
                                              data.frames[i - 1].wrench);
    }
    if (!masses) continue;
    // The composites of links i..n-1 about origin i: link i's own and its child's carried in.
    const JointSpec& joint = model.spec().joints[i];
    f.composite_rigid = model.bodies()[i];
    f.composite_volume = PointMoment{joint.volume, joint.volume_cob};
    if (added) f.composite_added = model.added_inertia()[i];
    if (i + 1 < n) {
      const Data::Frame& child = data.frames[i + 1];
      const Mat3& r = child.local_rotation;
      const Vec3& p = child.local_translation;
      spatial::add_to_parent(r, p, child.composite_rigid, f.composite_rigid);
      spatial::add_to_parent(r, p, child.composite_volume, f.composite_volume);
      if (added) f.composite_added += spatial::inertia_to_parent(r, p, child.composite_added);
    }
    const Vec3 g = f.rotation.transpose() * gravity;
    const RigidBody& body = f.composite_rigid;
    const PointMoment& volume = f.composite_volume;
    const double air = spatial::gravity_torque(f.joint_motion, body.mass, body.first_moment, g);
    data.gravity_torques[1][i] = air;
    data.gravity_torques[0][i] = air - density * spatial::gravity_torque(
        f.joint_motion, volume.amount, volume.first_moment, g);
    // Column i of M: F = I^c_i S_i in base coordinates about the base origin, M_ji = S_j . F
    // for every ancestor j (the pairing does not depend on the frame).
    const Vec6 force_air = spatial::times(f.composite_rigid, f.joint_motion);
    const Vec6 air_base = spatial::force_to_parent(f.rotation, f.origin, force_air);
    const Vec6 water_base =
        added ? spatial::force_to_parent(f.rotation, f.origin,
                                         Vec6(force_air + f.composite_added * f.joint_motion))
              : air_base;
    for (int j = i; j >= 0; --j) {
      const Vec6& s = data.frames[j].axis_base;
      data.mass[1](j, i) = data.mass[1](i, j) = s.dot(air_base);
      data.mass[0](j, i) = data.mass[0](i, j) = s.dot(water_base);
    }
  }
}

// The part of the bias due to the base's motion, per medium: (C + D) minus its value for a
// still base in the same current (G and F do not depend on the base's motion), and its largest
// share of a joint's torque limit. Zero, at no cost, when the base is still.
void vehicle_bias(const Model& model, Data& data, const double* qd, const Vec3& current,
                  const Vec6& base_twist, const Vec6& base_accel, DragModel drag, double* out) {
  const int n = model.dof();
  const Offsets& o = model.offsets();
  for (int k = 0; k < 2; ++k) {
    Map<Eigen::VectorXd>(out + o.media[k].vehicle_bias, n).setZero();
    out[o.media[k].vehicle_bias_fraction] = 0.0;
  }
  if (base_twist.isZero(0.0) && base_accel.isZero(0.0)) return;
  Data::VecN moving[kColumns];
  for (int c = 0; c < kColumns; ++c) moving[c] = data.torques[c];
  Vec6 still = Vec6::Zero();
  still.head<3>() = -current;
  water_twists(model, data, qd, still, Vec6::Zero());
  inertial_wrenches(model, data, drag);
  backward(model, data, false, Vec3::Zero());
  const Data::VecN part[2] = {moving[kCoriolisWater] + moving[kDragWater] -
                                  data.torques[kCoriolisWater] - data.torques[kDragWater],
                              moving[kCoriolisAir] - data.torques[kCoriolisAir]};
  for (int k = 0; k < 2; ++k) {
    Map<Eigen::VectorXd>(out + o.media[k].vehicle_bias, n) = part[k];
    double fraction = 0.0;
    for (int i = 0; i < n; ++i) {
      fraction = std::max(fraction, std::abs(part[k][i]) / model.spec().joints[i].effort_limit);
    }
    out[o.media[k].vehicle_bias_fraction] = fraction;
  }
  for (int c = 0; c < kColumns; ++c) data.torques[c] = moving[c];
}

// J's rank, the kinematic measure, J^+ Jdot qd and J J^+ Jdot qd (the same for both media): from
// J's QR when it is far from singular, else from its SVD. Returns the rank.
int jacobian_rank(const Model& model, Data& data, double* out) {
  const int m = model.task_dim();
  double& measure = out[model.offsets().kinematic_measure];
  if (full_rank_jacobian(data, measure)) {
    data.range_jdot.noalias() = data.jac.lazyProduct(data.pinv_jdot);
    return m;
  }
  data.map = data.jac.transpose();
  task_svd(data.map, data.svd, true);
  const double* sigma = data.svd.singular;                  // descending
  int rank = 0;
  const double largest = sigma[0];
  for (int r = 0; r < m; ++r) {
    if (sigma[r] > kRankTolerance * largest) ++rank;
  }
  measure = rank == m ? 1.0 : 0.0;
  if (rank == m) {
    for (int r = 0; r < m; ++r) measure *= sigma[r];
  }
  // J = L S R^T (left, right singular vectors), so J^+ = R S^+ L^T over the kept directions.
  data.pinv_jdot.setZero();
  for (int r = 0; r < rank; ++r) {
    const double along = data.svd.left.col(r).head(m).dot(data.jdot_qd) / sigma[r];
    data.pinv_jdot.noalias() += along * data.svd.right.col(r);
  }
  data.range_jdot.noalias() = data.jac.lazyProduct(data.pinv_jdot);
  return rank;
}

}  // namespace

void evaluate_kinematics(const Model& model, Data& data, const SampleInput& in, double* out) {
  const ArmSpec& spec = model.spec();
  const Offsets& o = model.offsets();
  const int n = model.dof();
  std::copy(in.q, in.q + n, out + o.q);
  std::copy(in.qd, in.qd + n, out + o.qd);
  Map<Vec3>(out + o.current) = in.current ? Vec3(Map<const Vec3>(in.current)) : spec.current;
  Map<Vec3>(out + o.gravity) = in.gravity ? Vec3(Map<const Vec3>(in.gravity)) : spec.gravity;
  Map<Vec6>(out + o.base_twist) =
      in.base_twist ? Vec6(Map<const Vec6>(in.base_twist)) : Vec6::Zero();
  Map<Vec6>(out + o.base_accel) =
      in.base_accel ? Vec6(Map<const Vec6>(in.base_accel)) : Vec6::Zero();
  forward(model, data, out + o.q, out + o.qd);
  tool(model, data, out + o.qd, out);
  data.rank = jacobian_rank(model, data, out);
  data.ellipsoid_medium = -1;
}

void evaluate_dynamics(const Model& model, Data& data, double* out, DragModel drag) {
  const ArmSpec& spec = model.spec();
  const Offsets& o = model.offsets();
  const int n = model.dof();
  const double* qd = out + o.qd;
  const Vec3 current = Map<const Vec3>(out + o.current);
  const Vec3 gravity = Map<const Vec3>(out + o.gravity);
  const Vec6 base_twist = Map<const Vec6>(out + o.base_twist);
  const Vec6 base_accel = Map<const Vec6>(out + o.base_accel);
  // The base through the water: twist nu_B - [c; 0], body-frame rate [a_B - w x (v - c); alpha].
  Vec6 water_twist = base_twist;
  water_twist.head<3>() -= current;
  Vec6 water_accel = base_accel;
  water_accel.head<3>() -= base_twist.tail<3>().cross(water_twist.head<3>());
  relative_to_water(model, data, qd, water_twist, water_accel);
  inertial_wrenches(model, data, drag);
  backward(model, data, true, gravity);
  vehicle_bias(model, data, qd, current, base_twist, base_accel, drag, out);

  // Joint friction: the same in both media.
  for (int i = 0; i < n; ++i) {
    const JointSpec& joint = spec.joints[i];
    const double rate = qd[i];
    const double sign = rate > 0.0 ? 1.0 : (rate < 0.0 ? -1.0 : 0.0);
    data.joint_work[i] = joint.damping * rate + joint.friction * sign;
  }
  for (int k = 0; k < kMediaCount; ++k) {
    const MediumOffsets& mo = o.media[k];
    Map<Eigen::VectorXd> coriolis(out + mo.C, n), dragged(out + mo.D, n),
        held(out + mo.G, n), friction(out + mo.F, n), bias(out + mo.bias, n);
    coriolis = data.torques[k == 0 ? kCoriolisWater : kCoriolisAir];
    held = data.gravity_torques[k];
    if (k == 0) dragged = data.torques[kDragWater]; else dragged.setZero();
    friction = data.joint_work;
    bias = coriolis + dragged + held + friction;
    for (int i = 0; i < n; ++i) data.mass[k](i, i) += spec.joints[i].armature;
    Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        out + mo.M, n, n) = data.mass[k];
  }
  data.ellipsoid_medium = -1;
}

bool evaluate_ellipsoids(const Model& model, Data& data, Medium medium, double* out) {
  const int k = static_cast<int>(medium);
  data.bias = Map<const Eigen::VectorXd>(out + model.offsets().media[k].bias, model.dof());
  data.ellipsoid_medium = -1;
  if (!manipulability(model, data, k, data.rank, out)) return false;
  data.ellipsoid_medium = k;
  return true;
}

bool evaluate_capability(const Model& model, Data& data, Medium medium, double* out) {
  const int k = static_cast<int>(medium);
  if (data.ellipsoid_medium != k && !evaluate_ellipsoids(model, data, medium, out)) return false;
  capability(model, data, model.offsets().media[k], data.rank, out);
  return true;
}

bool evaluate(const Model& model, Data& data, const SampleInput& in, double* out,
              DragModel drag) {
  evaluate_kinematics(model, data, in, out);
  evaluate_dynamics(model, data, out, drag);
  bool ok = true;
  for (int k = 0; k < kMediaCount; ++k) {
    const Medium medium = static_cast<Medium>(k);
    ok = evaluate_ellipsoids(model, data, medium, out) &&
         evaluate_capability(model, data, medium, out) && ok;
  }
  if (!ok) {
    std::fill(out, out + model.layout().size(), std::numeric_limits<double>::quiet_NaN());
  }
  return ok;
}

}  // namespace uwarm

namespace uwarm {

void inverse_dynamics(const Model& model, Data& data, const SampleInput& in, const double* qdd,
                      double* out, DragModel drag) {
  const ArmSpec& spec = model.spec();
  const int n = model.dof();
  const Vec3 current = in.current ? Vec3(Map<const Vec3>(in.current)) : spec.current;
  const Vec3 gravity = in.gravity ? Vec3(Map<const Vec3>(in.gravity)) : spec.gravity;
  const Vec6 base_twist = in.base_twist ? Vec6(Map<const Vec6>(in.base_twist)) : Vec6::Zero();
  const Vec6 base_accel = in.base_accel ? Vec6(Map<const Vec6>(in.base_accel)) : Vec6::Zero();
  // The same terms as `evaluate`: the base through the water, Newton-Euler and drag wrenches,
  // the composite-rigid-body mass matrices and the gravity-minus-buoyancy torques.
  Vec6 water_twist = base_twist;
  water_twist.head<3>() -= current;
  Vec6 water_accel = base_accel;
  water_accel.head<3>() -= base_twist.tail<3>().cross(water_twist.head<3>());
  forward(model, data, in.q, in.qd);
  relative_to_water(model, data, in.qd, water_twist, water_accel);
  inertial_wrenches(model, data, drag);
  backward(model, data, true, gravity);
  const Map<const Eigen::VectorXd> accel(qdd, n);
  for (int k = 0; k < 2; ++k) {
    Map<Eigen::VectorXd> tau(out + k * n, n);
    for (int i = 0; i < n; ++i) data.mass[k](i, i) += spec.joints[i].armature;
    tau.noalias() = data.mass[k] * accel;
    tau += data.torques[k == 0 ? kCoriolisWater : kCoriolisAir] + data.gravity_torques[k];
    if (k == 0) tau += data.torques[kDragWater];
    for (int i = 0; i < n; ++i) {
      const JointSpec& joint = spec.joints[i];
      const double rate = in.qd[i];
      const double sign = rate > 0.0 ? 1.0 : (rate < 0.0 ? -1.0 : 0.0);
      tau[i] += joint.damping * rate + joint.friction * sign;
    }
  }
}

}  // namespace uwarm

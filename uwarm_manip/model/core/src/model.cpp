// The compiled model: validation of an ArmSpec, the output layout, the per-medium inertias and
// the Gauss-Legendre rule of the drag integral; the workspace sized for a model.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "internal.hpp"
#include "spatial.hpp"
#include "uwarm_manip/core.hpp"

namespace uwarm {

namespace {

const char* const kMedia[2] = {"water", "air"};

bool finite(const Eigen::Ref<const Eigen::MatrixXd>& m) { return m.allFinite(); }

std::invalid_argument bad(int joint, const std::string& what) {
  return std::invalid_argument("joint " + std::to_string(joint) + ": " + what);
}

}  // namespace

// ------------------------------------------------------------------------------- Layout

std::size_t Layout::add(const std::string& name, std::vector<int> shape) {
  std::size_t count = 1;
  for (int extent : shape) count *= static_cast<std::size_t>(extent);
  fields_.push_back({name, size_, std::move(shape)});
  size_ += count;
  return fields_.back().offset;
}

void Layout::alias(const std::string& name, const std::string& target) {
  for (const Field& field : fields_) {
    if (field.name == target) {
      fields_.push_back({name, field.offset, field.shape});
      return;
    }
  }
  throw std::logic_error("layout: no field " + target);
}

std::size_t Layout::offset(const std::string& name) const {
  for (const Field& field : fields_) {
    if (field.name == name) return field.offset;
  }
  throw std::out_of_range("no output named " + name);
}

Layout::Layout(int n, int m) {
  add("q", {n});
  add("qd", {n});
  add("current", {3});
  add("gravity", {3});
  add("base_twist", {6});
  add("base_accel", {6});
  add("ee_position", {3});
  add("J", {m, n});
  add("Jdot_qd", {m});
  add("kinematic_measure", {});
  for (const char* medium : kMedia) {
    const std::string md = medium;
    for (const char* term : {"M"}) add(md + "/" + term, {n, n});
    for (const char* term : {"C", "D", "G", "F", "bias"}) add(md + "/" + term, {n});
    add(md + "/vehicle_bias", {n});
    add(md + "/vehicle_bias_fraction", {});
    add(md + "/inertia_only/measure", {});
    add(md + "/inertia_only/semi_axes", {m});
    add(md + "/inertia_only/axes", {m, m});
    add(md + "/inertia_only/center", {m});
    add(md + "/inertia_only/saturated", {});
    add(md + "/inertia_only/torque_margin", {n});
    add(md + "/scaled/measure", {});
    add(md + "/scaled/semi_axes", {m});
    add(md + "/scaled/axes", {m, m});
    add(md + "/scaled/center", {m});
    add(md + "/scaled/saturated", {});
    add(md + "/scaled/torque_margin", {n});
    for (const char* shared : {"measure", "semi_axes", "axes", "saturated", "torque_margin"}) {
      alias(md + "/shifted/" + shared, md + "/inertia_only/" + shared);
    }
    add(md + "/shifted/center", {m});
    alias(md + "/capability/center", md + "/shifted/center");
    add(md + "/capability/generators", {n, m});
    add(md + "/capability/guaranteed_acceleration", {});
    add(md + "/capability/volume", {});
    add(md + "/capability/max_deceleration", {});
    add(md + "/capability/guaranteed_angular_acceleration", {});
    add(md + "/capability/max_angular_deceleration", {});
  }
}

Offsets::Offsets(const Layout& layout) {
  q = layout.offset("q");
  qd = layout.offset("qd");
  current = layout.offset("current");
  gravity = layout.offset("gravity");
  base_twist = layout.offset("base_twist");
  base_accel = layout.offset("base_accel");
  ee_position = layout.offset("ee_position");
  jacobian = layout.offset("J");
  jdot_qd = layout.offset("Jdot_qd");
  kinematic_measure = layout.offset("kinematic_measure");
  for (int k = 0; k < 2; ++k) {
    const std::string md = std::string(kMedia[k]) + "/";
    MediumOffsets& o = media[k];
    o.mass = layout.offset(md + "M");
    o.coriolis = layout.offset(md + "C");
    o.drag = layout.offset(md + "D");
    o.gravity = layout.offset(md + "G");
    o.friction = layout.offset(md + "F");
    o.bias = layout.offset(md + "bias");
    o.vehicle_bias = layout.offset(md + "vehicle_bias");
    o.vehicle_fraction = layout.offset(md + "vehicle_bias_fraction");
    o.full.measure = layout.offset(md + "inertia_only/measure");
    o.full.semi_axes = layout.offset(md + "inertia_only/semi_axes");
    o.full.axes = layout.offset(md + "inertia_only/axes");
    o.full.center = layout.offset(md + "inertia_only/center");
    o.full.saturated = layout.offset(md + "inertia_only/saturated");
    o.full.torque_margin = layout.offset(md + "inertia_only/torque_margin");
    o.scaled.measure = layout.offset(md + "scaled/measure");
    o.scaled.semi_axes = layout.offset(md + "scaled/semi_axes");
    o.scaled.axes = layout.offset(md + "scaled/axes");
    o.scaled.center = layout.offset(md + "scaled/center");
    o.scaled.saturated = layout.offset(md + "scaled/saturated");
    o.scaled.torque_margin = layout.offset(md + "scaled/torque_margin");
    o.shifted_center = layout.offset(md + "shifted/center");
    o.generators = layout.offset(md + "capability/generators");
    o.guaranteed = layout.offset(md + "capability/guaranteed_acceleration");
    o.volume = layout.offset(md + "capability/volume");
    o.max_deceleration = layout.offset(md + "capability/max_deceleration");
    o.guaranteed_angular = layout.offset(md + "capability/guaranteed_angular_acceleration");
    o.max_angular_deceleration = layout.offset(md + "capability/max_angular_deceleration");
  }
}

// -------------------------------------------------------------------------------- Model

Model::Model(const ArmSpec& spec) : spec_(spec), n_(static_cast<int>(spec.joints.size())) {
  if (n_ < 1 || n_ > kMaxDof) {
    throw std::invalid_argument("an arm needs 1 to " + std::to_string(kMaxDof) +
                                " joints, got " + std::to_string(n_));
  }
  const int m = task_dim();
  if (m < 1 || m > kMaxTask) throw std::invalid_argument("task space needs 1 to 6 rows");
  for (int r = 0; r < m; ++r) {
    const int row = spec.task_rows[r];
    if (row < 0 || row > 5) {
      throw std::invalid_argument("task rows must be 0 to 5 (x, y, z, rx, ry, rz)");
    }
    for (int s = 0; s < r; ++s) {
      if (spec.task_rows[s] == row) throw std::invalid_argument("task rows repeat");
    }
  }
  if (!(spec.fluid_density >= 0.0) || !std::isfinite(spec.fluid_density)) {
    throw std::invalid_argument("fluid density must be finite and >= 0");
  }
  if (!spec.tool.allFinite()) throw std::invalid_argument("tool must be finite");
  for (int i = 0; i < n_; ++i) {
    JointSpec& joint = spec_.joints[i];
    const double norm = joint.axis.norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) throw bad(i, "axis must be a non-zero vector");
    joint.axis /= norm;
    const Mat3 rr = joint.placement_rotation.transpose() * joint.placement_rotation;
    if (!finite(joint.placement_rotation) || !rr.isIdentity(1e-9)) {
      throw bad(i, "placement rotation must be a rotation matrix");
    }
    if (!finite(joint.placement_translation) || !finite(joint.rigid_inertia) ||
        !finite(joint.added_inertia) || !finite(joint.mass_com) || !finite(joint.volume_cob)) {
      throw bad(i, "non-finite placement, inertia or buoyancy data");
    }
    if (!(joint.effort_limit > 0.0) || !std::isfinite(joint.effort_limit)) {
      throw bad(i, "effort limit must be positive and finite");
    }
    for (double value : {joint.mass, joint.volume, joint.armature, joint.damping,
                         joint.friction}) {
      if (!(value >= 0.0) || !std::isfinite(value)) {
        throw bad(i, "mass, volume, armature, damping and friction must be finite and >= 0");
      }
    }
    // The rigid inertia must be a rigid body's: [[m I, -[h]x], [[h]x, I_o]] with the given
    // mass and first moment.
    RigidBody body;
    body.mass = joint.mass;
    body.first_moment = joint.mass_com;
    body.inertia = joint.rigid_inertia.bottomRightCorner<3, 3>();
    Mat6 rebuilt = Mat6::Zero();
    rebuilt.topLeftCorner<3, 3>() = body.mass * Mat3::Identity();
    rebuilt.topRightCorner<3, 3>() = -spatial::skew(body.first_moment);
    rebuilt.bottomLeftCorner<3, 3>() = spatial::skew(body.first_moment);
    rebuilt.bottomRightCorner<3, 3>() = body.inertia;
    const double scale = std::max(1.0, joint.rigid_inertia.cwiseAbs().maxCoeff());
    if (!((rebuilt - joint.rigid_inertia).cwiseAbs().maxCoeff() <= 1e-9 * scale)) {
      throw bad(i, "rigid inertia does not match its mass and first moment");
    }
    const Mat6 asymmetry = joint.added_inertia - joint.added_inertia.transpose();
    if (!(asymmetry.cwiseAbs().maxCoeff() <=
          1e-9 * std::max(1.0, joint.added_inertia.cwiseAbs().maxCoeff()))) {
      throw bad(i, "added inertia must be symmetric");
    }
    const Mat3 k = spatial::skew(joint.axis);
    placed_skew_.push_back(joint.placement_rotation * k);
    placed_skew2_.push_back(joint.placement_rotation * k * k);
    bodies_.push_back(body);
    added_.push_back(joint.added_inertia);
    has_added_mass_ = has_added_mass_ || !joint.added_inertia.isZero(0.0);
  }
  for (const CylinderSpec& cylinder : spec_.cylinders) {
    if (cylinder.link < 0 || cylinder.link >= n_) {
      throw std::invalid_argument("cylinder on a link that does not exist");
    }
    const double length = (cylinder.end - cylinder.start).norm();
    if (!(length > 0.0) || !std::isfinite(length) || !(cylinder.radius > 0.0) ||
        !std::isfinite(cylinder.radius) || !(cylinder.cd >= 0.0) || !std::isfinite(cylinder.cd)) {
      throw std::invalid_argument("cylinder needs a finite non-zero length, radius > 0, cd >= 0");
    }
  }
  effort_limits_.resize(n_);
  for (int i = 0; i < n_; ++i) effort_limits_[i] = spec_.joints[i].effort_limit;
  layout_ = Layout(n_, m);
  offsets_ = Offsets(layout_);
}

Data::Data(const Model& model) : frames(model.dof()) {
  const int n = model.dof(), m = model.task_dim();
  for (int k = 0; k < 2; ++k) mass[k].setZero(n, n);
  factor.setZero(n, n);
  inverse_pivots.setZero(n);
  jac.setZero(m, n);
  solved.setZero(n, m);
  map.setZero(n, m);
  scaled_map.setZero(n, m);
  for (auto& column : torques) column.setZero(n);
  for (auto& column : gravity_torques) column.setZero(n);
  for (VecN* v : {&bias, &pinv_jdot, &joint_work}) v->setZero(n);
  for (VecM* v : {&jdot_qd, &tool_velocity, &range_jdot}) v->setZero(m);
  for (TaskSvd* s : {&svd, &ellipsoid_svd[0], &ellipsoid_svd[1]}) {
    s->left.setIdentity();
    s->right.setZero(n, m);
  }
}

}  // namespace uwarm

// The compiled model: validation of an ArmSpec, the output layout from the tables of
// outputs.hpp, the per-medium inertias and
// the Gauss-Legendre rule of the drag integral; the workspace sized for a model.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "internal.hpp"
#include "spatial.hpp"
#include "uwarm_manip/core.hpp"

namespace uwarm {

namespace {

const char* const kMediumNames[] = {
#define UWARM_NAME(id, name) name,
    UWARM_MEDIA(UWARM_NAME)
#undef UWARM_NAME
};
const char* const kKindNames[] = {
#define UWARM_NAME(kind) #kind,
    UWARM_ELLIPSOID_KINDS(UWARM_NAME)
#undef UWARM_NAME
};

bool finite(const Eigen::Ref<const Eigen::MatrixXd>& m) { return m.allFinite(); }

std::invalid_argument bad(int joint, const std::string& what) {
  return std::invalid_argument("joint " + std::to_string(joint) + ": " + what);
}

// The field table: every row of outputs.hpp's tables with its full name, in buffer order.
std::vector<FieldInfo> build_field_table() {
  std::vector<FieldInfo> table;
  auto add = [&](const std::string& name, Part part, int medium, int kind, Shape shape,
                 Kind value, const char* unit, Alias alias, const char* description) {
    const bool shared = alias == Alias::kShiftedCenter ||
                        (alias == Alias::kInertiaOnly &&
                         kind == static_cast<int>(EllipsoidKind::shifted));
    table.push_back({name, part, medium, kind, shape, value, unit, shared, description});
  };
#define UWARM_ROW(part, medium, kind, prefix)                                      \
  [&](const char* name, Shape shape, Kind value, const char* unit, Alias alias,   \
      const char* description) {                                                  \
    add(prefix + std::string(name), part, medium, kind, shape, value, unit, alias, \
        description);                                                             \
  }
#define UWARM_ADD(name, shape, kind, unit, alias, description) \
  row(#name, shape, Kind::kind, unit, Alias::alias, description);
  {
    auto row = UWARM_ROW(Part::kState, -1, -1, "");
    UWARM_STATE_FIELDS(UWARM_ADD)
  }
  {
    auto row = UWARM_ROW(Part::kKinematics, -1, -1, "");
    UWARM_KINEMATIC_FIELDS(UWARM_ADD)
  }
  for (int md = 0; md < kMediaCount; ++md) {
    const std::string medium = std::string(kMediumNames[md]) + "/";
    {
      auto row = UWARM_ROW(Part::kMedium, md, -1, medium);
      UWARM_MEDIUM_FIELDS(UWARM_ADD)
    }
    for (int k = 0; k < kEllipsoidKinds; ++k) {
      auto row = UWARM_ROW(Part::kEllipsoid, md, k, medium + kKindNames[k] + "/");
      UWARM_ELLIPSOID_FIELDS(UWARM_ADD)
    }
    {
      auto row = UWARM_ROW(Part::kCapability, md, -1, medium + "capability/");
      UWARM_CAPABILITY_FIELDS(UWARM_ADD)
    }
  }
#undef UWARM_ADD
#undef UWARM_ROW
  return table;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at)) {
    text.replace(at, from.size(), to);
    at += to.size();
  }
  return text;
}

const FieldInfo& find_field(const std::string& name) {
  for (const FieldInfo& field : field_table()) {
    if (field.name == name) return field;
  }
  throw std::logic_error("outputs.hpp: a report names no field " + name);
}

// kReports expanded: the common rows, then per medium its rows (each per ellipsoid kind where
// it says {kind}).
std::vector<ReportInfo> build_report_table() {
  std::vector<ReportInfo> table;
  auto expand = [&](const Report& report, const std::string& medium, const std::string& kind) {
    auto text = [&](const char* pattern) {
      std::string label = kind;
      std::replace(label.begin(), label.end(), '_', '-');
      return replaced(replaced(replaced(pattern, "{medium}", medium), "{kind_label}", label),
                      "{kind}", kind);
    };
    const FieldInfo& field = find_field(text(report.field));
    std::string group;
    if (field.part == Part::kEllipsoid) group = kKindNames[field.ellipsoid];
    if (field.part == Part::kCapability) group = "capability";
    table.push_back({text(report.key), field.name, report.element, report.where, field.kind,
                     *report.unit ? report.unit : field.unit,
                     *report.description ? text(report.description) : field.description,
                     medium, group, report.rows});
  };
  auto per_medium = [](const Report& r) { return std::strstr(r.key, "{medium}") != nullptr; };
  for (const Report& report : kReports) {
    if (!per_medium(report)) expand(report, "", "");
  }
  for (const char* medium : kMediumNames) {
    for (const Report& report : kReports) {
      if (!per_medium(report)) continue;
      if (std::strstr(report.key, "{kind}") == nullptr) {
        expand(report, medium, "");
      } else {
        for (const char* kind : kKindNames) expand(report, medium, kind);
      }
    }
  }
  return table;
}

}  // namespace

const char* medium_name(Medium medium) { return kMediumNames[static_cast<int>(medium)]; }
const char* ellipsoid_name(EllipsoidKind kind) { return kKindNames[static_cast<int>(kind)]; }

const std::vector<FieldInfo>& field_table() {
  static const std::vector<FieldInfo> table = build_field_table();
  return table;
}

const std::vector<ReportInfo>& report_table() {
  static const std::vector<ReportInfo> table = build_report_table();
  return table;
}

// ------------------------------------------------------------------------------- Layout

Layout::Layout(int n, int m) {
  for (const FieldInfo& info : field_table()) {
    std::vector<int> shape;
    std::size_t count = 1;
    for (int d = 0; d < info.shape.rank; ++d) {
      shape.push_back(extent(info.shape.dims[d], n, m));
      count *= static_cast<std::size_t>(shape.back());
    }
    std::size_t offset = size_;
    if (info.alias) {          // the shifted ellipsoid's shared fields, the capability's centre
      const std::string& name = info.name;
      const std::string medium = name.substr(0, name.find('/') + 1);
      const std::string field = name.substr(name.rfind('/') + 1);
      const char* kind = ellipsoid_name(info.part == Part::kCapability
                                            ? EllipsoidKind::shifted
                                            : EllipsoidKind::inertia_only);
      offset = this->field(medium + kind + "/" + field).offset;
    } else {
      size_ += count;
    }
    fields_.push_back({info.name, offset, std::move(shape), &info});
  }
}

const Layout::Field& Layout::field(const std::string& name) const {
  for (const Field& field : fields_) {
    if (field.name == name) return field;
  }
  throw std::out_of_range("no output named " + name);
}

namespace {
// A medium's member for `kind`: MediumOffsets and MediumResult both name one per ellipsoid kind.
template <class Medium>
const auto& ellipsoid_of(const Medium& medium, EllipsoidKind kind) {
  switch (kind) {
#define UWARM_CASE(kind) \
  case EllipsoidKind::kind: return medium.kind;
    UWARM_ELLIPSOID_KINDS(UWARM_CASE)
#undef UWARM_CASE
  }
  return medium.inertia_only;
}
}  // namespace

const EllipsoidOffsets& MediumOffsets::ellipsoid(EllipsoidKind kind) const {
  return ellipsoid_of(*this, kind);
}

const EllipsoidResult& MediumResult::ellipsoid(EllipsoidKind kind) const {
  return ellipsoid_of(*this, kind);
}

Offsets::Offsets(const Layout& layout) {
#define UWARM_RESOLVE(name, ...) target.name = layout.offset(prefix + #name);
  {
    Offsets& target = *this;
    const std::string prefix;
    UWARM_STATE_FIELDS(UWARM_RESOLVE)
    UWARM_KINEMATIC_FIELDS(UWARM_RESOLVE)
  }
  for (int md = 0; md < kMediaCount; ++md) {
    const std::string medium = std::string(kMediumNames[md]) + "/";
    {
      MediumOffsets& target = media[md];
      const std::string& prefix = medium;
      UWARM_MEDIUM_FIELDS(UWARM_RESOLVE)
    }
#define UWARM_KIND_ADDRESS(kind) &media[md].kind,
    EllipsoidOffsets* kinds[] = {UWARM_ELLIPSOID_KINDS(UWARM_KIND_ADDRESS)};
#undef UWARM_KIND_ADDRESS
    for (int k = 0; k < kEllipsoidKinds; ++k) {
      EllipsoidOffsets& target = *kinds[k];
      const std::string prefix = medium + kKindNames[k] + "/";
      UWARM_ELLIPSOID_FIELDS(UWARM_RESOLVE)
    }
    {
      CapabilityOffsets& target = media[md].capability;
      const std::string prefix = medium + "capability/";
      UWARM_CAPABILITY_FIELDS(UWARM_RESOLVE)
    }
  }
#undef UWARM_RESOLVE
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

// uwarm_manip compiled evaluation core: the underwater dynamic model of a serial arm and its
// dynamic-manipulability measures, water and air side by side (docs/model.md).
//
// Use (C++17, Eigen 3.4, no Python needed):
//
//   uwarm::ArmSpec spec = ...;             // joints, links, cylinders, tool, task rows
//   const uwarm::Model model(spec);        // immutable, built once (throws std::invalid_argument)
//   uwarm::Data data(model);               // per-thread workspace, reused between calls
//   std::vector<double> out(model.layout().size());
//   uwarm::SampleInput in{q, qd};          // pointers to n joint positions and velocities
//   uwarm::evaluate(model, data, in, out.data());
//   const uwarm::Result result(model, out.data());   // named views into `out`
//   double w = result.medium(uwarm::Medium::kWater).scaled.measure;
//
// One evaluation allocates nothing. Units SI: m, kg, s, rad, N, N m. Frames: the arm's base
// frame (REP 103) for gravity, current, base motion, J and every task-space result; twists
// [v; w] linear part first.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "uwarm_manip/outputs.hpp"

namespace uwarm {

constexpr int kMaxDof = 16;   // joints per arm (the fixed-capacity workspaces)
constexpr int kMaxTask = 6;   // task rows (x, y, z, rx, ry, rz)

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using VecN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;   // n joint values

// A rigid body's 6x6 inertia about a frame origin in its 10 parameters: mass (kg), first
// moment h = mass x centre of mass (kg m) and the 3x3 inertia about the origin (kg m^2):
// [[m I, -[h]x], [[h]x, I_o]].
struct RigidBody {
  double mass = 0.0;
  Vec3 first_moment = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();
};

// An amount (a mass, kg, or a displaced volume, m^3) and its first moment about a frame origin
// (amount x its centre, kg m or m^4): all that gravity and buoyancy see of a body.
struct PointMoment {
  double amount = 0.0;
  Vec3 first_moment = Vec3::Zero();
};

// One joint and the link it moves, everything in the joint's (moved) frame: the recursion's
// frame i is the joint frame after its motion, rigidly attached to link i.
struct JointSpec {
  bool revolute = true;         // else prismatic
  Mat3 placement_rotation = Mat3::Identity();     // joint frame i in frame i-1 at q = 0
  Vec3 placement_translation = Vec3::Zero();      // m
  Vec3 axis = Vec3::UnitZ();    // unit motion axis in frame i
  Mat6 rigid_inertia = Mat6::Zero();   // 6x6 about the frame origin, [v; w] order
  Mat6 added_inertia = Mat6::Zero();   // 6x6 added mass (water), same convention
  double mass = 0.0;            // kg
  Vec3 mass_com = Vec3::Zero(); // mass x centre of mass, kg m
  double volume = 0.0;          // displaced volume, m^3
  Vec3 volume_cob = Vec3::Zero();      // volume x centre of buoyancy, m^4
  double effort_limit = 1.0;    // N m or N, > 0
  double armature = 0.0;        // kg m^2 or kg, added to M's diagonal
  double damping = 0.0;         // viscous, N m s/rad or N s/m
  double friction = 0.0;        // Coulomb, N m or N
};

// A drag cylinder on link `link`: axis from `start` to `end` (m, frame of joint `link`).
struct CylinderSpec {
  int link = 0;
  Vec3 start = Vec3::Zero();
  Vec3 end = Vec3::UnitX();
  double radius = 0.0;          // m
  double cd = 0.0;              // cross-flow drag coefficient
};

struct ArmSpec {
  std::vector<JointSpec> joints;
  std::vector<CylinderSpec> cylinders;
  Vec3 tool = Vec3::Zero();     // tool point in the last joint frame, m
  // Rows of the tool's 6 x n geometric Jacobian [J_v; J_w] (base frame) that make the task
  // space, in order: 0, 1, 2 = x, y, z (the tool point's linear velocity, m/s), 3, 4, 5 =
  // rx, ry, rz (the last link's angular velocity, rad/s).
  std::vector<int> task_rows;
  double fluid_density = 1000.0;       // kg/m^3 of the water medium
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);  // default gravity, m/s^2, base frame
  Vec3 current = Vec3::Zero();           // default water velocity, m/s, base frame
};

// Media and ellipsoid kinds (outputs.hpp).
enum class Medium : int {
#define UWARM_MEDIUM_ENUM(id, name) id,
  UWARM_MEDIA(UWARM_MEDIUM_ENUM)
#undef UWARM_MEDIUM_ENUM
};
enum class EllipsoidKind : int {
#define UWARM_KIND_ENUM(kind) kind,
  UWARM_ELLIPSOID_KINDS(UWARM_KIND_ENUM)
#undef UWARM_KIND_ENUM
};
#define UWARM_COUNT(...) +1
constexpr int kMediaCount = 0 UWARM_MEDIA(UWARM_COUNT);
constexpr int kEllipsoidKinds = 0 UWARM_ELLIPSOID_KINDS(UWARM_COUNT);
#undef UWARM_COUNT
const char* medium_name(Medium medium);            // "water", "air"
const char* ellipsoid_name(EllipsoidKind kind);    // "inertia_only", ...

// One field of the output tables (outputs.hpp) with its full buffer name: "q", "J",
// "water/M", "water/scaled/semi_axes", "air/capability/volume". medium, ellipsoid: indices
// (-1: none); shape in symbolic extents (kJoints, kTaskRows or a count).
struct FieldInfo {
  std::string name;
  Part part;
  int medium;
  int ellipsoid;
  Shape shape;
  Kind kind;
  std::string unit;
  bool alias;                  // its values are another field's (Alias)
  std::string description;
};
// Every field in buffer order (the state, the kinematics, then per medium its terms, its
// ellipsoids and its capability), model-independent.
const std::vector<FieldInfo>& field_table();

// One reported value of kReports, expanded to its media and ellipsoid kinds: its key, the field
// and the element of it (0, kLast or kWhole), where it goes (Where bits), the field's kind,
// unit and description (the report's own where it has them), its medium ("" if common) and
// group (the ellipsoid kind or "capability" its field belongs to, else "").
struct ReportInfo {
  std::string key, field;
  int element;
  unsigned where;
  Kind kind;
  std::string unit, description, medium, group;
  std::string rows;            // "linear" | "angular": needs such task rows; "" any task
};
const std::vector<ReportInfo>& report_table();

// Where each field lives in an output buffer of `size()` doubles for an arm of n joints and m
// task rows: field_table() with its shapes resolved, offsets in table order; an alias field has
// the offset of the field it shares.
class Layout {
 public:
  struct Field {
    std::string name;
    std::size_t offset;
    std::vector<int> shape;
    const FieldInfo* info;
  };
  Layout() = default;
  Layout(int n, int m);
  std::size_t size() const { return size_; }
  const std::vector<Field>& fields() const { return fields_; }
  const Field& field(const std::string& name) const;   // throws std::out_of_range
  std::size_t offset(const std::string& name) const { return field(name).offset; }

 private:
  std::vector<Field> fields_;
  std::size_t size_ = 0;
};

// The layout's offsets resolved once, one member per field of the tables (no name look-ups per
// sample): offsets().media[medium].scaled.semi_axes.
#define UWARM_OFFSET_MEMBER(name, ...) std::size_t name = 0;
struct EllipsoidOffsets {
  UWARM_ELLIPSOID_FIELDS(UWARM_OFFSET_MEMBER)
};
struct CapabilityOffsets {
  UWARM_CAPABILITY_FIELDS(UWARM_OFFSET_MEMBER)
};
struct MediumOffsets {
  UWARM_MEDIUM_FIELDS(UWARM_OFFSET_MEMBER)
#define UWARM_KIND_MEMBER(kind) EllipsoidOffsets kind;
  UWARM_ELLIPSOID_KINDS(UWARM_KIND_MEMBER)
#undef UWARM_KIND_MEMBER
  CapabilityOffsets capability;
  const EllipsoidOffsets& ellipsoid(EllipsoidKind kind) const;
};
struct Offsets {
  Offsets() = default;
  explicit Offsets(const Layout& layout);
  UWARM_STATE_FIELDS(UWARM_OFFSET_MEMBER)
  UWARM_KINEMATIC_FIELDS(UWARM_OFFSET_MEMBER)
  MediumOffsets media[kMediaCount];
  const MediumOffsets& medium(Medium medium) const { return media[static_cast<int>(medium)]; }
};
#undef UWARM_OFFSET_MEMBER

// The immutable compiled model (Pinocchio's Model): per-joint constants, media inertias,
// buoyancy terms, cylinders, limits. Built once from an ArmSpec; validates it.
class Model {
 public:
  explicit Model(const ArmSpec& spec);
  int dof() const { return n_; }
  int task_dim() const { return static_cast<int>(spec_.task_rows.size()); }
  const ArmSpec& spec() const { return spec_; }
  const Layout& layout() const { return layout_; }
  const Offsets& offsets() const { return offsets_; }
  // Per-joint inertias: the rigid body (air) and the added mass (water = rigid + added).
  const std::vector<RigidBody>& bodies() const { return bodies_; }
  const std::vector<Mat6>& added_inertia() const { return added_; }
  bool has_added_mass() const { return has_added_mass_; }
  // Rodrigues terms of each revolute joint's motion, premultiplied by its placement rotation:
  // local rotation = P + sin q (P K) + (1 - cos q) (P K^2), K = [axis]x.
  const std::vector<Mat3>& placed_skew() const { return placed_skew_; }
  const std::vector<Mat3>& placed_skew2() const { return placed_skew2_; }
  const VecN& effort_limits() const { return effort_limits_; }    // tau_max, N m | N

 private:
  ArmSpec spec_;
  int n_ = 0;
  Layout layout_;
  Offsets offsets_;
  std::vector<RigidBody> bodies_;
  std::vector<Mat6> added_;
  bool has_added_mass_ = false;
  std::vector<Mat3> placed_skew_, placed_skew2_;
  VecN effort_limits_;
};

// Per-thread workspace (Pinocchio's Data): every intermediate of one evaluation, sized once.
struct Data {
  explicit Data(const Model& model);
  struct Frame {
    Mat3 local_rotation, rotation;     // frame i in frame i-1; in the base frame
    Vec3 local_translation, origin;    // m
    Vec6 twist_base, accel_base;       // body twist / rate relative to the base (J, Jdot qd)
    Vec6 twist, accel;                 // relative to the water (dynamics), body coordinates
    Vec6 joint_motion;                 // S_i: unit joint twist in frame i
    Vec6 axis_base;                    // S_i in base coordinates, about the base origin
    Eigen::Matrix<double, 6, 3> wrench;   // C, D water; C air (body, about origin)
    RigidBody composite_rigid;         // composite inertias of the subtree: rigid, added;
    Mat6 composite_added;
    PointMoment composite_volume;      // its displaced volume
  };
  std::vector<Frame> frames;
  using MatN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxDof>;
  using MatNM = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxTask>;
  using MatMN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTask, kMaxDof>;
  using VecN = uwarm::VecN;
  using VecM = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxTask, 1>;
  MatN mass[2], factor;               // M per medium; Cholesky factor workspace
  VecN inverse_pivots;                 // 1 / diagonal of the Cholesky factor
  MatNM solved, map, scaled_map;      // M^-1 J^T; transposed task maps being factored
  MatMN jac;                          // J
  VecN torques[3], gravity_torques[2];   // of the wrench columns; G per medium
  VecN bias, pinv_jdot, joint_work;   // h of the medium at hand; J^+ Jdot qd; F (joint friction)
  VecM jdot_qd, tool_velocity, range_jdot;   // range_jdot: J J^+ Jdot qd
  // The SVD of a task map A (m x n): singular values (descending), left singular vectors
  // (columns of left, m x m used) and, when asked, the right ones (n x m).
  struct TaskSvd {
    double singular[kMaxTask];
    Eigen::Matrix<double, kMaxTask, kMaxTask> left;   // the top-left m x m block used
    MatNM right;
  };
  TaskSvd svd;                         // J's
  TaskSvd ellipsoid_svd[2];            // the last inertia-only and scaled maps' (warm starts)
  int rank = 0;                        // J's rank (evaluate_kinematics)
  int ellipsoid_medium = -1;           // the medium whose ellipsoids ran last (-1: none since
                                       // the dynamics): `solved` holds its M^-1 J^T
};

// One sample. q, qd: n values (rad | m, rad/s | m/s). The rest may be null: current (3, m/s,
// water velocity relative to the world, base-frame coordinates; null = the spec's), gravity
// (3, m/s^2, base frame; null = the spec's), base_twist (6: base origin velocity and angular
// velocity relative to the world, base frame; null = zero), base_accel (6: classical
// acceleration of the base origin and angular acceleration; null = zero).
struct SampleInput {
  const double* q = nullptr;
  const double* qd = nullptr;
  const double* current = nullptr;
  const double* gravity = nullptr;
  const double* base_twist = nullptr;
  const double* base_accel = nullptr;
};

enum class DragModel { kExact = 0, kPaper = 1 };

// The largest magnitude of each input component the model evaluates. Beyond them no arm
// operates, and products of velocities (C qd, |w_n| w_n) lose all precision on the way to
// overflow (from ~1e154); the Python binding refuses such inputs with a ValueError, C++ callers
// check them with `check_sample`.
struct InputBounds {
  double position = 1e4;           // |q_i|, rad | m
  double velocity = 1e3;           // |qd_i|, rad/s | m/s
  double current = 1e2;            // |c_k|, m/s
  double gravity = 1e3;            // |g_k|, m/s^2
  double base_twist = 1e3;         // |v_k| m/s, |w_k| rad/s
  double base_accel = 1e5;         // |a_k| m/s^2, |alpha_k| rad/s^2
};

// "" when `count` values of input `name` are finite and within +-`bound` (`unit`), else one line
// naming the input, the first bad value and the bound. The one check of an input's values:
// `check_sample` and the Python binding use it.
std::string check_values(const char* name, const double* values, std::size_t count, double bound,
                         const char* unit);

// "" when every component of the sample is finite and within `bounds`, else the line of
// `check_values` for the first bad input.
std::string check_sample(const Model& model, const SampleInput& input,
                         const InputBounds& bounds = InputBounds());

// Evaluate one sample into `out` (layout().size() doubles): the four stages below, both media.
// Returns false (and fills `out` with NaN) only if a mass matrix is not positive definite,
// which a validated Model and finite inputs never give.
bool evaluate(const Model& model, Data& data, const SampleInput& input, double* out,
              DragModel drag = DragModel::kExact);

// The stages `evaluate` composes, for a caller that needs only part of the result (the water
// medium's scaled measure at 1 kHz: kinematics, dynamics, ellipsoids of Medium::kWater). Each
// writes its fields of `out` and reads what the earlier stages left in `out` and `data`; run
// them in this order on one workspace, the same bits as `evaluate` gives.
//  - kinematics: the state fields (the inputs with their defaults), ee_position, J, Jdot_qd,
//    kinematic_measure (and J's rank, its pseudo-inverse terms in `data`);
//  - dynamics: per medium M, C, D, G, F, bias, vehicle_bias, vehicle_bias_fraction;
//  - ellipsoids: one medium's inertia_only, scaled and shifted ellipsoids; false if its M is not
//    positive definite (nothing else is written then);
//  - capability: one medium's capability zonotope, from the ellipsoids of that medium (run
//    first when they were not the last stage on `data`); false as for ellipsoids.
void evaluate_kinematics(const Model& model, Data& data, const SampleInput& input, double* out);
void evaluate_dynamics(const Model& model, Data& data, double* out,
                       DragModel drag = DragModel::kExact);
bool evaluate_ellipsoids(const Model& model, Data& data, Medium medium, double* out);
bool evaluate_capability(const Model& model, Data& data, Medium medium, double* out);
// The joint torques a motion needs, tau = M(q) qdd + h(q, qd) (N m | N), per medium into `out`
// (2n doubles: water, then air), with the same inputs and terms as `evaluate` but none of its
// other outputs (for plan checks, docs/model.md "A planned trajectory"). qdd: n values
// (rad/s^2 | m/s^2).
void inverse_dynamics(const Model& model, Data& data, const SampleInput& input, const double* qdd,
                      double* out, DragModel drag = DragModel::kExact);

// A batch: row k of each input array at `row + k * stride` (stride 0: the same row for every
// sample; null pointer: the default above). Samples are split into `threads` contiguous
// ranges, each with its own workspace from `workspaces` (at least `threads` of them); results
// do not depend on the number of threads. Returns the number of samples that failed.
struct BatchInput {
  std::size_t samples = 0;
  const double* q = nullptr;          std::size_t q_stride = 0;
  const double* qd = nullptr;         std::size_t qd_stride = 0;
  const double* current = nullptr;    std::size_t current_stride = 0;
  const double* gravity = nullptr;    std::size_t gravity_stride = 0;
  const double* base_twist = nullptr; std::size_t base_twist_stride = 0;
  const double* base_accel = nullptr; std::size_t base_accel_stride = 0;
};
std::size_t evaluate_batch(const Model& model, std::vector<Data>& workspaces,
                           const BatchInput& input, double* out, int threads,
                           DragModel drag = DragModel::kExact);

// ------------------------------------------------------------------------- typed results
// Named, typed read-only views of one output buffer (Pinocchio-style results; no name look-ups):
//   const uwarm::Result result(model, out.data());
//   double w = result.medium(uwarm::Medium::kWater).scaled.measure;
//   Eigen::VectorXd axes = result.medium(uwarm::Medium::kAir).scaled.semi_axes;
// A scalar field is a `const double&`, a vector an Eigen::Map of a column vector, a matrix an
// Eigen::Map of a row-major matrix, all into the buffer: they see every later evaluation into
// it. One member per field of the tables (outputs.hpp), the same names.
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <int Rank>
struct FieldView;
template <>
struct FieldView<0> {
  using type = const double&;
  static type make(const double* p, int, int) { return *p; }
};
template <>
struct FieldView<1> {
  using type = Eigen::Map<const Eigen::VectorXd>;
  static type make(const double* p, int rows, int) { return type(p, rows); }
};
template <>
struct FieldView<2> {
  using type = Eigen::Map<const RowMatrix>;
  static type make(const double* p, int rows, int cols) { return type(p, rows, cols); }
};
constexpr int extent(int dim, int n, int m) {
  return dim == kJoints ? n : (dim == kTaskRows ? m : dim);
}

#define UWARM_VIEW_MEMBER(name, shape, ...) FieldView<(shape).rank>::type name;
#define UWARM_VIEW_INIT(name, shape, ...)                                              \
  , name(FieldView<(shape).rank>::make(out + o.name, extent((shape).dims[0], n, m), \
                                       extent((shape).dims[1], n, m)))
struct ViewBase {};

struct EllipsoidResult : ViewBase {
  EllipsoidResult(const EllipsoidOffsets& o, const double* out, int n, int m)
      : ViewBase() UWARM_ELLIPSOID_FIELDS(UWARM_VIEW_INIT) {}
  UWARM_ELLIPSOID_FIELDS(UWARM_VIEW_MEMBER)
};

struct CapabilityResult : ViewBase {
  CapabilityResult(const CapabilityOffsets& o, const double* out, int n, int m)
      : ViewBase() UWARM_CAPABILITY_FIELDS(UWARM_VIEW_INIT) {}
  UWARM_CAPABILITY_FIELDS(UWARM_VIEW_MEMBER)
};

#define UWARM_KIND_INIT(kind) , kind(o.kind, out, n, m)
#define UWARM_KIND_MEMBER(kind) EllipsoidResult kind;
struct MediumResult : ViewBase {
  MediumResult(const MediumOffsets& o, const double* out, int n, int m)
      : ViewBase() UWARM_MEDIUM_FIELDS(UWARM_VIEW_INIT) UWARM_ELLIPSOID_KINDS(UWARM_KIND_INIT),
        capability(o.capability, out, n, m) {}
  UWARM_MEDIUM_FIELDS(UWARM_VIEW_MEMBER)
  UWARM_ELLIPSOID_KINDS(UWARM_KIND_MEMBER)
  CapabilityResult capability;
  const EllipsoidResult& ellipsoid(EllipsoidKind kind) const;
};
#undef UWARM_KIND_INIT
#undef UWARM_KIND_MEMBER

class Result : ViewBase {
 public:
  // `out`: an output buffer of model.layout().size() doubles (an evaluation's, or one row of a
  // batch's); `model` only lends its offsets and sizes.
  Result(const Model& model, const double* out) : Result(model.offsets(), out, model.dof(),
                                                         model.task_dim()) {}
#define UWARM_MEDIUM_INIT(id, name) MediumResult(o.media[static_cast<int>(Medium::id)], out, n, m),
  Result(const Offsets& o, const double* out, int n, int m)
      : ViewBase() UWARM_STATE_FIELDS(UWARM_VIEW_INIT) UWARM_KINEMATIC_FIELDS(UWARM_VIEW_INIT),
        media_{UWARM_MEDIA(UWARM_MEDIUM_INIT)} {}
#undef UWARM_MEDIUM_INIT
  UWARM_STATE_FIELDS(UWARM_VIEW_MEMBER)
  UWARM_KINEMATIC_FIELDS(UWARM_VIEW_MEMBER)
  const MediumResult& medium(Medium medium) const { return media_[static_cast<int>(medium)]; }

 private:
  MediumResult media_[kMediaCount];
};
#undef UWARM_VIEW_MEMBER
#undef UWARM_VIEW_INIT

// I_k = integral over s in [0, 1] of s^k |a + s b| (a + s b), k = 0, 1 (the drag moments of a
// cylinder whose normal relative velocity is a + s b), exact to round-off.
std::pair<Vec3, Vec3> normal_flow_moments(const Vec3& a, const Vec3& b);

}  // namespace uwarm

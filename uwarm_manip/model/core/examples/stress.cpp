// Stress driver of the compiled core: random arms (placements, axes, inertias, added mass,
// cylinders; 1 to 16 joints, 1 to 3 task rows, fewer joints than rows included) at random
// states (singular poses, zero velocities, moving bases, currents, both drag models), each
// evaluated one sample at a time and as batches over 1 and 2 threads, which must agree bit for
// bit; invalid arm specs must throw std::invalid_argument. Built by `make sanitize` and
// test/test_core_cpp.py with -fsanitize=address,undefined, where any sanitizer report fails.
//
// Built with -DUWARM_COUNT_ALLOCATIONS it instead counts every heap allocation (global
// operator new and the malloc family, through glibc's __libc_* entry points) and checks that
// single-sample evaluations allocate nothing between the first and the thousandth.
//
// Usage: stress [arms (default 200)] [seed (default 1)]. Exit status 0 when every check holds.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "uwarm_manip/core.hpp"

#ifdef UWARM_COUNT_ALLOCATIONS
#include <atomic>
#include <new>

// ------------------------------------------------------------------ allocation counting
namespace {
std::atomic<long> g_allocations{0};
}  // namespace

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(pointer, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** pointer, std::size_t alignment, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  *pointer = __libc_memalign(alignment, size);
  return *pointer ? 0 : 12;   // ENOMEM
}
}  // extern "C"

// Every replaceable form of operator new (the delete forms stay libstdc++'s, which free()).
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = __libc_malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size ? size : 1);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept {
  return operator new(size, tag);
}
void* operator new(std::size_t size, std::align_val_t alignment) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = __libc_memalign(static_cast<std::size_t>(alignment), size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t alignment) {
  return operator new(size, alignment);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#endif

namespace {

using uwarm::Mat3;
using uwarm::Mat6;
using uwarm::Vec3;
using uwarm::Vec6;
using Rng = std::mt19937_64;

int g_failures = 0;
int g_wide_arms = 0;          // fewer joints than task rows
long g_singular_samples = 0;  // J not of full row rank (kinematic measure 0)
long g_samples = 0;

void fail(const std::string& what) {
  if (++g_failures <= 20) std::fprintf(stderr, "FAIL: %s\n", what.c_str());
}

double uniform(Rng& rng, double low, double high) {
  return std::uniform_real_distribution<double>(low, high)(rng);
}
int integer(Rng& rng, int low, int high) {   // inclusive
  return std::uniform_int_distribution<int>(low, high)(rng);
}
bool chance(Rng& rng, double p) { return uniform(rng, 0.0, 1.0) < p; }
Vec3 vector(Rng& rng, double scale) {
  return Vec3(uniform(rng, -scale, scale), uniform(rng, -scale, scale),
              uniform(rng, -scale, scale));
}

Mat3 rotation(Rng& rng) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond quaternion(normal(rng), normal(rng), normal(rng), normal(rng));
  return quaternion.normalized().toRotationMatrix();
}

Mat3 skew(const Vec3& v) {
  Mat3 s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

// A random arm. Some are built to be singular: all revolute about parallel z axes with
// placements in the x-y plane (the z row of J vanishes), a single joint with the tool on its
// axis (J = 0), or fewer joints than task rows.
uwarm::ArmSpec random_arm(Rng& rng) {
  uwarm::ArmSpec spec;
  const int kind = integer(rng, 0, 5);       // 0: planar, 1: J = 0, else general
  const int n = kind == 1 ? 1 : integer(rng, 1, uwarm::kMaxDof);
  const int m = kind == 0 ? 3 : integer(rng, 1, uwarm::kMaxTask);
  std::vector<int> rows = {0, 1, 2, 3, 4, 5};
  if (kind == 0) rows.resize(3);
  std::shuffle(rows.begin(), rows.end(), rng);
  spec.task_rows.assign(rows.begin(), rows.begin() + m);
  for (int i = 0; i < n; ++i) {
    uwarm::JointSpec joint;
    const bool general = kind >= 2;
    joint.revolute = !general || chance(rng, 0.7);
    joint.placement_rotation = general ? rotation(rng) : Mat3::Identity();
    joint.placement_translation = vector(rng, 0.5);
    if (!general) joint.placement_translation.z() = 0.0;
    joint.axis = general ? Vec3(vector(rng, 1.0) + Vec3(0.0, 0.0, 0.1)) : Vec3::UnitZ();
    if (general && chance(rng, 0.2)) joint.axis = Vec3::UnitX() * uniform(rng, 0.5, 3.0);
    const double mass = uniform(rng, 0.05, 20.0);
    const Vec3 com = vector(rng, 0.4);
    const Mat3 basis = rotation(rng);
    const Vec3 principal(uniform(rng, 1e-4, 0.5), uniform(rng, 1e-4, 0.5),
                         uniform(rng, 1e-4, 0.5));
    const Mat3 inertia_com = basis * principal.asDiagonal() * basis.transpose();
    const Mat3 c = skew(com);
    joint.rigid_inertia << mass * Mat3::Identity(), -mass * c, mass * c,
        inertia_com - mass * c * c;
    if (chance(rng, 0.7)) {
      Mat6 factor;
      for (int r = 0; r < 6; ++r) {
        for (int k = 0; k < 6; ++k) factor(r, k) = uniform(rng, -1.0, 1.0) * (r < 3 ? 1.0 : 0.3);
      }
      joint.added_inertia = uniform(rng, 0.0, 2.0) * factor * factor.transpose();
    }
    joint.mass = mass;
    joint.mass_com = mass * com;
    joint.volume = chance(rng, 0.8) ? uniform(rng, 0.0, 2.0 * mass / 1000.0) : 0.0;
    joint.volume_cob = joint.volume * vector(rng, 0.4);
    joint.effort_limit = uniform(rng, 0.5, 500.0);
    if (chance(rng, 0.5)) {
      joint.armature = uniform(rng, 0.0, 0.5);
      joint.damping = uniform(rng, 0.0, 5.0);
      joint.friction = uniform(rng, 0.0, 5.0);
    }
    spec.joints.push_back(joint);
    const int cylinders = integer(rng, 0, 3);
    for (int k = 0; k < cylinders; ++k) {
      uwarm::CylinderSpec cylinder;
      cylinder.link = i;
      cylinder.start = vector(rng, 0.5);
      cylinder.end = cylinder.start + vector(rng, 0.5) + Vec3(1e-3, 0.0, 0.0);
      cylinder.radius = uniform(rng, 0.005, 0.2);
      cylinder.cd = chance(rng, 0.1) ? 0.0 : uniform(rng, 0.3, 2.0);
      spec.cylinders.push_back(cylinder);
    }
  }
  // J = 0: one revolute joint with the tool on its axis.
  spec.tool = kind == 1 ? Vec3(0.0, 0.0, uniform(rng, -0.5, 0.5)) : vector(rng, 0.3);
  if (kind == 1) spec.joints[0].revolute = true;
  if (kind == 1) spec.joints[0].axis = Vec3::UnitZ();
  const double densities[3] = {0.0, 1000.0, 1025.0};
  spec.fluid_density = densities[integer(rng, 0, 2)];
  spec.gravity = vector(rng, 10.0);
  spec.current = chance(rng, 0.5) ? Vec3::Zero() : vector(rng, 1.0);
  return spec;
}

// States of one arm, `count` rows of each input. Singular and still cases are mixed in: q = 0
// (a stretched planar arm), qd = 0, zero current, a still base.
struct States {
  int n = 0;
  std::size_t count = 0;
  std::vector<double> q, qd, current, gravity, base_twist, base_accel;
  void fill(Rng& rng, int joints, std::size_t samples) {
    n = joints;
    count = samples;
    q.assign(samples * n, 0.0);
    qd.assign(samples * n, 0.0);
    current.assign(samples * 3, 0.0);
    gravity.assign(samples * 3, 0.0);
    base_twist.assign(samples * 6, 0.0);
    base_accel.assign(samples * 6, 0.0);
    for (std::size_t k = 0; k < samples; ++k) {
      const int pattern = static_cast<int>(k % 5);
      for (int i = 0; i < n; ++i) {
        q[k * n + i] = pattern == 0 ? 0.0 : uniform(rng, -M_PI, M_PI);
        qd[k * n + i] = pattern == 1 ? 0.0 : uniform(rng, -3.0, 3.0);
      }
      for (int r = 0; r < 3; ++r) {
        current[k * 3 + r] = pattern == 2 ? 0.0 : uniform(rng, -1.0, 1.0);
        gravity[k * 3 + r] = uniform(rng, -10.0, 10.0);
      }
      for (int r = 0; r < 6; ++r) {
        base_twist[k * 6 + r] = pattern >= 3 ? uniform(rng, -1.0, 1.0) : 0.0;
        base_accel[k * 6 + r] = pattern == 4 ? uniform(rng, -2.0, 2.0) : 0.0;
      }
    }
  }
  uwarm::SampleInput sample(std::size_t k) const {
    uwarm::SampleInput in;
    in.q = &q[k * n];
    in.qd = &qd[k * n];
    in.current = &current[k * 3];
    in.gravity = &gravity[k * 3];
    in.base_twist = &base_twist[k * 6];
    in.base_accel = &base_accel[k * 6];
    return in;
  }
  uwarm::BatchInput batch() const {
    uwarm::BatchInput in;
    in.samples = count;
    in.q = q.data();
    in.q_stride = n;
    in.qd = qd.data();
    in.qd_stride = n;
    in.current = current.data();
    in.current_stride = 3;
    in.gravity = gravity.data();
    in.gravity_stride = 3;
    in.base_twist = base_twist.data();
    in.base_twist_stride = 6;
    in.base_accel = base_accel.data();
    in.base_accel_stride = 6;
    return in;
  }
};

// Every output finite, except the optional ones (the braking figures: NaN when the tool is
// still); the guaranteed figures only for the rows the task lacks (linear rows 0-2, angular
// rows 3-5).
void check_finite(const uwarm::Model& model, const double* out, const std::string& where) {
  bool linear = false, angular = false;
  for (int row : model.spec().task_rows) (row < 3 ? linear : angular) = true;
  const auto ends = [](const std::string& name, const std::string& tail) {
    return name.size() >= tail.size() && name.compare(name.size() - tail.size(), tail.size(),
                                                      tail) == 0;
  };
  for (const auto& field : model.layout().fields()) {
    std::size_t count = 1;
    for (int extent : field.shape) count *= static_cast<std::size_t>(extent);
    // An optional field may be NaN, but a guaranteed figure only without its rows.
    const bool guaranteed = ends(field.name, "/guaranteed_acceleration") ||
                            ends(field.name, "/guaranteed_angular_acceleration");
    const bool lacks_rows = (!linear && ends(field.name, "/guaranteed_acceleration")) ||
                            (!angular && ends(field.name, "/guaranteed_angular_acceleration"));
    const bool optional =
        field.info->kind == uwarm::Kind::kOptional && (!guaranteed || lacks_rows);
    for (std::size_t k = 0; k < count; ++k) {
      const double value = out[field.offset + k];
      if (!std::isfinite(value) && !(optional && std::isnan(value))) {
        fail(where + ": " + field.name + " is not finite");
        return;
      }
    }
  }
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// The typed result's views sit where the layout puts each field by name, with its shape.
#define UWARM_CHECK_VIEW(name, shape, ...) check_view(layout, prefix + #name, view.name, out, where);
template <typename View>
void check_view(const uwarm::Layout& layout, const std::string& name, const View& view,
                const double* out, const std::string& where) {
  const auto& field = layout.field(name);
  std::size_t count = 1;
  for (int extent : field.shape) count *= static_cast<std::size_t>(extent);
  if constexpr (std::is_same_v<View, double>) {
    if (&view != out + field.offset || count != 1) fail(where + ": typed view of " + name);
  } else {
    if (view.data() != out + field.offset || static_cast<std::size_t>(view.size()) != count ||
        (field.shape.size() == 2 && view.rows() != field.shape[0])) {
      fail(where + ": typed view of " + name);
    }
  }
}

void check_typed_result(const uwarm::Model& model, const double* out, const std::string& where) {
  const uwarm::Layout& layout = model.layout();
  const uwarm::Result result(model, out);
  {
    const uwarm::Result& view = result;
    const std::string prefix;
    UWARM_STATE_FIELDS(UWARM_CHECK_VIEW)
    UWARM_KINEMATIC_FIELDS(UWARM_CHECK_VIEW)
  }
  for (int md = 0; md < uwarm::kMediaCount; ++md) {
    const uwarm::Medium medium = static_cast<uwarm::Medium>(md);
    const std::string prefix = std::string(uwarm::medium_name(medium)) + "/";
    {
      const uwarm::MediumResult& view = result.medium(medium);
      UWARM_MEDIUM_FIELDS(UWARM_CHECK_VIEW)
    }
    for (int k = 0; k < uwarm::kEllipsoidKinds; ++k) {
      const uwarm::EllipsoidKind kind = static_cast<uwarm::EllipsoidKind>(k);
      const uwarm::EllipsoidResult& view = result.medium(medium).ellipsoid(kind);
      const std::string prefix = std::string(uwarm::medium_name(medium)) + "/" +
                                 uwarm::ellipsoid_name(kind) + "/";
      UWARM_ELLIPSOID_FIELDS(UWARM_CHECK_VIEW)
    }
    {
      const uwarm::CapabilityResult& view = result.medium(medium).capability;
      const std::string prefix = std::string(uwarm::medium_name(medium)) + "/capability/";
      UWARM_CAPABILITY_FIELDS(UWARM_CHECK_VIEW)
    }
  }
}
#undef UWARM_CHECK_VIEW

// The stages evaluate composes: run in its order on one workspace they give its bits; the water
// medium alone (kinematics, dynamics, water ellipsoids) gives its bits for what it writes and
// leaves the rest untouched; the capability stage runs its medium's ellipsoids when they were
// not the last stage.
void check_stages(const uwarm::Model& model, uwarm::Data& data, const uwarm::SampleInput& in,
                  const double* expected, uwarm::DragModel drag, const std::string& where) {
  const std::size_t width = model.layout().size();
  const uwarm::Medium water = uwarm::Medium::kWater, air = uwarm::Medium::kAir;
  std::vector<double> staged(width, NAN);
  uwarm::evaluate_kinematics(model, data, in, staged.data());
  uwarm::evaluate_dynamics(model, data, staged.data(), drag);
  bool ok = uwarm::evaluate_ellipsoids(model, data, water, staged.data()) &&
            uwarm::evaluate_capability(model, data, water, staged.data()) &&
            uwarm::evaluate_ellipsoids(model, data, air, staged.data()) &&
            uwarm::evaluate_capability(model, data, air, staged.data());
  if (!ok || std::memcmp(staged.data(), expected, width * sizeof(double)) != 0) {
    fail(where + ": the stages in order differ from evaluate");
  }
  std::vector<double> part(width, NAN);
  uwarm::evaluate_kinematics(model, data, in, part.data());
  uwarm::evaluate_dynamics(model, data, part.data(), drag);
  ok = uwarm::evaluate_ellipsoids(model, data, water, part.data());
  for (const auto& field : model.layout().fields()) {
    const uwarm::FieldInfo& info = *field.info;
    // The water ellipsoids write their fields (the capability's centre is the shifted one's).
    const bool written = info.part == uwarm::Part::kState ||
                         info.part == uwarm::Part::kKinematics ||
                         info.part == uwarm::Part::kMedium ||
                         (info.medium == 0 && (info.part == uwarm::Part::kEllipsoid ||
                                               (info.part == uwarm::Part::kCapability &&
                                                info.alias)));
    std::size_t count = 1;
    for (int extent : field.shape) count *= static_cast<std::size_t>(extent);
    for (std::size_t k = 0; k < count; ++k) {
      const double value = part[field.offset + k];
      const bool same = std::memcmp(&value, expected + field.offset + k, sizeof(double)) == 0;
      if (!ok || (written ? !same : !std::isnan(value))) {
        fail(where + ": the water stages alone, field " + field.name);
        return;
      }
    }
  }
  ok = uwarm::evaluate_capability(model, data, air, part.data());    // runs air's ellipsoids
  const auto& capability = model.offsets().medium(air).capability;
  if (!ok || std::memcmp(&part[capability.volume], expected + capability.volume,
                         sizeof(double)) != 0) {
    fail(where + ": the capability stage without its ellipsoids");
  }
}

void stress_arm(Rng& rng, int index, std::size_t samples) {
  const uwarm::ArmSpec spec = random_arm(rng);
  const uwarm::Model model(spec);
  const std::size_t width = model.layout().size();
  if (model.dof() < model.task_dim()) ++g_wide_arms;
  States states;
  states.fill(rng, model.dof(), samples);
  const std::string name = "arm " + std::to_string(index) + " (n " +
                           std::to_string(model.dof()) + ", m " +
                           std::to_string(model.task_dim()) + ")";
  for (const uwarm::DragModel drag : {uwarm::DragModel::kExact, uwarm::DragModel::kPaper}) {
    // One sample at a time, last first, through one workspace; then defaults (null inputs).
    uwarm::Data data(model);
    std::vector<double> single(samples * width);
    for (std::size_t k = samples; k-- > 0;) {
      if (!uwarm::evaluate(model, data, states.sample(k), &single[k * width], drag)) {
        fail(name + ": evaluate refused sample " + std::to_string(k));
      }
      check_finite(model, &single[k * width], name);
      if (k % 8 == 0) {
        uwarm::Data fresh(model);
        check_stages(model, fresh, states.sample(k), &single[k * width], drag, name);
        check_typed_result(model, &single[k * width], name);
      }
      ++g_samples;
      if (single[k * width + model.offsets().kinematic_measure] == 0.0) ++g_singular_samples;
    }
    uwarm::SampleInput defaults;
    defaults.q = states.q.data();
    defaults.qd = states.qd.data();
    // check_sample: the states evaluated are within the bounds; a speed beyond them is named
    if (!uwarm::check_sample(model, states.sample(0)).empty()) fail(name + ": check_sample");
    std::vector<double> fast(states.qd.begin(), states.qd.begin() + model.dof());
    fast[0] = 2e3;
    uwarm::SampleInput beyond = defaults;
    beyond.qd = fast.data();
    if (uwarm::check_sample(model, beyond).rfind("qd holds 2000, beyond", 0) != 0) {
      fail(name + ": check_sample of qd[0] = 2000: " + uwarm::check_sample(model, beyond));
    }
    std::vector<double> one(width);
    if (!uwarm::evaluate(model, data, defaults, one.data(), drag)) fail(name + ": defaults");
    check_finite(model, one.data(), name + " with defaults");
    // Batches over 1 and 2 threads, fresh workspaces.
    for (const int threads : {1, 2}) {
      std::vector<uwarm::Data> workspaces(threads, uwarm::Data(model));
      std::vector<double> batch(samples * width);
      const std::size_t failed = uwarm::evaluate_batch(model, workspaces, states.batch(),
                                                       batch.data(), threads, drag);
      if (failed) fail(name + ": batch refused samples");
      if (!same_bits(batch, single)) {
        fail(name + ": batch over " + std::to_string(threads) + " threads != single samples");
      }
    }
    // A broadcast batch: one row of every input but q (stride 0), null current.
    uwarm::BatchInput broadcast = states.batch();
    broadcast.qd_stride = broadcast.gravity_stride = broadcast.base_twist_stride = 0;
    broadcast.base_accel_stride = 0;
    broadcast.current = nullptr;
    std::vector<uwarm::Data> workspaces(2, uwarm::Data(model));
    std::vector<double> batch(samples * width);
    if (uwarm::evaluate_batch(model, workspaces, broadcast, batch.data(), 2, drag)) {
      fail(name + ": broadcast batch refused samples");
    }
    for (std::size_t k = 0; k < samples; ++k) check_finite(model, &batch[k * width], name);
  }
}

// Specs the Model must refuse with std::invalid_argument (and nothing worse).
void invalid_specs(Rng& rng) {
  const uwarm::ArmSpec good = random_arm(rng);
  std::vector<uwarm::ArmSpec> bad;
  auto variant = [&](auto change) {
    uwarm::ArmSpec spec = good;
    change(spec);
    bad.push_back(spec);
  };
  variant([](uwarm::ArmSpec& s) { s.joints.clear(); });
  variant([](uwarm::ArmSpec& s) { s.joints.resize(uwarm::kMaxDof + 1, s.joints[0]); });
  variant([](uwarm::ArmSpec& s) { s.task_rows = {}; });
  variant([](uwarm::ArmSpec& s) { s.task_rows = {0, 1, 2, 3, 4, 5, 0}; });
  variant([](uwarm::ArmSpec& s) { s.task_rows = {0, 1, 2, 0}; });
  variant([](uwarm::ArmSpec& s) { s.task_rows = {6}; });
  variant([](uwarm::ArmSpec& s) { s.task_rows = {1, 1}; });
  variant([](uwarm::ArmSpec& s) { s.fluid_density = -1.0; });
  variant([](uwarm::ArmSpec& s) { s.tool.x() = NAN; });
  variant([](uwarm::ArmSpec& s) { s.joints[0].axis.setZero(); });
  variant([](uwarm::ArmSpec& s) { s.joints[0].placement_rotation(0, 0) = 2.0; });
  variant([](uwarm::ArmSpec& s) { s.joints[0].rigid_inertia(3, 3) = INFINITY; });
  variant([](uwarm::ArmSpec& s) { s.joints[0].rigid_inertia(0, 0) += 1.0; });
  variant([](uwarm::ArmSpec& s) { s.joints[0].added_inertia(0, 1) = 1.0; });
  variant([](uwarm::ArmSpec& s) { s.joints[0].effort_limit = 0.0; });
  variant([](uwarm::ArmSpec& s) { s.joints[0].damping = -1.0; });
  variant([](uwarm::ArmSpec& s) {
    uwarm::CylinderSpec c;
    c.link = static_cast<int>(s.joints.size());
    c.radius = 0.1;
    s.cylinders.push_back(c);
  });
  variant([](uwarm::ArmSpec& s) {
    uwarm::CylinderSpec c;
    c.end = c.start;
    c.radius = 0.1;
    s.cylinders.push_back(c);
  });
  for (std::size_t k = 0; k < bad.size(); ++k) {
    try {
      const uwarm::Model model(bad[k]);
      fail("invalid spec " + std::to_string(k) + " was accepted");
    } catch (const std::invalid_argument&) {
    }
  }
}

// The drag moments at random, parallel, zero and reversing flows: finite.
void drag_moments(Rng& rng) {
  for (int k = 0; k < 2000; ++k) {
    const Vec3 a = chance(rng, 0.1) ? Vec3::Zero() : vector(rng, 2.0);
    Vec3 b = vector(rng, 2.0);
    if (k % 4 == 1) b = -uniform(rng, 0.5, 2.0) * a;     // flow reverses inside the cylinder
    if (k % 4 == 2) b.setZero();
    const auto moments = uwarm::normal_flow_moments(a, b);
    if (!moments.first.allFinite() || !moments.second.allFinite()) fail("drag moments");
  }
}

#ifdef UWARM_COUNT_ALLOCATIONS
// Allocations of the 999 single-sample evaluations after the first, for a few arms.
int count_allocations(Rng& rng) {
  {   // the hooks must see an allocation, or zero below would prove nothing
    const long before = g_allocations.load();
    std::vector<double> v(100, 1.0);
    Eigen::VectorXd x = Eigen::VectorXd::Ones(100);
    void* raw = std::malloc(64);
    const long seen = g_allocations.load() - before;
    std::free(raw);
    if (seen < 3 || v[0] + x[0] != 2.0) {
      fail("the allocation hooks did not count (" + std::to_string(seen) + " of 3)");
      return 1;
    }
  }
  for (int index = 0; index < 6; ++index) {
    const uwarm::Model model(random_arm(rng));
    uwarm::Data data(model);
    std::vector<double> out(model.layout().size());
    States states;
    states.fill(rng, model.dof(), 1000);
    const uwarm::DragModel drag = index % 2 ? uwarm::DragModel::kPaper
                                            : uwarm::DragModel::kExact;
    uwarm::evaluate(model, data, states.sample(0), out.data(), drag);
    const long before = g_allocations.load();
    for (std::size_t k = 1; k < 1000; ++k) {
      uwarm::evaluate(model, data, states.sample(k), out.data(), drag);
    }
    const long allocations = g_allocations.load() - before;
    std::printf("arm %d (n %d, m %d): %ld allocations in evaluations 2 to 1000\n", index,
                model.dof(), model.task_dim(), allocations);
    if (allocations != 0) fail("single-sample evaluation allocated");
  }
  return g_failures ? 1 : 0;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  const int arms = argc > 1 ? std::atoi(argv[1]) : 200;
  Rng rng(argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1);
#ifdef UWARM_COUNT_ALLOCATIONS
  (void)arms;
  return count_allocations(rng);
#else
  for (int index = 0; index < arms; ++index) {
    try {
      stress_arm(rng, index, 7);
    } catch (const std::exception& exc) {
      fail("arm " + std::to_string(index) + ": " + exc.what());
    }
  }
  invalid_specs(rng);
  drag_moments(rng);
  std::printf("%d arms (%d with fewer joints than task rows), %ld samples (%ld with a singular "
              "J), %d failures\n", arms, g_wide_arms, g_samples, g_singular_samples, g_failures);
  return g_failures ? 1 : 0;
#endif
}

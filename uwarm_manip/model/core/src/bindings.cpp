// Python binding of the core (module uwarm_manip.model._core): the compiled model built from
// numpy arrays, and evaluation of one sample or a batch into one contiguous float64 buffer
// whose fields are described by `Model.layout`. Input errors raise ValueError with the
// library's documented messages; nothing else leaves the extension.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "uwarm_manip/core.hpp"

namespace py = pybind11;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string shape_text(const Array& a) {
  std::ostringstream text;
  text << "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) {
    text << a.shape(d) << (a.ndim() == 1 || d + 1 < a.ndim() ? "," : "");
    if (d + 1 < a.ndim()) text << " ";
  }
  text << ")";
  return text.str();
}

// A (width,) or (N, width) input: whether it is a batch, its row count (N, or 1 for a
// one-dimensional input; N may be 0) and data.
struct Input {
  const char* name;
  std::optional<Array> array;
  py::ssize_t width;
  double bound;               // largest |value| evaluated (uwarm::InputBounds)
  const char* unit;
  bool batch = false;         // given as (N, width)
  py::ssize_t rows = 1;
  bool given() const { return array.has_value(); }
  const double* data() const { return array ? array->data() : nullptr; }
  std::size_t count() const { return static_cast<std::size_t>(rows); }
};

void check_shape(Input& in) {
  if (!in.array) return;
  const Array& a = *in.array;
  const bool ok = (a.ndim() == 1 && a.shape(0) == in.width) ||
                  (a.ndim() == 2 && a.shape(1) == in.width);
  if (!ok) {
    throw py::value_error(std::string(in.name) + " must have shape (" +
                          std::to_string(in.width) + ",) or (N, " + std::to_string(in.width) +
                          "), got " + shape_text(a));
  }
  in.batch = a.ndim() == 2;
  in.rows = in.batch ? a.shape(0) : 1;
  const std::string problem = uwarm::check_values(in.name, a.data(),
                                                  static_cast<std::size_t>(a.size()), in.bound,
                                                  in.unit);
  if (!problem.empty()) throw py::value_error(problem);
}

// The largest |qdd| component inverse_dynamics takes (rad/s^2 | m/s^2): far beyond any arm.
constexpr double kAccelerationBound = 1e8;

class PyModel {
 public:
  explicit PyModel(const uwarm::ArmSpec& spec) : model_(spec), single_(model_) {}

  const uwarm::Model& model() const { return model_; }

  py::list layout() const {
    py::list fields;
    for (const auto& field : model_.layout().fields()) {
      fields.append(py::make_tuple(field.name, field.offset, py::tuple(py::cast(field.shape))));
    }
    return fields;
  }

  py::array evaluate(const std::optional<Array>& q, const std::optional<Array>& qd,
                     const std::optional<Array>& current, const std::optional<Array>& gravity,
                     const std::optional<Array>& base_twist,
                     const std::optional<Array>& base_accel, int drag, int threads) {
    const py::ssize_t n = model_.dof();
    const uwarm::InputBounds bounds;
    Input inputs[6] = {{"q", q, n, bounds.position, "rad | m"},
                       {"qd", qd, n, bounds.velocity, "rad/s | m/s"},
                       {"current", current, 3, bounds.current, "m/s"},
                       {"gravity", gravity, 3, bounds.gravity, "m/s^2"},
                       {"base_twist", base_twist, 6, bounds.base_twist, "m/s | rad/s"},
                       {"base_accel", base_accel, 6, bounds.base_accel, "m/s^2 | rad/s^2"}};
    if (!q || !qd) throw py::value_error("q and qd are required");
    std::size_t samples = 1;              // the first row count other than 1 (0: empty batch)
    for (Input& in : inputs) {
      check_shape(in);
      if (in.given() && in.count() != 1 && samples == 1) samples = in.count();
    }
    for (Input& in : inputs) {
      if (in.given() && in.count() != 1 && in.count() != samples) {
        throw py::value_error(std::string(in.name) + " has " + std::to_string(in.count()) +
                              " samples, expected 1 or " + std::to_string(samples));
      }
    }
    const bool single = !inputs[0].batch;
    if (single && samples != 1) {
      throw py::value_error("q is one sample but another input has " + std::to_string(samples) +
                            " samples: give q as (N, n)");
    }
    const uwarm::DragModel model_drag = drag == 1 ? uwarm::DragModel::kPaper
                                                  : uwarm::DragModel::kExact;
    const std::size_t width = model_.layout().size();
    if (single) {
      py::array_t<double> out(static_cast<py::ssize_t>(width));
      uwarm::SampleInput sample;
      sample.q = inputs[0].data();
      sample.qd = inputs[1].data();
      sample.current = inputs[2].data();
      sample.gravity = inputs[3].data();
      sample.base_twist = inputs[4].data();
      sample.base_accel = inputs[5].data();
      if (!uwarm::evaluate(model_, single_, sample, out.mutable_data(), model_drag)) {
        throw py::value_error("the mass matrix is not positive definite");
      }
      return out;
    }
    py::array_t<double> out({static_cast<py::ssize_t>(samples), static_cast<py::ssize_t>(width)});
    uwarm::BatchInput batch;
    batch.samples = samples;
    auto bind = [&](const Input& in, const double*& data, std::size_t& stride) {
      data = in.data();
      stride = in.count() == 1 ? 0 : static_cast<std::size_t>(in.width);
    };
    bind(inputs[0], batch.q, batch.q_stride);
    bind(inputs[1], batch.qd, batch.qd_stride);
    bind(inputs[2], batch.current, batch.current_stride);
    bind(inputs[3], batch.gravity, batch.gravity_stride);
    bind(inputs[4], batch.base_twist, batch.base_twist_stride);
    bind(inputs[5], batch.base_accel, batch.base_accel_stride);
    double* target = out.mutable_data();
    std::size_t failed = 0;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(pool_mutex_);
      const int parts = std::max(1, threads);
      while (static_cast<int>(pool_.size()) < parts) pool_.emplace_back(model_);
      failed = uwarm::evaluate_batch(model_, pool_, batch, target, parts, model_drag);
    }
    if (failed) throw py::value_error("the mass matrix is not positive definite");
    return out;
  }

  // tau = M qdd + h per medium of a batch ((N, n) q, qd, qdd; the rest (3,)/(6,) or (N, .))
  // -> (N, 2, n): [:, 0] water, [:, 1] air. One thread, the GIL released.
  py::array inverse_dynamics(const Array& q, const Array& qd, const Array& qdd,
                             const std::optional<Array>& current,
                             const std::optional<Array>& gravity,
                             const std::optional<Array>& base_twist,
                             const std::optional<Array>& base_accel, int drag) {
    const py::ssize_t n = model_.dof();
    const uwarm::InputBounds bounds;
    Input inputs[7] = {{"q", q, n, bounds.position, "rad | m"},
                       {"qd", qd, n, bounds.velocity, "rad/s | m/s"},
                       {"qdd", qdd, n, kAccelerationBound, "rad/s^2 | m/s^2"},
                       {"current", current, 3, bounds.current, "m/s"},
                       {"gravity", gravity, 3, bounds.gravity, "m/s^2"},
                       {"base_twist", base_twist, 6, bounds.base_twist, "m/s | rad/s"},
                       {"base_accel", base_accel, 6, bounds.base_accel, "m/s^2 | rad/s^2"}};
    for (Input& in : inputs) check_shape(in);
    const std::size_t samples = inputs[0].count();
    for (Input& in : inputs) {
      const bool joint_input = &in - inputs < 3;
      if (in.given() && (joint_input ? !in.batch || in.count() != samples
                                     : in.count() != 1 && in.count() != samples)) {
        throw py::value_error(std::string(in.name) + " must have " + std::to_string(samples) +
                              " rows like q" + (joint_input ? " (N, n)" : " (or one)"));
      }
    }
    const uwarm::DragModel model_drag = drag == 1 ? uwarm::DragModel::kPaper
                                                  : uwarm::DragModel::kExact;
    py::array_t<double> out({static_cast<py::ssize_t>(samples), py::ssize_t{2}, n});
    double* target = out.mutable_data();
    auto row = [](const Input& in, std::size_t k) {
      return in.given() ? in.data() + (in.count() == 1 ? 0 : k * in.width) : nullptr;
    };
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(pool_mutex_);
      if (pool_.empty()) pool_.emplace_back(model_);
      for (std::size_t k = 0; k < samples; ++k) {
        uwarm::SampleInput sample;
        sample.q = row(inputs[0], k);
        sample.qd = row(inputs[1], k);
        sample.current = row(inputs[3], k);
        sample.gravity = row(inputs[4], k);
        sample.base_twist = row(inputs[5], k);
        sample.base_accel = row(inputs[6], k);
        uwarm::inverse_dynamics(model_, pool_[0], sample, row(inputs[2], k), target + k * 2 * n,
                                model_drag);
      }
    }
    return out;
  }

 private:
  uwarm::Model model_;
  uwarm::Data single_;                 // single samples run with the GIL held
  std::vector<uwarm::Data> pool_;      // batch workspaces, one per thread, kept
  std::mutex pool_mutex_;
};

template <int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols> block(const Array& a, py::ssize_t index) {
  Eigen::Matrix<double, Rows, Cols> out;
  const double* p = a.data() + index * Rows * Cols;
  for (int r = 0; r < Rows; ++r) {
    for (int c = 0; c < Cols; ++c) out(r, c) = p[r * Cols + c];
  }
  return out;
}

void need(const Array& a, std::vector<py::ssize_t> shape, const char* name) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t d = 0; ok && d < shape.size(); ++d) ok = a.shape(d) == shape[d];
  if (!ok) throw py::value_error(std::string("compiled model: bad shape of ") + name);
}

std::unique_ptr<PyModel> build(const py::array_t<bool>& revolute, const Array& rotation,
                               const Array& translation, const Array& axis, const Array& rigid,
                               const Array& added, const Array& mass, const Array& mass_com,
                               const Array& volume, const Array& volume_cob, const Array& effort,
                               const Array& armature, const Array& damping,
                               const Array& friction, const py::array_t<int>& cylinder_link,
                               const Array& cylinder_start, const Array& cylinder_end,
                               const Array& cylinder_radius, const Array& cylinder_cd,
                               const Array& tool, const std::vector<int>& task_rows,
                               double fluid_density, const Array& gravity,
                               const Array& current) {
  const py::ssize_t n = revolute.size(), c = cylinder_link.size();
  need(rotation, {n, 3, 3}, "placement rotation");
  need(translation, {n, 3}, "placement translation");
  need(axis, {n, 3}, "axis");
  need(rigid, {n, 6, 6}, "rigid inertia");
  need(added, {n, 6, 6}, "added inertia");
  for (const Array* a : {&mass, &volume, &effort, &armature, &damping, &friction}) {
    need(*a, {n}, "joint scalars");
  }
  need(mass_com, {n, 3}, "mass x com");
  need(volume_cob, {n, 3}, "volume x cob");
  need(cylinder_start, {c, 3}, "cylinder start");
  need(cylinder_end, {c, 3}, "cylinder end");
  need(cylinder_radius, {c}, "cylinder radius");
  need(cylinder_cd, {c}, "cylinder cd");
  for (const Array* a : {&tool, &gravity, &current}) need(*a, {3}, "tool, gravity or current");
  uwarm::ArmSpec spec;
  for (py::ssize_t i = 0; i < n; ++i) {
    uwarm::JointSpec joint;
    joint.revolute = revolute.data()[i];
    joint.placement_rotation = block<3, 3>(rotation, i);
    joint.placement_translation = block<3, 1>(translation, i);
    joint.axis = block<3, 1>(axis, i);
    joint.rigid_inertia = block<6, 6>(rigid, i);
    joint.added_inertia = block<6, 6>(added, i);
    joint.mass = mass.data()[i];
    joint.mass_com = block<3, 1>(mass_com, i);
    joint.volume = volume.data()[i];
    joint.volume_cob = block<3, 1>(volume_cob, i);
    joint.effort_limit = effort.data()[i];
    joint.armature = armature.data()[i];
    joint.damping = damping.data()[i];
    joint.friction = friction.data()[i];
    spec.joints.push_back(joint);
  }
  for (py::ssize_t k = 0; k < c; ++k) {
    uwarm::CylinderSpec cylinder;
    cylinder.link = cylinder_link.data()[k];
    cylinder.start = block<3, 1>(cylinder_start, k);
    cylinder.end = block<3, 1>(cylinder_end, k);
    cylinder.radius = cylinder_radius.data()[k];
    cylinder.cd = cylinder_cd.data()[k];
    spec.cylinders.push_back(cylinder);
  }
  spec.tool = block<3, 1>(tool, 0);
  spec.task_rows = task_rows;
  spec.fluid_density = fluid_density;
  spec.gravity = block<3, 1>(gravity, 0);
  spec.current = block<3, 1>(current, 0);
  try {
    return std::make_unique<PyModel>(spec);
  } catch (const std::invalid_argument& exc) {
    throw py::value_error(std::string("compiled model: ") + exc.what());
  }
}

py::array_t<double> moments(const Array& a, const Array& b) {
  bool same = a.ndim() == b.ndim() && a.ndim() >= 1 && a.shape(a.ndim() - 1) == 3;
  for (py::ssize_t d = 0; same && d < a.ndim(); ++d) same = a.shape(d) == b.shape(d);
  if (!same) throw py::value_error("a and b must have the same shape (..., 3)");
  std::vector<py::ssize_t> shape(a.shape(), a.shape() + a.ndim() - 1);
  shape.push_back(2);
  shape.push_back(3);
  py::array_t<double> out(shape);
  double* target = out.mutable_data();
  for (py::ssize_t k = 0; k < a.size() / 3; ++k) {
    const auto pair = uwarm::normal_flow_moments(Eigen::Map<const uwarm::Vec3>(a.data() + 3 * k),
                                                 Eigen::Map<const uwarm::Vec3>(b.data() + 3 * k));
    Eigen::Map<uwarm::Vec3>(target + 6 * k) = pair.first;
    Eigen::Map<uwarm::Vec3>(target + 6 * k + 3) = pair.second;
  }
  return out;
}

const char* const kKindText[] = {"number", "flag", "optional"};
const char* const kPartText[] = {"state", "kinematics", "medium", "ellipsoid", "capability"};

py::object extent_name(int dim) {
  if (dim == uwarm::kJoints) return py::str("n");
  if (dim == uwarm::kTaskRows) return py::str("m");
  return py::int_(dim);
}

py::object optional_text(const std::string& text) {
  return text.empty() ? py::object(py::none()) : py::object(py::str(text));
}

// The tables of outputs.hpp as plain Python data (uwarm_manip.model.outputs reads them).
py::dict schema() {
  py::list media, kinds, fields, reports;
  for (int k = 0; k < uwarm::kMediaCount; ++k) {
    media.append(uwarm::medium_name(static_cast<uwarm::Medium>(k)));
  }
  for (int k = 0; k < uwarm::kEllipsoidKinds; ++k) {
    kinds.append(uwarm::ellipsoid_name(static_cast<uwarm::EllipsoidKind>(k)));
  }
  for (const uwarm::FieldInfo& f : uwarm::field_table()) {
    py::list shape;
    for (int d = 0; d < f.shape.rank; ++d) shape.append(extent_name(f.shape.dims[d]));
    fields.append(py::dict(
        py::arg("name") = f.name, py::arg("part") = kPartText[static_cast<int>(f.part)],
        py::arg("medium") = f.medium < 0 ? py::object(py::none()) : media[f.medium],
        py::arg("ellipsoid") = f.ellipsoid < 0 ? py::object(py::none()) : kinds[f.ellipsoid],
        py::arg("shape") = py::tuple(shape), py::arg("kind") = kKindText[static_cast<int>(f.kind)],
        py::arg("unit") = f.unit, py::arg("alias") = f.alias,
        py::arg("description") = f.description));
  }
  for (const uwarm::ReportInfo& r : uwarm::report_table()) {
    reports.append(py::dict(
        py::arg("key") = r.key, py::arg("field") = r.field,
        py::arg("element") = r.element == uwarm::kWhole ? py::object(py::none())
                                                        : py::object(py::int_(r.element)),
        py::arg("topic") = (r.where & uwarm::kTopic) != 0,
        py::arg("column") = (r.where & uwarm::kColumn) != 0,
        py::arg("diagnostics") = (r.where & uwarm::kDiagnostics) != 0,
        py::arg("kind") = kKindText[static_cast<int>(r.kind)], py::arg("unit") = r.unit,
        py::arg("description") = r.description, py::arg("medium") = optional_text(r.medium),
        py::arg("group") = optional_text(r.group), py::arg("rows") = optional_text(r.rows)));
  }
  return py::dict(py::arg("media") = py::tuple(media), py::arg("ellipsoids") = py::tuple(kinds),
                  py::arg("fields") = py::tuple(fields), py::arg("reports") = py::tuple(reports));
}

}  // namespace

PYBIND11_MODULE(_core, module) {
  module.doc() = "uwarm_manip's compiled evaluation core (see uwarm_manip.model.compiled)";
  module.attr("MAX_DOF") = uwarm::kMaxDof;
  module.attr("SCHEMA") = schema();
  const uwarm::InputBounds bounds;
  module.attr("INPUT_BOUNDS") = py::dict(
      py::arg("q") = bounds.position, py::arg("qd") = bounds.velocity,
      py::arg("current") = bounds.current, py::arg("gravity") = bounds.gravity,
      py::arg("base_twist") = bounds.base_twist, py::arg("base_accel") = bounds.base_accel);
  py::class_<PyModel>(module, "Model")
      .def(py::init(&build), py::arg("revolute"), py::arg("placement_rotation"),
           py::arg("placement_translation"), py::arg("axis"), py::arg("rigid_inertia"),
           py::arg("added_inertia"), py::arg("mass"), py::arg("mass_com"), py::arg("volume"),
           py::arg("volume_cob"), py::arg("effort_limit"), py::arg("armature"),
           py::arg("damping"), py::arg("friction"), py::arg("cylinder_link"),
           py::arg("cylinder_start"), py::arg("cylinder_end"), py::arg("cylinder_radius"),
           py::arg("cylinder_cd"), py::arg("tool"), py::arg("task_rows"),
           py::arg("fluid_density"), py::arg("gravity"), py::arg("current"))
      .def_property_readonly("layout", &PyModel::layout,
                             "[(name, offset, shape)] of the output buffer's fields")
      .def_property_readonly("size", [](const PyModel& m) { return m.model().layout().size(); })
      .def_property_readonly("dof", [](const PyModel& m) { return m.model().dof(); })
      .def("evaluate", &PyModel::evaluate, py::arg("q"), py::arg("qd"),
           py::arg("current") = py::none(), py::arg("gravity") = py::none(),
           py::arg("base_twist") = py::none(), py::arg("base_accel") = py::none(),
           py::arg("drag") = 0, py::arg("threads") = 1,
           "One sample ((n,) inputs) -> (size,) buffer; a batch ((N, n)) -> (N, size).")
      .def("inverse_dynamics", &PyModel::inverse_dynamics, py::arg("q"), py::arg("qd"),
           py::arg("qdd"), py::arg("current") = py::none(), py::arg("gravity") = py::none(),
           py::arg("base_twist") = py::none(), py::arg("base_accel") = py::none(),
           py::arg("drag") = 0,
           "tau = M qdd + h of a batch ((N, n) q, qd, qdd) -> (N, 2, n): water, air.");
  module.def("normal_flow_moments", &moments, py::arg("a"), py::arg("b"),
             "I_0, I_1 = int_0^1 s^k |a + s b| (a + s b) ds for vectors a, b (..., 3) -> (..., 2, 3)");
}

// uwarm_manip.ros._codec: the monitor's ROS messages serialized from an evaluation buffer in
// compiled code (the message packages' own generated serializers), for the node's
// Publisher.publish(bytes) and the bag tools' MCAP output. Python builds the encoders once per
// configuration (ros/encoding.py) with the buffer offsets of the fields they read.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>
#include <tuple>

#include "diagnostics.hpp"
#include "markers.hpp"

namespace py = pybind11;
using namespace uwarm_codec;

namespace {

using Row = py::array_t<double, py::array::c_style>;

const double* checked(const Row& row, std::size_t size) {
  if (row.ndim() != 1 || static_cast<std::size_t>(row.shape(0)) != size)
    throw std::invalid_argument("the encoder takes one sample's evaluation buffer of " +
                                std::to_string(size) + " doubles");
  return row.data();
}

void check_offset(std::size_t offset, std::size_t count, std::size_t size, const char* what) {
  if (offset + count > size || offset + count < offset)
    throw std::invalid_argument(std::string(what) + ": offset beyond the evaluation buffer");
}

Colour colour(const std::tuple<float, float, float, float>& c) {
  return {std::get<0>(c), std::get<1>(c), std::get<2>(c), std::get<3>(c)};
}

class MeasureEncoder {
 public:
  MeasureEncoder(std::vector<std::size_t> offsets, std::size_t size)
      : offsets_(std::move(offsets)), size_(size) {
    for (std::size_t o : offsets_) check_offset(o, 1, size_, "measure");
  }
  py::list encode(const Row& row) {
    encode_measures(checked(row, size_), offsets_, bytes_);
    py::list out;
    for (const std::string& b : bytes_)
      out.append(b.empty() ? py::object(py::none()) : py::object(py::bytes(b)));
    return out;
  }

 private:
  std::vector<std::size_t> offsets_;
  std::size_t size_;
  std::vector<std::string> bytes_;
};

using EllipsoidTuple = std::tuple<std::string, std::string, std::string, std::string, bool,
                                  std::tuple<float, float, float, float>, std::size_t,
                                  std::size_t, std::size_t, std::size_t, std::size_t>;
using CapabilityTuple = std::tuple<std::string, std::tuple<float, float, float, float>,
                                   std::size_t, std::size_t>;
using ValueTuple = std::tuple<std::string, int, std::size_t, std::size_t, std::string>;

MarkerEncoder make_markers(std::string frame, std::int32_t lifetime_sec,
                           std::uint32_t lifetime_nanosec, double scale, std::vector<int> rows,
                           int joints, std::size_t ee_position, std::size_t size,
                           const std::vector<EllipsoidTuple>& ellipsoids,
                           const std::vector<CapabilityTuple>& capabilities,
                           std::tuple<double, double, double, double, double, double> sizes,
                           std::string unit) {
  const std::size_t m = rows.size();
  if (m < 1 || m > 3) throw std::invalid_argument("task rows: 1 to 3 of x, y, z");
  for (int r : rows)
    if (r < 0 || r > 2) throw std::invalid_argument("task rows: 1 to 3 of x, y, z");
  if (joints < 0) throw std::invalid_argument("joints: must be >= 0");
  check_offset(ee_position, 3, size, "ee_position");
  std::vector<EllipsoidSpec> e;
  for (const auto& t : ellipsoids) {
    EllipsoidSpec s;
    std::tie(s.ns, s.arrow_ns, s.label_ns, s.label_prefix, s.shifted, std::ignore, s.measure,
             s.semi_axes, s.axes, s.center, s.saturated) = t;
    s.colour = colour(std::get<5>(t));
    check_offset(s.measure, 1, size, "measure");
    check_offset(s.semi_axes, m, size, "semi_axes");
    check_offset(s.axes, m * m, size, "axes");
    check_offset(s.center, m, size, "center");
    check_offset(s.saturated, 1, size, "saturated");
    e.push_back(std::move(s));
  }
  std::vector<CapabilitySpec> c;
  for (const auto& t : capabilities) {
    CapabilitySpec s;
    std::tie(s.ns, std::ignore, s.center, s.generators) = t;
    s.colour = colour(std::get<1>(t));
    check_offset(s.center, m, size, "capability center");
    check_offset(s.generators, m * static_cast<std::size_t>(joints), size, "generators");
    c.push_back(std::move(s));
  }
  MarkerSizes z;
  std::tie(z.text_height, z.arrow_shaft, z.arrow_head, z.line_width, z.flat_thickness,
           z.min_diameter) = sizes;
  return MarkerEncoder(std::move(frame), lifetime_sec, lifetime_nanosec, scale, std::move(rows),
                       joints, ee_position, size, std::move(e), std::move(c), z,
                       std::move(unit));
}

DiagnosticsEncoder make_diagnostics(std::string name, std::string hardware_id,
                                    const std::vector<ValueTuple>& values, std::size_t size) {
  std::vector<ValueSpec> specs;
  for (const auto& t : values) {
    ValueSpec s;
    int kind = 0;
    std::tie(s.key, kind, s.offset, s.size, s.text) = t;
    if (kind < 0 || kind > static_cast<int>(ValueKind::List))
      throw std::invalid_argument("value " + s.key + ": unknown kind");
    s.kind = static_cast<ValueKind>(kind);
    if (s.kind != ValueKind::Text) check_offset(s.offset, s.size, size, s.key.c_str());
    specs.push_back(std::move(s));
  }
  return DiagnosticsEncoder(std::move(name), std::move(hardware_id), std::move(specs), size);
}

}  // namespace

PYBIND11_MODULE(_codec, m) {
  m.doc() = "The monitor's ROS messages serialized from an evaluation buffer (rosidl Fast CDR).";
  py::class_<MeasureEncoder>(m, "MeasureEncoder")
      .def(py::init<std::vector<std::size_t>, std::size_t>(), py::arg("offsets"),
           py::arg("size"))
      .def("encode", &MeasureEncoder::encode, py::arg("row"),
           "[serialized std_msgs/Float64 or None (NaN: not published)] per offset");
  py::class_<MarkerEncoder>(m, "MarkerEncoder")
      .def(py::init(&make_markers), py::arg("frame"), py::arg("lifetime_sec"),
           py::arg("lifetime_nanosec"), py::arg("scale"), py::arg("rows"), py::arg("joints"),
           py::arg("ee_position"), py::arg("size"), py::arg("ellipsoids"),
           py::arg("capabilities"), py::arg("sizes"), py::arg("unit"))
      .def(
          "encode",
          [](MarkerEncoder& self, const Row& row, std::int32_t sec, std::uint32_t nanosec) {
            return py::bytes(self.encode(checked(row, self.buffer_size()), sec, nanosec));
          },
          py::arg("row"), py::arg("sec"), py::arg("nanosec"),
          "the serialized visualization_msgs/MarkerArray of one state");
  py::class_<DiagnosticsEncoder>(m, "DiagnosticsEncoder")
      .def(py::init(&make_diagnostics), py::arg("name"), py::arg("hardware_id"),
           py::arg("values"), py::arg("size"))
      .def(
          "encode",
          [](DiagnosticsEncoder& self, const Row& row, std::int32_t sec, std::uint32_t nanosec,
             std::uint8_t level, const std::string& message, const Pairs& before,
             const Pairs& after) {
            return py::bytes(self.encode(checked(row, self.buffer_size()), sec, nanosec, level,
                                         message, before, after));
          },
          py::arg("row"), py::arg("sec"), py::arg("nanosec"), py::arg("level"),
          py::arg("message"), py::arg("before"), py::arg("after"),
          "the serialized diagnostic_msgs/DiagnosticArray of one state");
  m.attr("VALUE_KINDS") = py::make_tuple("text", "number", "flag", "optional", "list");
}

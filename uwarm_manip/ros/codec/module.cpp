// uwarm_manip.ros._codec: the monitor's ROS messages serialized from an evaluation buffer in
// compiled code (the message packages' own generated serializers), for the node's
// Publisher.publish(bytes) and the bag tools' MCAP output. Python builds the encoders once per
// configuration (ros/encoding.py) with the buffer offsets of the fields they read.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <tuple>

#include "diagnostics.hpp"
#include "joint_states.hpp"
#include "levels.hpp"
#include "markers.hpp"
#include "pyrepr.hpp"

namespace py = pybind11;
using namespace uwarm_codec;

namespace uwarm_codec {
void bind_vehicle(py::module_& m);   // vehicle.cpp
void bind_mcap_file(py::module_& m);  // mcap_writer.cpp
void bind_mcap_reader(py::module_& m);  // mcap_reader.cpp
}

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
  // Float64 bytes per offset (empty: NaN, not published) of the state at `row`.
  const std::vector<std::string>& encode_row(const double* row) {
    encode_measures(row, offsets_, bytes_);
    return bytes_;
  }
  std::size_t buffer_size() const { return size_; }
  std::size_t count() const { return offsets_.size(); }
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
using PartTuple = std::tuple<std::string, std::vector<int>, std::vector<int>, double>;

MarkerEncoder make_markers(std::string frame, std::int32_t lifetime_sec,
                           std::uint32_t lifetime_nanosec, int task_rows,
                           const std::vector<PartTuple>& parts, int joints,
                           std::size_t ee_position, std::size_t size,
                           const std::vector<EllipsoidTuple>& ellipsoids,
                           const std::vector<CapabilityTuple>& capabilities,
                           std::tuple<double, double, double, double, double, double> sizes,
                           std::string unit) {
  if (task_rows < 1 || task_rows > 6) throw std::invalid_argument("task_rows: 1 to 6");
  const std::size_t m = static_cast<std::size_t>(task_rows);
  std::vector<TaskPart> drawn;
  for (const auto& t : parts) {
    TaskPart part;
    std::tie(part.suffix, part.index, part.rows, part.scale) = t;
    const std::size_t k = part.index.size();
    if (k < 1 || k > 3 || part.rows.size() != k)
      throw std::invalid_argument("parts: 1 to 3 task rows, each with its base axis");
    for (std::size_t a = 0; a < k; ++a) {
      if (part.index[a] < 0 || part.index[a] >= task_rows || part.rows[a] < 0 ||
          part.rows[a] > 2)
        throw std::invalid_argument("parts: task rows 0 to task_rows - 1, base axes 0 to 2");
    }
    if (!(std::isfinite(part.scale) && part.scale > 0.0))
      throw std::invalid_argument("parts: the scale must be a positive number");
    drawn.push_back(std::move(part));
  }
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
  return MarkerEncoder(std::move(frame), lifetime_sec, lifetime_nanosec, task_rows,
                       std::move(drawn), joints, ee_position, size, std::move(e), std::move(c), z,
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


py::str utf8(const std::string& text) {       // as rclpy would show it; invalid bytes replaced
  PyObject* object = PyUnicode_DecodeUTF8(text.data(), static_cast<Py_ssize_t>(text.size()),
                                          "replace");
  if (!object) throw py::error_already_set();
  return py::reinterpret_steal<py::str>(object);
}

// (code, field, names, count, length, value, problem) of a refused message
py::tuple refusal(const JointStateOutcome& out) {
  py::list names;
  for (const auto& name : out.names) names.append(utf8(name));
  return py::make_tuple(static_cast<int>(out.refusal), out.field, names, out.count, out.length,
                        out.value, utf8(out.problem));
}

py::array_t<double> array(const std::vector<double>& values) {
  py::array_t<double> out(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

const char* const LEVEL_NAMES[] = {"OK", "WARN", "ERROR", "STALE"};   // ros.status

using ThresholdTuple = std::tuple<double, double, double, double, double, double>;

LevelThresholds thresholds_of(const ThresholdTuple& t) {
  LevelThresholds out;
  std::tie(out.error_measure, out.warn_measure, out.error_acceleration, out.warn_acceleration,
           out.error_angular, out.warn_angular) = t;
  return out;
}

LevelRule make_level_rule(std::vector<std::string> joint_names, std::size_t saturated,
                          std::size_t measure, std::size_t acceleration, std::size_t angular,
                          std::size_t torque_margin, std::size_t size,
                          const ThresholdTuple& thresholds) {
  check_offset(saturated, 1, size, "saturated");
  check_offset(measure, 1, size, "measure");
  check_offset(acceleration, 1, size, "acceleration");
  check_offset(angular, 1, size, "angular");
  check_offset(torque_margin, joint_names.size(), size, "torque_margin");
  LevelRule rule;
  rule.joint_names = std::move(joint_names);
  rule.saturated = saturated;
  rule.measure = measure;
  rule.acceleration = acceleration;
  rule.angular = angular;
  rule.torque_margin = torque_margin;
  rule.size = size;
  rule.thresholds = thresholds_of(thresholds);
  return rule;
}

template <class T>
const T* column(const py::array_t<T, py::array::c_style>& a, py::ssize_t n, const char* what) {
  if (a.ndim() != 1 || a.shape(0) != n)
    throw std::invalid_argument(std::string(what) + ": one entry a sample");
  return a.data();
}

// Every message of N samples (rows of `values`), per sample in output_topics order: the
// measures (NaN ones left out), the DiagnosticArray, and the MarkerArray where with_markers.
// Per sample k: stamp_ns[k]; level levels[k] and message texts[k] (ros.messages
// .diagnostic_level); diagnostics values 'stamp' and 'level' first, the state's, then
// ('received', received[k]) and the pairs of groups[group[k]] (the rest of the MonitorStatus
// values). Returns (topic, stamp_ns, data, ends): per message its topic index (measure j: j;
// diagnostics: the number of measures; markers: one more), stamp, and the end of its bytes in
// `data`, all messages' CDR bytes one after the other.
py::tuple encode_batch(MeasureEncoder& measures, DiagnosticsEncoder& diagnostics,
                       MarkerEncoder& markers, const py::array_t<double, py::array::c_style>& values,
                       const py::array_t<std::int64_t, py::array::c_style>& stamp_ns,
                       const py::array_t<bool, py::array::c_style>& with_markers,
                       const py::array_t<std::uint8_t, py::array::c_style>& levels,
                       const std::vector<std::string>& texts, const std::vector<Pairs>& groups,
                       const py::array_t<std::int64_t, py::array::c_style>& group,
                       const py::array_t<std::int64_t, py::array::c_style>& received) {
  const std::size_t size = measures.buffer_size();
  if (values.ndim() != 2 || static_cast<std::size_t>(values.shape(1)) != size ||
      diagnostics.buffer_size() != size || markers.buffer_size() != size)
    throw std::invalid_argument("values: (N, " + std::to_string(size) +
                                ") evaluation buffers of the encoders' arm");
  const py::ssize_t n = values.shape(0);
  const std::int64_t* stamps = column(stamp_ns, n, "stamp_ns");
  const bool* drawn = column(with_markers, n, "with_markers");
  const std::uint8_t* level = column(levels, n, "levels");
  const std::int64_t* index = column(group, n, "group");
  const std::int64_t* count = column(received, n, "received");
  if (static_cast<py::ssize_t>(texts.size()) != n)
    throw std::invalid_argument("texts: one entry a sample");
  for (py::ssize_t k = 0; k < n; ++k) {
    if (level[k] > 3) throw std::invalid_argument("levels: 0 (OK) to 3 (STALE)");
    if (index[k] < 0 || static_cast<std::size_t>(index[k]) >= groups.size())
      throw std::invalid_argument("group: an index into groups");
  }
  const auto diagnostics_topic = static_cast<std::uint16_t>(measures.count());
  std::vector<std::uint16_t> topics;
  std::vector<std::int64_t> times;
  std::vector<std::uint64_t> ends;
  auto* data_owner = new std::string();        // handed to the returned array (no copy)
  std::unique_ptr<std::string> owned(data_owner);
  std::string& data = *data_owner;
  {
    py::gil_scoped_release release;
    Pairs before{{"stamp", ""}, {"level", ""}}, after{{"received", ""}};
    std::size_t done = 0;                     // samples encoded
    auto add = [&](std::uint16_t topic, std::int64_t stamp, const std::string& bytes) {
      if (data.capacity() < data.size() + bytes.size()) {   // room for all at this rate
        const std::size_t per_sample = (data.size() + bytes.size()) / (done + 1) + 1;
        data.reserve(per_sample * static_cast<std::size_t>(n) * 9 / 8 + bytes.size());
      }
      data += bytes;
      topics.push_back(topic);
      times.push_back(stamp);
      ends.push_back(data.size());
    };
    for (py::ssize_t k = 0; k < n; ++k) {
      const double* row = values.data(k, 0);
      const std::int64_t stamp = stamps[k];
      std::int64_t sec = stamp / 1000000000, nanosec = stamp % 1000000000;
      if (nanosec < 0) {                    // Python's floor division
        sec -= 1;
        nanosec += 1000000000;
      }
      const auto& floats = measures.encode_row(row);
      for (std::size_t j = 0; j < floats.size(); ++j)
        if (!floats[j].empty()) add(static_cast<std::uint16_t>(j), stamp, floats[j]);
      const double seconds = static_cast<double>(sec) + static_cast<double>(nanosec) * 1e-9;
      before[0].second.clear();
      append_repr(before[0].second, seconds);          // messages.time_to_seconds
      before[1].second = LEVEL_NAMES[level[k]];
      after[0].second = std::to_string(count[k]);
      add(diagnostics_topic, stamp,
          diagnostics.encode(row, static_cast<std::int32_t>(sec),
                             static_cast<std::uint32_t>(nanosec), level[k], texts[k], before,
                             after, groups[static_cast<std::size_t>(index[k])]));
      if (drawn[k])
        add(static_cast<std::uint16_t>(diagnostics_topic + 1), stamp,
            markers.encode(row, static_cast<std::int32_t>(sec),
                           static_cast<std::uint32_t>(nanosec)));
      ++done;
    }
  }
  auto array = [](const auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
    std::copy(v.begin(), v.end(), a.mutable_data());
    return a;
  };
  py::capsule free_data(owned.release(),
                        [](void* p) { delete static_cast<std::string*>(p); });
  py::array_t<std::uint8_t> bytes({static_cast<py::ssize_t>(data.size())},
                                  {static_cast<py::ssize_t>(1)},
                                  reinterpret_cast<const std::uint8_t*>(data.data()), free_data);
  return py::make_tuple(array(topics), array(times), bytes, array(ends));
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
           py::arg("lifetime_nanosec"), py::arg("task_rows"), py::arg("parts"),
           py::arg("joints"),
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
  py::class_<JointStateDecoder>(m, "JointStateDecoder")
      .def(py::init<std::vector<std::string>, std::vector<std::string>, double, double,
                    std::size_t>(),
           py::arg("joint_names"), py::arg("locked_names"), py::arg("max_position"),
           py::arg("max_speed"), py::arg("max_names"))
      .def(
          "decode",
          [](JointStateDecoder& self, py::buffer data) -> py::tuple {
            py::buffer_info info = data.request();
            JointStateOutcome out;
            self.decode(static_cast<const char*>(info.ptr),
                        static_cast<std::size_t>(info.size * info.itemsize), out);
            if (out.refusal != Refusal::None) return refusal(out);
            return py::make_tuple(0, out.sec, out.nanosec, array(out.q),
                                  out.qd.empty() ? py::object(py::none())
                                                 : py::object(array(out.qd)),
                                  array(out.locked));
          },
          py::arg("data"),
          "(0, sec, nanosec, q, qd or None, locked) of an accepted serialized JointState, "
          "else (code, field, names, count, length, value, problem)")
      .def(
          "decode_many",
          [](JointStateDecoder& self, const py::list& raws) {
            const std::size_t n = self.joints(), k = self.locked();
            std::vector<std::int64_t> accepted, sec, nanosec;
            std::vector<double> q, qd, locked;
            std::vector<bool> given;
            py::list refused;
            JointStateOutcome out;
            std::int64_t index = 0;
            for (const py::handle raw : raws) {
              py::buffer_info info = py::reinterpret_borrow<py::buffer>(raw).request();
              self.decode(static_cast<const char*>(info.ptr),
                          static_cast<std::size_t>(info.size * info.itemsize), out);
              if (out.refusal != Refusal::None) {
                refused.append(py::make_tuple(index++, refusal(out)));
                continue;
              }
              accepted.push_back(index++);
              sec.push_back(out.sec);
              nanosec.push_back(out.nanosec);
              q.insert(q.end(), out.q.begin(), out.q.end());
              given.push_back(!out.qd.empty());
              if (out.qd.empty())
                qd.insert(qd.end(), n, std::numeric_limits<double>::quiet_NaN());
              else
                qd.insert(qd.end(), out.qd.begin(), out.qd.end());
              locked.insert(locked.end(), out.locked.begin(), out.locked.end());
            }
            const auto rows = static_cast<py::ssize_t>(accepted.size());
            auto matrix = [rows](const std::vector<double>& v, std::size_t columns) {
              py::array_t<double> a({rows, static_cast<py::ssize_t>(columns)});
              std::copy(v.begin(), v.end(), a.mutable_data());
              return a;
            };
            auto integers = [](const std::vector<std::int64_t>& v) {
              py::array_t<std::int64_t> a(static_cast<py::ssize_t>(v.size()));
              std::copy(v.begin(), v.end(), a.mutable_data());
              return a;
            };
            py::array_t<bool> flags(rows);
            std::copy(given.begin(), given.end(), flags.mutable_data());
            return py::make_tuple(integers(accepted), integers(sec), integers(nanosec),
                                  matrix(q, n), matrix(qd, n), flags, matrix(locked, k),
                                  refused);
          },
          py::arg("raws"),
          "(accepted, sec, nanosec, q, qd, qd_given, locked, [(index, refusal)]) of a list of "
          "serialized JointStates");
  m.def(
      "diagnostic_level",
      [](const std::vector<std::string>& joint_names, bool saturated, const Row& torque_margin,
         double measure, double acceleration, double angular, const ThresholdTuple& thresholds) {
        const double* margins = checked(torque_margin, joint_names.size());
        std::string message;
        const std::uint8_t level =
            diagnostic_level(joint_names, saturated, margins, measure, acceleration, angular,
                             thresholds_of(thresholds), message);
        return py::make_tuple(level, message);
      },
      py::arg("joint_names"), py::arg("saturated"), py::arg("torque_margin"), py::arg("measure"),
      py::arg("acceleration"), py::arg("angular"), py::arg("thresholds"),
      "(level 0 OK / 1 WARN / 2 ERROR, message) of one state's water figures (NaN: a figure "
      "the task space lacks); thresholds (error_measure, warn_measure, error and warn "
      "guaranteed acceleration, error and warn guaranteed angular acceleration)");
  py::class_<LevelRule>(m, "LevelRule")
      .def(py::init(&make_level_rule), py::arg("joint_names"), py::arg("saturated"),
           py::arg("measure"), py::arg("acceleration"), py::arg("angular"),
           py::arg("torque_margin"), py::arg("size"), py::arg("thresholds"))
      .def(
          "levels",
          [](const LevelRule& self, const py::array_t<double, py::array::c_style>& values) {
            if (values.ndim() != 2 || static_cast<std::size_t>(values.shape(1)) != self.size)
              throw std::invalid_argument("values: (N, " + std::to_string(self.size) +
                                          ") evaluation buffers");
            const py::ssize_t n = values.shape(0);
            py::array_t<std::uint8_t> levels(n);
            std::vector<std::string> messages(static_cast<std::size_t>(n));
            std::uint8_t* out = levels.mutable_data();
            {
              py::gil_scoped_release release;
              for (py::ssize_t k = 0; k < n; ++k)
                out[k] = self.level(values.data(k, 0), messages[static_cast<std::size_t>(k)]);
            }
            py::list texts(n);
            for (py::ssize_t k = 0; k < n; ++k)
              texts[k] = py::str(messages[static_cast<std::size_t>(k)]);
            return py::make_tuple(levels, texts);
          },
          py::arg("values"), "(levels (N,) uint8, messages) of the states in `values`");
  m.def("encode_batch", &encode_batch, py::arg("measures"), py::arg("diagnostics"),
        py::arg("markers"), py::arg("values"), py::arg("stamp_ns"), py::arg("with_markers"),
        py::arg("levels"), py::arg("texts"), py::arg("groups"), py::arg("group"),
        py::arg("received"),
        "(topic index, stamp_ns, data, ends) of every message of a run of samples");
  bind_vehicle(m);
  bind_mcap_file(m);
  bind_mcap_reader(m);
  m.attr("VALUE_KINDS") = py::make_tuple("text", "number", "flag", "optional", "list");
}

// visualization_msgs/MarkerArray of one evaluated state, built from the evaluation buffer and
// serialized with the package's generated code. The geometry is the one ros/markers.py
// documents (base frame, metres; an ellipsoid drawn at the tool point, marker_scale metres per
// m/s^2, and its projection onto the angular task rows, marker_angular_scale metres per
// rad/s^2) and the capability zonotope's boundary is model/zonotope.py's, computed the same way.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "visualization_msgs/msg/marker_array.hpp"

namespace uwarm_codec {

using Colour = std::array<float, 4>;

// One drawn ellipsoid: its namespaces, colour, label text before the measure, and where its
// fields sit in the buffer (measure, semi_axes (m), axes (m x m, row k = axis k), center (m),
// saturated).
struct EllipsoidSpec {
  std::string ns, arrow_ns, label_ns, label_prefix;
  bool shifted = false;
  Colour colour{};
  std::size_t measure = 0, semi_axes = 0, axes = 0, center = 0, saturated = 0;
};

// One capability zonotope: namespace, colour, buffer offsets of its center (m) and generators
// (n x m, row i = generator i).
struct CapabilitySpec {
  std::string ns;
  Colour colour{};
  std::size_t center = 0, generators = 0;
};

// One drawn part of the task space (ros/markers._task_parts): the linear rows (suffix "",
// marker_scale m per m/s^2) or the angular rows (suffix "/angular", marker_angular_scale m per
// rad/s^2): the positions of its rows in the task vector (`index`), their base axes 0-2
// (`rows`) and the metres drawn per unit.
struct TaskPart {
  std::string suffix;
  std::vector<int> index, rows;
  double scale = 0;
};

// Drawing constants (m), from ros/markers.py.
struct MarkerSizes {
  double text_height = 0, arrow_shaft = 0, arrow_head = 0, line_width = 0, flat_thickness = 0,
         min_diameter = 0;
};

class MarkerEncoder {
 public:
  MarkerEncoder(std::string frame, std::int32_t lifetime_sec, std::uint32_t lifetime_nanosec,
                int task_rows, std::vector<TaskPart> parts, int joints, std::size_t ee_position,
                std::size_t buffer_size, std::vector<EllipsoidSpec> ellipsoids,
                std::vector<CapabilitySpec> capabilities, MarkerSizes sizes, std::string unit);

  // The serialized MarkerArray of the state in `row` (buffer_size doubles), stamped sec/nanosec.
  const std::string& encode(const double* row, std::int32_t sec, std::uint32_t nanosec);
  // The MarkerArray itself (the last one encoded), for the C++ tests.
  const visualization_msgs::msg::MarkerArray& message() const { return array_; }
  std::size_t buffer_size() const { return buffer_size_; }

 private:
  using Marker = visualization_msgs::msg::Marker;
  Marker& next(const std::string& ns, std::int32_t sec, std::uint32_t nanosec);
  void add(Marker& marker, std::uint8_t type, const Colour& colour);
  void ellipsoid(const double* row, const EllipsoidSpec& spec, std::size_t label_index,
                 std::int32_t sec, std::uint32_t nanosec);
  void capability(const double* row, const CapabilitySpec& spec, std::int32_t sec,
                  std::uint32_t nanosec);
  void part_capability(const double* row, const CapabilitySpec& spec, const TaskPart& part,
                       std::int32_t sec, std::uint32_t nanosec);

  std::string frame_;
  std::int32_t lifetime_sec_;
  std::uint32_t lifetime_nanosec_;
  int task_rows_;
  std::vector<TaskPart> parts_;
  int joints_;
  std::size_t ee_position_, buffer_size_;
  std::vector<EllipsoidSpec> ellipsoids_;
  std::vector<CapabilitySpec> capabilities_;
  MarkerSizes sizes_;
  std::string unit_;
  std::array<double, 3> tool_{};
  std::vector<double> projected_;     // one part's generators (n x its rows)
  std::size_t used_ = 0;
  visualization_msgs::msg::MarkerArray array_;
  std::string bytes_;
};

}  // namespace uwarm_codec

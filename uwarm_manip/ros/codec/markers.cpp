#include "markers.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include <Eigen/SVD>

#include "cdr.hpp"
#include "pyrepr.hpp"
#include "visualization_msgs/msg/detail/marker_array__rosidl_typesupport_fastrtps_cpp.hpp"

namespace uwarm_codec {

namespace {

using Point = geometry_msgs::msg::Point;
using Vec3 = std::array<double, 3>;
constexpr double PARALLEL = 1e-12;      // model/zonotope.py: generators this parallel make no face

Point point(const Vec3& v) {
  Point p;
  p.x = v[0];
  p.y = v[1];
  p.z = v[2];
  return p;
}

Vec3 cross(const double* a, const double* b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

double norm3(const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

double sign(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

double det3(const double r[3][3]) {
  return r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) -
         r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0]) +
         r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
}

// ros/markers.rotation_to_quaternion: (x, y, z, w), w >= 0, Shepperd's method.
std::array<double, 4> quaternion(const double r[3][3]) {
  const double trace = r[0][0] + r[1][1] + r[2][2];
  std::array<double, 4> q{};
  if (trace > std::max({r[0][0], r[1][1], r[2][2]})) {
    const double s = 2.0 * std::sqrt(1.0 + trace);
    q = {r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1], 0.25 * s * s};
  } else {
    int i = 0;
    if (r[1][1] > r[i][i]) i = 1;
    if (r[2][2] > r[i][i]) i = 2;
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const double s = 2.0 * std::sqrt(1.0 + r[i][i] - r[j][j] - r[k][k]);
    q[i] = 0.25 * s * s;
    q[j] = r[j][i] + r[i][j];
    q[k] = r[k][i] + r[i][k];
    q[3] = r[k][j] - r[j][k];
  }
  const double length = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (double& v : q) v /= length;
  if (q[3] < 0.0)
    for (double& v : q) v = -v;
  return q;
}

// One ellipsoid {A u : |u| <= 1} (A = axes^T diag(semi_axes), m task rows) seen in one drawn
// part: its semi-axes, axes (axes[b] = direction b, part coordinates) and centre. The part
// holding every task row draws the ellipsoid's own fields; another the projection onto its rows
// {A_R u : |u| <= 1} from the SVD of A_R, each direction's largest-magnitude component
// positive (ros/messages._projected).
struct Projection {
  std::size_t k = 0;
  double semi[3] = {}, axes[3][3] = {}, center[3] = {};
};

Projection project(const double* row, const EllipsoidSpec& spec, const TaskPart& part,
                   std::size_t m) {
  Projection p;
  p.k = part.index.size();
  for (std::size_t a = 0; a < p.k; ++a) p.center[a] = row[spec.center + part.index[a]];
  if (p.k == m) {
    for (std::size_t b = 0; b < m; ++b) {
      p.semi[b] = row[spec.semi_axes + b];
      for (std::size_t a = 0; a < m; ++a) p.axes[b][a] = row[spec.axes + b * m + a];
    }
    return p;
  }
  Eigen::MatrixXd shape(p.k, m);
  for (std::size_t a = 0; a < p.k; ++a)
    for (std::size_t b = 0; b < m; ++b)
      shape(a, b) = row[spec.axes + b * m + part.index[a]] * row[spec.semi_axes + b];
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(shape, Eigen::ComputeFullU);
  for (std::size_t b = 0; b < p.k; ++b) {
    p.semi[b] = svd.singularValues()[b];
    std::size_t largest = 0;
    for (std::size_t a = 1; a < p.k; ++a)
      if (std::abs(svd.matrixU()(a, b)) > std::abs(svd.matrixU()(largest, b))) largest = a;
    const double flip = svd.matrixU()(largest, b) < 0.0 ? -1.0 : 1.0;
    for (std::size_t a = 0; a < p.k; ++a) p.axes[b][a] = flip * svd.matrixU()(a, b);
  }
  return p;
}

}  // namespace

MarkerEncoder::MarkerEncoder(std::string frame, std::int32_t lifetime_sec,
                             std::uint32_t lifetime_nanosec, int task_rows,
                             std::vector<TaskPart> parts, int joints, std::size_t ee_position,
                             std::size_t buffer_size,
                             std::vector<EllipsoidSpec> ellipsoids,
                             std::vector<CapabilitySpec> capabilities, MarkerSizes sizes,
                             std::string unit)
    : frame_(std::move(frame)), lifetime_sec_(lifetime_sec), lifetime_nanosec_(lifetime_nanosec),
      task_rows_(task_rows), parts_(std::move(parts)), joints_(joints), ee_position_(ee_position),
      buffer_size_(buffer_size), ellipsoids_(std::move(ellipsoids)),
      capabilities_(std::move(capabilities)), sizes_(sizes), unit_(std::move(unit)) {}

MarkerEncoder::Marker& MarkerEncoder::next(const std::string& ns, std::int32_t sec,
                                           std::uint32_t nanosec) {
  if (used_ == array_.markers.size()) array_.markers.emplace_back();
  Marker& marker = array_.markers[used_++];
  auto points = std::move(marker.points);     // keep the capacity of the capability meshes
  points.clear();
  marker = Marker();
  marker.points = std::move(points);
  marker.header.frame_id = frame_;
  marker.header.stamp.sec = sec;
  marker.header.stamp.nanosec = nanosec;
  marker.ns = ns;
  marker.id = 0;
  marker.action = Marker::DELETE;
  return marker;
}

void MarkerEncoder::add(Marker& marker, std::uint8_t type, const Colour& colour) {
  marker.type = type;
  marker.action = Marker::ADD;
  marker.lifetime.sec = lifetime_sec_;
  marker.lifetime.nanosec = lifetime_nanosec_;
  marker.color.r = colour[0];
  marker.color.g = colour[1];
  marker.color.b = colour[2];
  marker.color.a = colour[3];
  marker.pose.orientation.w = 1.0;
}

void MarkerEncoder::ellipsoid(const double* row, const EllipsoidSpec& spec,
                              std::size_t label_index, std::int32_t sec, std::uint32_t nanosec) {
  const std::size_t m = static_cast<std::size_t>(task_rows_);
  const bool saturated = row[spec.saturated] != 0.0;
  const Colour opaque{spec.colour[0], spec.colour[1], spec.colour[2], 1.0f};
  for (const TaskPart& part : parts_) {
    const std::vector<int>& rows = part.rows;
    const Projection p = project(row, spec, part, m);
    const std::size_t k = p.k;
    Vec3 embedded{0.0, 0.0, 0.0};
    for (std::size_t a = 0; a < k; ++a) embedded[rows[a]] = p.center[a];
    Vec3 centre;
    for (int i = 0; i < 3; ++i) centre[i] = tool_[i] + embedded[i] * part.scale;

    Marker& shape = next(spec.ns + part.suffix, sec, nanosec);
    if (!saturated) {
      add(shape, Marker::SPHERE, spec.colour);
      shape.pose.position = point(centre);
      double r[3][3] = {};
      for (std::size_t a = 0; a < k; ++a)          // column b = axis b
        for (std::size_t b = 0; b < k; ++b) r[rows[a]][b] = p.axes[b][a];
      std::size_t column = k;
      for (int i = 0; i < 3; ++i)
        if (std::find(rows.begin(), rows.end(), i) == rows.end()) r[i][column++] = 1.0;
      if (det3(r) < 0.0)
        for (auto& line : r) line[2] = -line[2];
      const auto q = quaternion(r);
      shape.pose.orientation.x = q[0];
      shape.pose.orientation.y = q[1];
      shape.pose.orientation.z = q[2];
      shape.pose.orientation.w = q[3];
      double diameters[3] = {sizes_.flat_thickness, sizes_.flat_thickness, sizes_.flat_thickness};
      for (std::size_t a = 0; a < k; ++a)
        diameters[a] = std::max(2.0 * p.semi[a] * part.scale, sizes_.min_diameter);
      shape.scale.x = diameters[0];
      shape.scale.y = diameters[1];
      shape.scale.z = diameters[2];
    }
    if (spec.shifted) {
      Marker& arrow = next(spec.arrow_ns + part.suffix, sec, nanosec);
      const double d[3] = {centre[0] - tool_[0], centre[1] - tool_[1], centre[2] - tool_[2]};
      if (norm3(d) > 0.0) {
        add(arrow, Marker::ARROW, opaque);
        arrow.points.push_back(point(tool_));
        arrow.points.push_back(point(centre));
        arrow.scale.x = sizes_.arrow_shaft;
        arrow.scale.y = sizes_.arrow_head;
      }
    }
  }
  Marker& label = next(spec.label_ns, sec, nanosec);
  add(label, Marker::TEXT_VIEW_FACING, opaque);
  label.pose.position = point({tool_[0] + 0.0, tool_[1] + 0.0,
                               tool_[2] + sizes_.text_height * 1.5 *
                                              static_cast<double>(label_index + 1)});
  label.scale.z = sizes_.text_height;
  label.text = spec.label_prefix;
  append_4g(label.text, row[spec.measure]);
  label.text += ' ';
  label.text += unit_;
  if (saturated) label.text += " SATURATED";
}

void MarkerEncoder::capability(const double* row, const CapabilitySpec& spec, std::int32_t sec,
                               std::uint32_t nanosec) {
  for (const TaskPart& part : parts_) part_capability(row, spec, part, sec, nanosec);
}

// The projection of the zonotope onto one drawn part: the zonotope of its rows of the centre
// and generators, (vertices embedded at the part's base axes) x scale at the tool.
void MarkerEncoder::part_capability(const double* row, const CapabilitySpec& spec,
                                    const TaskPart& part, std::int32_t sec,
                                    std::uint32_t nanosec) {
  const std::size_t all = static_cast<std::size_t>(task_rows_);
  const std::size_t m = part.index.size();
  const std::size_t n = static_cast<std::size_t>(joints_);
  const std::vector<int>& rows = part.rows;
  double c[3] = {};
  projected_.resize(n * m);
  for (std::size_t a = 0; a < m; ++a) {
    c[a] = row[spec.center + part.index[a]];
    for (std::size_t i = 0; i < n; ++i)
      projected_[i * m + a] = row[spec.generators + i * all + part.index[a]];
  }
  const double* g = projected_.data();            // (n, m)
  Marker& marker = next(spec.ns + part.suffix, sec, nanosec);
  auto place = [&](const Vec3& corner) {
    Vec3 v{0.0, 0.0, 0.0};
    for (std::size_t a = 0; a < m; ++a) v[rows[a]] = corner[a];
    marker.points.push_back(point({tool_[0] + v[0] * part.scale, tool_[1] + v[1] * part.scale,
                                   tool_[2] + v[2] * part.scale}));
  };
  if (m == 3) {                     // model/zonotope.zonotope_triangles
    add(marker, Marker::TRIANGLE_LIST, spec.colour);
    marker.scale.x = marker.scale.y = marker.scale.z = 1.0;
    struct Face { Vec3 corner[4]; };
    std::vector<Face> plus, minus;
    const double a[4] = {-1.0, 1.0, 1.0, -1.0}, b[4] = {-1.0, -1.0, 1.0, 1.0};
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        const Vec3 u = cross(g + 3 * i, g + 3 * j);
        if (!(norm3(u.data()) > PARALLEL * norm3(g + 3 * i) * norm3(g + 3 * j))) continue;
        Vec3 shift{0.0, 0.0, 0.0};
        for (std::size_t k = 0; k < n; ++k) {
          if (k == i || k == j) continue;
          const double* gk = g + 3 * k;
          const double s = sign(u[0] * gk[0] + u[1] * gk[1] + u[2] * gk[2]);
          for (int d = 0; d < 3; ++d) shift[d] += s * gk[d];
        }
        Face up, down;
        for (int corner = 0; corner < 4; ++corner)
          for (int d = 0; d < 3; ++d) {
            const double span = a[corner] * g[3 * i + d] + b[corner] * g[3 * j + d];
            up.corner[corner][d] = c[d] + shift[d] + span;
            down.corner[3 - corner][d] = c[d] - shift[d] + span;    // reversed: outward on -u
          }
        plus.push_back(up);
        minus.push_back(down);
      }
    std::vector<const Face*> faces;
    for (const Face& f : plus) faces.push_back(&f);
    for (const Face& f : minus) faces.push_back(&f);
    marker.points.reserve(faces.size() * 6);
    static const int TRIANGLES[2][3] = {{0, 1, 2}, {0, 2, 3}};
    for (const auto& triangle : TRIANGLES)
      for (const Face* f : faces)
        for (int corner : triangle) place(f->corner[corner]);
  } else if (m == 2) {              // model/zonotope.zonogon_polygon
    add(marker, Marker::LINE_STRIP, {spec.colour[0], spec.colour[1], spec.colour[2], 1.0f});
    marker.scale.x = sizes_.line_width;
    std::vector<std::array<double, 2>> upper;
    for (std::size_t i = 0; i < n; ++i) {
      double x = g[2 * i], y = g[2 * i + 1];
      if (!(std::hypot(x, y) > 0.0)) continue;
      if (y < 0.0 || (y == 0.0 && x < 0.0)) x = -x, y = -y;
      upper.push_back({x, y});
    }
    std::vector<std::size_t> order(upper.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) {
      return std::atan2(upper[p][1], upper[p][0]) < std::atan2(upper[q][1], upper[q][0]);
    });
    double total[2] = {0.0, 0.0};
    for (std::size_t k : order) total[0] += upper[k][0], total[1] += upper[k][1];
    const double start[2] = {c[0] - total[0], c[1] - total[1]};
    double run[2] = {0.0, 0.0};       // numpy: start + cumsum(steps), not a running vertex
    auto emit = [&](double x, double y) { place({x, y, 0.0}); };
    emit(start[0], start[1]);
    for (double direction : {2.0, -2.0})
      for (std::size_t k : order) {
        run[0] += direction * upper[k][0];
        run[1] += direction * upper[k][1];
        emit(start[0] + run[0], start[1] + run[1]);
      }
  }
}

const std::string& MarkerEncoder::encode(const double* row, std::int32_t sec,
                                         std::uint32_t nanosec) {
  used_ = 0;
  for (int i = 0; i < 3; ++i) tool_[i] = row[ee_position_ + i];
  for (std::size_t k = 0; k < ellipsoids_.size(); ++k)
    ellipsoid(row, ellipsoids_[k], k, sec, nanosec);
  for (const CapabilitySpec& spec : capabilities_) capability(row, spec, sec, nanosec);
  array_.markers.resize(used_);
  serialize(array_, bytes_,
            [](const auto& msg, std::size_t alignment) {
              return visualization_msgs::msg::typesupport_fastrtps_cpp::get_serialized_size(
                  msg, alignment);
            },
            [](const auto& msg, eprosima::fastcdr::Cdr& cdr) {
              visualization_msgs::msg::typesupport_fastrtps_cpp::cdr_serialize(msg, cdr);
            });
  return bytes_;
}

}  // namespace uwarm_codec

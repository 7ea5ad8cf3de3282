// The vehicle's inputs and the water current, serialized -> their fields, by the message
// packages' generated Fast CDR deserializers (sensor_msgs/Imu, nav_msgs/Odometry,
// geometry_msgs/Vector3Stamped). The checks on the values (finite, a non-zero quaternion, the
// frame) are the input contract's, in inputs/vehicle.py and ros/state.py.
#include <pybind11/pybind11.h>

#include <stdexcept>
#include <string>

#include "fastcdr/Cdr.h"
#include "fastcdr/FastBuffer.h"
#include "fastcdr/exceptions/Exception.h"
#include "geometry_msgs/msg/detail/vector3_stamped__rosidl_typesupport_fastrtps_cpp.hpp"
#include "geometry_msgs/msg/vector3_stamped.hpp"
#include "nav_msgs/msg/detail/odometry__rosidl_typesupport_fastrtps_cpp.hpp"
#include "nav_msgs/msg/odometry.hpp"
#include "sensor_msgs/msg/detail/imu__rosidl_typesupport_fastrtps_cpp.hpp"
#include "sensor_msgs/msg/imu.hpp"

namespace py = pybind11;

namespace uwarm_codec {

namespace {

// `msg` from the bytes of `data` (plain CDR, either byte order); ValueError naming `type` for
// bytes that are none.
template <class Msg, class Read>
void deserialize(const py::buffer& data, const char* type, Msg& msg, Read read) {
  py::buffer_info info = data.request();
  const char* bytes = static_cast<const char*>(info.ptr);
  const auto size = static_cast<std::size_t>(info.size * info.itemsize);
  const std::string what = std::string("not a serialized ") + type + ": ";
  if (size < 4 || bytes[0] != 0 || (bytes[1] != 0 && bytes[1] != 1))
    throw py::value_error(what + (size < 4 ? "shorter than the 4-byte CDR encapsulation header"
                                           : "not plain CDR (unknown encapsulation)"));
  try {
    eprosima::fastcdr::FastBuffer buffer(const_cast<char*>(bytes), size);
    eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                               eprosima::fastcdr::CdrVersion::XCDRv1);
    cdr.read_encapsulation();
    read(cdr, msg);
  } catch (const eprosima::fastcdr::exception::Exception& exc) {
    throw py::value_error(what + exc.what());
  } catch (const std::exception& exc) {
    throw py::value_error(what + exc.what());
  }
}

template <class V>
py::tuple xyz(const V& v) { return py::make_tuple(v.x, v.y, v.z); }

template <class Q>
py::tuple xyzw(const Q& q) { return py::make_tuple(q.x, q.y, q.z, q.w); }

py::str text(const std::string& s) {
  PyObject* object = PyUnicode_DecodeUTF8(s.data(), static_cast<Py_ssize_t>(s.size()), "replace");
  if (!object) throw py::error_already_set();
  return py::reinterpret_steal<py::str>(object);
}

}  // namespace

void bind_vehicle(py::module_& m) {
  m.def(
      "decode_imu",
      [](const py::buffer& data) {
        sensor_msgs::msg::Imu msg;
        deserialize(data, "sensor_msgs/Imu", msg, [](auto& cdr, auto& out) {
          sensor_msgs::msg::typesupport_fastrtps_cpp::cdr_deserialize(cdr, out);
        });
        return py::make_tuple(msg.header.stamp.sec, msg.header.stamp.nanosec,
                              text(msg.header.frame_id), xyzw(msg.orientation),
                              msg.orientation_covariance[0], xyz(msg.angular_velocity),
                              xyz(msg.linear_acceleration));
      },
      py::arg("data"),
      "(sec, nanosec, frame_id, orientation xyzw, orientation_covariance[0], angular_velocity, "
      "linear_acceleration) of a serialized sensor_msgs/Imu");
  m.def(
      "decode_odometry",
      [](const py::buffer& data) {
        nav_msgs::msg::Odometry msg;
        deserialize(data, "nav_msgs/Odometry", msg, [](auto& cdr, auto& out) {
          nav_msgs::msg::typesupport_fastrtps_cpp::cdr_deserialize(cdr, out);
        });
        return py::make_tuple(msg.header.stamp.sec, msg.header.stamp.nanosec,
                              text(msg.child_frame_id), xyzw(msg.pose.pose.orientation),
                              xyz(msg.twist.twist.linear), xyz(msg.twist.twist.angular));
      },
      py::arg("data"),
      "(sec, nanosec, child_frame_id, pose orientation xyzw, twist linear, twist angular) of a "
      "serialized nav_msgs/Odometry");
  m.def(
      "decode_vector3_stamped",
      [](const py::buffer& data) {
        geometry_msgs::msg::Vector3Stamped msg;
        deserialize(data, "geometry_msgs/Vector3Stamped", msg, [](auto& cdr, auto& out) {
          geometry_msgs::msg::typesupport_fastrtps_cpp::cdr_deserialize(cdr, out);
        });
        return py::make_tuple(msg.header.stamp.sec, msg.header.stamp.nanosec,
                              text(msg.header.frame_id), xyz(msg.vector));
      },
      py::arg("data"), "(sec, nanosec, frame_id, vector) of a serialized Vector3Stamped");
}

}  // namespace uwarm_codec

#include "joint_states.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "fastcdr/Cdr.h"
#include "fastcdr/FastBuffer.h"
#include "fastcdr/exceptions/Exception.h"
#include "sensor_msgs/msg/detail/joint_state__rosidl_typesupport_fastrtps_cpp.hpp"

namespace uwarm_codec {

namespace {

constexpr double NaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

JointStateDecoder::JointStateDecoder(std::vector<std::string> joint_names,
                                     std::vector<std::string> locked_names, double max_position,
                                     double max_speed, std::size_t max_names)
    : joint_names_(std::move(joint_names)), locked_names_(std::move(locked_names)),
      max_position_(max_position), max_speed_(max_speed), max_names_(max_names) {}

bool JointStateDecoder::names_checked(JointStateOutcome& out) {
  const auto& names = msg_.name;
  const std::size_t count = names.size();
  if (count == 0) {
    out.refusal = Refusal::NoNames;
    out.field = "name";
    return false;
  }
  if (count > max_names_) {
    out.refusal = Refusal::TooManyNames;
    out.field = "name";
    out.count = count;
    return false;
  }
  const bool known = names == validated_;        // the same list as the last good message
  if (!known) {
    lookup_.clear();
    lookup_.reserve(count);
    bool duplicated = false;
    for (std::size_t k = 0; k < count; ++k) duplicated |= !lookup_.emplace(names[k], k).second;
    if (duplicated) {                            // Counter order: first occurrence
      std::unordered_map<std::string, std::size_t> seen;
      for (const auto& name : names) ++seen[name];
      for (std::size_t k = 0; k < count; ++k)     // each duplicate at its first occurrence
        if (seen[names[k]] > 1 && lookup_.at(names[k]) == k) out.names.push_back(names[k]);
      out.refusal = Refusal::DuplicateNames;
      out.field = "name";
      return false;
    }
  }
  // lengths before the arm's joints, as the contract orders them
  const std::pair<const char*, std::size_t> fields[3] = {
      {"position", msg_.position.size()}, {"velocity", msg_.velocity.size()},
      {"effort", msg_.effort.size()}};
  for (const auto& [field, length] : fields)
    if (length != count && !(std::strcmp(field, "position") != 0 && length == 0)) {
      out.refusal = Refusal::LengthMismatch;
      out.field = field;
      out.length = length;
      out.count = count;
      return false;
    }
  if (known) return true;
  std::vector<std::size_t> index;
  for (const auto& name : joint_names_) {
    auto found = lookup_.find(name);
    if (found == lookup_.end())
      out.names.push_back(name);
    else
      index.push_back(found->second);
  }
  if (!out.names.empty()) {
    out.refusal = Refusal::MissingJoint;
    out.field = "name";
    return false;
  }
  index_ = std::move(index);
  locked_index_.clear();
  for (const auto& name : locked_names_) {
    auto found = lookup_.find(name);
    locked_index_.push_back(found == lookup_.end() ? -1 : static_cast<long>(found->second));
  }
  validated_ = names;
  return true;
}

bool JointStateDecoder::values_checked(const std::vector<double>& values, const char* field,
                                       double limit, JointStateOutcome& out,
                                       std::vector<double>& selected) {
  selected.resize(index_.size());
  for (std::size_t a = 0; a < index_.size(); ++a) selected[a] = values[index_[a]];
  for (std::size_t a = 0; a < selected.size(); ++a)
    if (!std::isfinite(selected[a])) out.names.push_back(joint_names_[a]);
  if (!out.names.empty()) {
    out.refusal = Refusal::NonFinite;
    out.field = field;
    return false;
  }
  for (std::size_t a = 0; a < selected.size(); ++a)
    if (std::fabs(selected[a]) > limit) {
      out.refusal = Refusal::Implausible;
      out.field = field;
      out.value = selected[a];
      out.names.push_back(joint_names_[a]);
      return false;
    }
  return true;
}

void JointStateDecoder::decode(const char* data, std::size_t size, JointStateOutcome& out) {
  out.refusal = Refusal::None;
  out.field.clear();
  out.names.clear();
  out.problem.clear();
  out.q.clear();
  out.qd.clear();
  out.locked.clear();
  // plain CDR, either byte order (the encapsulation's first two bytes; options ignored)
  if (size < 4 || data[0] != 0 || (data[1] != 0 && data[1] != 1)) {
    out.refusal = Refusal::Damaged;
    out.problem = size < 4 ? "shorter than the 4-byte CDR encapsulation header"
                           : "not plain CDR (unknown encapsulation)";
    return;
  }
  try {
    eprosima::fastcdr::FastBuffer buffer(const_cast<char*>(data), size);
    eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                               eprosima::fastcdr::CdrVersion::XCDRv1);
    cdr.read_encapsulation();
    sensor_msgs::msg::typesupport_fastrtps_cpp::cdr_deserialize(cdr, msg_);
  } catch (const eprosima::fastcdr::exception::Exception& exc) {
    out.refusal = Refusal::Damaged;
    out.problem = exc.what();
    return;
  } catch (const std::exception& exc) {       // e.g. bad_alloc, length_error
    out.refusal = Refusal::Damaged;
    out.problem = exc.what();
    return;
  }
  out.sec = msg_.header.stamp.sec;
  out.nanosec = msg_.header.stamp.nanosec;
  if (!names_checked(out)) return;
  if (!values_checked(msg_.position, "position", max_position_, out, out.q)) return;
  if (!msg_.velocity.empty()) {
    bool all_nan = true;
    for (std::size_t a = 0; a < index_.size(); ++a)
      all_nan &= std::isnan(msg_.velocity[index_[a]]);
    if (!all_nan && !values_checked(msg_.velocity, "velocity", max_speed_, out, out.qd)) return;
  }
  out.locked.resize(locked_index_.size());
  for (std::size_t k = 0; k < locked_index_.size(); ++k) {
    const long at = locked_index_[k];
    const double v = at < 0 ? NaN : msg_.position[static_cast<std::size_t>(at)];
    out.locked[k] = std::isfinite(v) ? v : NaN;
  }
}

}  // namespace uwarm_codec

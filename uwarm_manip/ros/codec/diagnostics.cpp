#include "diagnostics.hpp"

#include <cmath>
#include <cstring>

#include "cdr.hpp"
#include "diagnostic_msgs/msg/detail/diagnostic_array__rosidl_typesupport_fastrtps_cpp.hpp"
#include "pyrepr.hpp"
#include "std_msgs/msg/detail/float64__rosidl_typesupport_fastrtps_cpp.hpp"
#include "std_msgs/msg/float64.hpp"

namespace uwarm_codec {
namespace {

// The `n` doubles at `a` and `b` bit for bit (-0.0 and 0.0 differ, a NaN equals itself): a
// loop over a value's 1-6 doubles, where libc's memcmp call cost ~4 % of a DiagnosticArray.
bool same_bits(const double* a, const double* b, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) {
    std::uint64_t x, y;
    std::memcpy(&x, a + k, sizeof x);
    std::memcpy(&y, b + k, sizeof y);
    if (x != y) return false;
  }
  return true;
}

}  // namespace

DiagnosticsEncoder::DiagnosticsEncoder(std::string name, std::string hardware_id,
                                       std::vector<ValueSpec> values, std::size_t buffer_size)
    : name_(std::move(name)), hardware_id_(std::move(hardware_id)), values_(std::move(values)),
      last_values_(values_.size()), buffer_size_(buffer_size) {
  array_.status.resize(1);
  auto& status = array_.status[0];
  status.name = name_;
  status.hardware_id = hardware_id_;
}

const std::string& DiagnosticsEncoder::encode(const double* row, std::int32_t sec,
                                              std::uint32_t nanosec, std::uint8_t level,
                                              const std::string& message, const Pairs& before,
                                              const Pairs& after, const Pairs& tail) {
  array_.header.stamp.sec = sec;
  array_.header.stamp.nanosec = nanosec;
  auto& status = array_.status[0];
  status.level = level;
  status.message = message;
  auto& out = status.values;
  // The state's values stay where the last call put them while `before` keeps its length:
  // their keys, the fixed texts and every value whose doubles did not change are left as
  // they are (an entry is its own cache); else they are all written afresh.
  const bool moved = before.size() != values_at_;
  values_at_ = before.size();
  out.resize(before.size() + values_.size() + after.size() + tail.size());
  std::size_t k = 0;
  auto put = [&out, &k](const Pairs& pairs) {
    for (const auto& [key, value] : pairs) {
      out[k].key = key;
      out[k++].value = value;
    }
  };
  put(before);
  for (std::size_t i = 0; i < values_.size(); ++i) {
    const ValueSpec& spec = values_[i];
    auto& entry = out[k++];
    std::vector<double>& last = last_values_[i];
    const double* now = row + spec.offset;
    if (moved) {
      entry.key = spec.key;
      last.clear();
    } else if (spec.kind == ValueKind::Text ||
               (last.size() == spec.size && same_bits(last.data(), now, spec.size))) {
      continue;
    }
    std::string& text = entry.value;
    text.clear();
    const double v = *now;
    switch (spec.kind) {
      case ValueKind::Text: text = spec.text; continue;
      case ValueKind::Flag: text = v != 0.0 ? "true" : "false"; break;
      case ValueKind::Optional:
        if (std::isnan(v))
          text = "null";
        else
          append_repr(text, v);
        break;
      case ValueKind::Number: append_repr(text, v); break;
      case ValueKind::List: append_json_list(text, now, spec.size); break;
    }
    last.assign(now, now + spec.size);         // repr is a function of the bits
  }
  put(after);
  put(tail);
  serialize(array_, bytes_,
            [](const auto& msg, std::size_t alignment) {
              return diagnostic_msgs::msg::typesupport_fastrtps_cpp::get_serialized_size(
                  msg, alignment);
            },
            [](const auto& msg, eprosima::fastcdr::Cdr& cdr) {
              diagnostic_msgs::msg::typesupport_fastrtps_cpp::cdr_serialize(msg, cdr);
            });
  return bytes_;
}

void encode_measures(const double* row, const std::vector<std::size_t>& offsets,
                     std::vector<std::string>& out) {
  out.resize(offsets.size());
  std_msgs::msg::Float64 msg;
  // one Cdr over one buffer for every measure, reset between them (constructing a Cdr cost
  // more than the message)
  char buffer[ENCAPSULATION_BYTES + 16];
  eprosima::fastcdr::FastBuffer fast(buffer, sizeof buffer);
  eprosima::fastcdr::Cdr cdr(fast, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                             eprosima::fastcdr::CdrVersion::XCDRv1);
  for (std::size_t k = 0; k < offsets.size(); ++k) {
    msg.data = row[offsets[k]];
    if (std::isnan(msg.data)) {
      out[k].clear();
      continue;
    }
    std::memset(buffer, 0, sizeof buffer);     // padding bytes zero, as `serialize` leaves them
    cdr.reset();
    cdr.set_encoding_flag(eprosima::fastcdr::EncodingAlgorithmFlag::PLAIN_CDR);
    cdr.serialize_encapsulation();
    std_msgs::msg::typesupport_fastrtps_cpp::cdr_serialize(msg, cdr);
    out[k].assign(buffer, cdr.get_serialized_data_length());
  }
}

}  // namespace uwarm_codec

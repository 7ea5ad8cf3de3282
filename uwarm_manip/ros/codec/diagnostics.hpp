// diagnostic_msgs/DiagnosticArray of one evaluated state (one DiagnosticStatus) and
// std_msgs/Float64 measures, built from the evaluation buffer and serialized with the
// packages' generated code. Values are written as ros/messages.py writes them: numbers as
// Python's repr, vectors as JSON lists, flags 'true' / 'false', an undefined optional 'null'.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "diagnostic_msgs/msg/diagnostic_array.hpp"

namespace uwarm_codec {

enum class ValueKind : int { Text = 0, Number = 1, Flag = 2, Optional = 3, List = 4 };

// One value of the status: its key and either a fixed text (Text) or `size` doubles at
// `offset` in the buffer.
struct ValueSpec {
  std::string key;
  ValueKind kind = ValueKind::Number;
  std::size_t offset = 0, size = 1;
  std::string text;
};

using Pairs = std::vector<std::pair<std::string, std::string>>;

class DiagnosticsEncoder {
 public:
  DiagnosticsEncoder(std::string name, std::string hardware_id, std::vector<ValueSpec> values,
                     std::size_t buffer_size);
  // The serialized DiagnosticArray: `before`, the state's values from `row`, `after`, then
  // `tail` (a batch passes the input bookkeeping shared by its samples there, so that it is
  // not copied into `after` for each).
  const std::string& encode(const double* row, std::int32_t sec, std::uint32_t nanosec,
                            std::uint8_t level, const std::string& message, const Pairs& before,
                            const Pairs& after, const Pairs& tail = {});
  std::size_t buffer_size() const { return buffer_size_; }

 private:
  std::string name_, hardware_id_;
  std::vector<ValueSpec> values_;
  // per value the doubles its entry's text was last made from (bitwise): a value that did not
  // change since the last state is not formatted again; values_at_: the length of the last
  // call's `before` (where the values began)
  std::vector<std::vector<double>> last_values_;
  std::size_t values_at_ = static_cast<std::size_t>(-1);
  std::size_t buffer_size_;
  diagnostic_msgs::msg::DiagnosticArray array_;
  std::string bytes_;
};

// Each measure at `offsets` as a serialized std_msgs/Float64 (empty for NaN: not published).
void encode_measures(const double* row, const std::vector<std::size_t>& offsets,
                     std::vector<std::string>& out);

}  // namespace uwarm_codec

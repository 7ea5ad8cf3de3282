// sensor_msgs/JointState serialized bytes -> one validated sample of an arm, with the checks of
// the monitor's input contract (ros/decoding.py documents them and builds the refusals' texts):
// the message is deserialized by sensor_msgs' generated Fast CDR code, then checked for
// names (none, too many, duplicates), array lengths, the arm's joints (missing), NaN / inf and
// the plausibility limits, in that order; the first problem found is the refusal.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "sensor_msgs/msg/joint_state.hpp"

namespace uwarm_codec {

enum class Refusal : int {
  None = 0, Damaged, NoNames, TooManyNames, DuplicateNames, LengthMismatch, MissingJoint,
  NonFinite, Implausible
};

struct JointStateOutcome {
  Refusal refusal = Refusal::None;
  std::string field;                 // the message field the refusal is about
  std::vector<std::string> names;    // duplicates / missing / non-finite / the implausible one
  std::size_t count = 0, length = 0; // names and values (too many names, length mismatch)
  double value = 0.0;                // the implausible value
  std::string problem;               // Damaged: what the deserializer said
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  std::vector<double> q, qd;         // the arm's joints, in its order; qd empty: none given
  std::vector<double> locked;        // the locked joints' carried values (NaN: not carried)
};

class JointStateDecoder {
 public:
  JointStateDecoder(std::vector<std::string> joint_names, std::vector<std::string> locked_names,
                    double max_position, double max_speed, std::size_t max_names);
  // Decodes and validates `size` bytes at `data` into `out` (out.refusal None: accepted).
  void decode(const char* data, std::size_t size, JointStateOutcome& out);
  std::size_t joints() const { return joint_names_.size(); }
  std::size_t locked() const { return locked_names_.size(); }

 private:
  bool names_checked(JointStateOutcome& out);
  bool values_checked(const std::vector<double>& values, const char* field, double limit,
                      JointStateOutcome& out, std::vector<double>& selected);

  std::vector<std::string> joint_names_, locked_names_;
  double max_position_, max_speed_;
  std::size_t max_names_;
  sensor_msgs::msg::JointState msg_;
  std::vector<std::string> validated_;             // the last name list that passed
  std::vector<std::size_t> index_;                 // its arm joints' positions
  std::vector<long> locked_index_;                 // its locked joints' (-1: not carried)
  std::unordered_map<std::string, std::size_t> lookup_;
};

}  // namespace uwarm_codec

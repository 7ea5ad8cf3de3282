// The diagnostics level and message of one evaluated state, from the water medium's figures:
// saturation first, then the thresholds on the scaled measure and on the capability's
// guaranteed linear and angular accelerations (the worst of them; a figure the task space
// lacks, NaN, is not checked). ros/status.py's `level_of` (the node) and the bag tools' batch
// (`LevelRule`) both call this. Numbers in the message as Python's format(value, '.4g').
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace uwarm_codec {

enum Level : std::uint8_t { Ok = 0, Warn = 1, Error = 2 };   // diagnostic_msgs levels

// The OutputConfig thresholds (level ERROR / WARN below them).
struct LevelThresholds {
  double error_measure = 0, warn_measure = 0;
  double error_acceleration = 0, warn_acceleration = 0;      // m/s^2
  double error_angular = 0, warn_angular = 0;                // rad/s^2
};

// The level of a state; its message in `message`. torque_margin: one per joint name (N m).
std::uint8_t diagnostic_level(const std::vector<std::string>& joint_names, bool saturated,
                              const double* torque_margin, double measure, double acceleration,
                              double angular, const LevelThresholds& thresholds,
                              std::string& message);

// diagnostic_level of evaluation buffers: where its figures are in a buffer of `size` doubles.
struct LevelRule {
  std::vector<std::string> joint_names;
  std::size_t saturated = 0, measure = 0, acceleration = 0, angular = 0, torque_margin = 0;
  std::size_t size = 0;
  LevelThresholds thresholds;
  std::uint8_t level(const double* row, std::string& message) const {
    return diagnostic_level(joint_names, row[saturated] != 0.0, row + torque_margin,
                            row[measure], row[acceleration], row[angular], thresholds,
                            message);
  }
};

}  // namespace uwarm_codec

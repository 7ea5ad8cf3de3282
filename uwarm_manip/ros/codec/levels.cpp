#include "levels.hpp"

#include <cmath>

#include "pyrepr.hpp"

namespace uwarm_codec {

namespace {

struct Check {
  double value, error, warn;
  const char* label;
  const char* name;
};

// '<label> <value> below <bound>_<name> <threshold>'
std::string below(const Check& c, const char* bound, double threshold) {
  std::string text = c.label;
  text += ' ';
  append_4g(text, c.value);
  text += " below ";
  text += bound;
  text += '_';
  text += c.name;
  text += ' ';
  append_4g(text, threshold);
  return text;
}

}  // namespace

std::uint8_t diagnostic_level(const std::vector<std::string>& joint_names, bool saturated,
                              const double* torque_margin, double measure, double acceleration,
                              double angular, const LevelThresholds& t, std::string& message) {
  message.clear();
  if (saturated) {
    message = "saturated in water: joint(s) ";
    bool first = true;
    for (std::size_t j = 0; j < joint_names.size(); ++j) {
      if (!(torque_margin[j] <= 0.0)) continue;
      if (!first) message += ", ";
      message += joint_names[j];
      first = false;
    }
    message += " cannot hold the bias torque";
    return Error;
  }
  Check checks[3];
  int count = 0;
  checks[count++] = {measure, t.error_measure, t.warn_measure, "scaled water measure", "measure"};
  std::string summary = "scaled water measure ";
  append_4g(summary, measure);
  const Check optional[2] = {
      {acceleration, t.error_acceleration, t.warn_acceleration, "guaranteed water acceleration",
       "guaranteed_acceleration"},
      {angular, t.error_angular, t.warn_angular, "guaranteed water angular acceleration",
       "guaranteed_angular_acceleration"}};
  const char* units[2] = {" m/s^2", " rad/s^2"};
  for (int k = 0; k < 2; ++k) {
    if (std::isnan(optional[k].value)) continue;         // undefined in this task space
    checks[count++] = optional[k];
    summary += ", ";
    summary += optional[k].label;
    summary += ' ';
    append_4g(summary, optional[k].value);
    summary += units[k];
  }
  for (int k = 0; k < count; ++k) {
    if (checks[k].value < checks[k].error) {
      message = below(checks[k], "error", checks[k].error);
      return Error;
    }
  }
  for (int k = 0; k < count; ++k) {
    if (checks[k].value < checks[k].warn) {
      message = below(checks[k], "warn", checks[k].warn);
      return Warn;
    }
  }
  message = std::move(summary);
  return Ok;
}

}  // namespace uwarm_codec

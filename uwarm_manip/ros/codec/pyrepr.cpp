#include "pyrepr.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace uwarm_codec {

void append_repr(std::string& out, double value) {
  if (std::isnan(value)) {
    out += "nan";
    return;
  }
  if (std::isinf(value)) {
    out += value > 0 ? "inf" : "-inf";
    return;
  }
  if (std::signbit(value)) {
    out += '-';
    value = -value;
  }
  if (value == 0.0) {
    out += "0.0";
    return;
  }
  // shortest round-trip digits in scientific form: d[.ddd]e[+-]XX (no allocation: this runs
  // ~200 times a DiagnosticArray)
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value,
                                    std::chars_format::scientific);
  const char* end = result.ptr;
  const char* e = static_cast<const char*>(std::memchr(buffer, 'e', end - buffer));
  char digits[32];
  int count = 0;
  for (const char* p = buffer; p < e; ++p)
    if (*p != '.') digits[count++] = *p;
  int exponent = 0;                                     // value = d.ddd x 10^exponent
  std::from_chars(e + 1 + (e[1] == '+'), end, exponent);
  if (exponent >= -5 + 1 && exponent < 16) {           // Python: fixed when -4 <= exponent < 16
    if (exponent < 0) {
      out += "0.";
      out.append(static_cast<std::size_t>(-exponent - 1), '0');
      out.append(digits, static_cast<std::size_t>(count));
    } else if (count <= exponent + 1) {
      out.append(digits, static_cast<std::size_t>(count));
      out.append(static_cast<std::size_t>(exponent + 1 - count), '0');
      out += ".0";
    } else {
      out.append(digits, static_cast<std::size_t>(exponent + 1));
      out += '.';
      out.append(digits + exponent + 1, static_cast<std::size_t>(count - exponent - 1));
    }
    return;
  }
  out += digits[0];
  if (count > 1) {
    out += '.';
    out.append(digits + 1, static_cast<std::size_t>(count - 1));
  }
  out += exponent < 0 ? "e-" : "e+";
  const int magnitude = std::abs(exponent);
  if (magnitude < 10) out += '0';
  char magnitude_text[8];
  const auto written = std::to_chars(magnitude_text, magnitude_text + sizeof magnitude_text,
                                     magnitude);
  out.append(magnitude_text, written.ptr);
}

void append_json_list(std::string& out, const double* values, std::size_t count) {
  out += '[';
  for (std::size_t k = 0; k < count; ++k) {
    if (k) out += ", ";
    const double v = values[k];
    if (std::isnan(v))
      out += "NaN";
    else if (std::isinf(v))
      out += v > 0 ? "Infinity" : "-Infinity";
    else
      append_repr(out, v);
  }
  out += ']';
}

}  // namespace uwarm_codec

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
  // the text is made in `text` and appended once (this runs ~200 times a DiagnosticArray)
  char text[64];
  char* t = text;
  if (std::signbit(value)) {
    *t++ = '-';
    value = -value;
  }
  if (value == 0.0) {
    out.append(text, t);
    out += "0.0";
    return;
  }
  // shortest round-trip digits in scientific form, d[.ddd]e(+|-)XX[X]: the digits are read
  // up to the 'e' and the exponent after its sign by hand (memchr and from_chars here cost
  // more than to_chars itself)
  char buffer[64];
  const char* end = std::to_chars(buffer, buffer + sizeof buffer, value,
                                  std::chars_format::scientific).ptr;
  char digits[32];
  int count = 0;
  const char* p = buffer;
  for (; p < end && *p != 'e'; ++p)
    if (*p != '.') digits[count++] = *p;
  const bool negative_exponent = p + 1 < end && p[1] == '-';
  int exponent = 0;                                     // value = d.ddd x 10^exponent
  for (p += 2; p < end; ++p) exponent = exponent * 10 + (*p - '0');
  if (negative_exponent) exponent = -exponent;
  auto put = [&t](const char* from, int n) {
    std::memcpy(t, from, static_cast<std::size_t>(n));
    t += n;
  };
  auto zeros = [&t](int n) {
    std::memset(t, '0', static_cast<std::size_t>(n));
    t += n;
  };
  if (exponent >= -5 + 1 && exponent < 16) {           // Python: fixed when -4 <= exponent < 16
    if (exponent < 0) {
      put("0.", 2);
      zeros(-exponent - 1);
      put(digits, count);
    } else if (count <= exponent + 1) {
      put(digits, count);
      zeros(exponent + 1 - count);
      put(".0", 2);
    } else {
      put(digits, exponent + 1);
      *t++ = '.';
      put(digits + exponent + 1, count - exponent - 1);
    }
    out.append(text, t);
    return;
  }
  *t++ = digits[0];
  if (count > 1) {
    *t++ = '.';
    put(digits + 1, count - 1);
  }
  put(exponent < 0 ? "e-" : "e+", 2);
  const int magnitude = std::abs(exponent);
  if (magnitude < 10) *t++ = '0';
  t = std::to_chars(t, text + sizeof text, magnitude).ptr;
  out.append(text, t);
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

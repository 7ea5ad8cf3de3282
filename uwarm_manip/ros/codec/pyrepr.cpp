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
  // The shortest round-trip digits in scientific form, [-]d[.ddd]e(+|-)XX[X], laid out as
  // Python's repr in `text` and appended once with its length (this runs ~130 times a
  // DiagnosticArray: the layout had cost nearly as much as to_chars, through an append of an
  // iterator range and two copies of the digits).
  char sci[40];
  const char* end = std::to_chars(sci, sci + sizeof sci, value,
                                  std::chars_format::scientific).ptr;
  const char* digits = sci;
  char text[48];
  char* t = text;
  if (*digits == '-') {
    *t++ = '-';
    ++digits;
  }
  if (digits[0] == '0') {                               // zero: 0e+00
    std::memcpy(t, "0.0", 3);
    out.append(text, static_cast<std::size_t>(t + 3 - text));
    return;
  }
  // the exponent is the digits after the 'e' and its sign: 2 or 3 of them, at the end
  const char* e = end - 3;
  if (*e != '-' && *e != '+') --e;
  const int exponent = (*e == '-' ? -1 : 1) *
                       (e + 4 == end ? (e[1] - '0') * 100 + (e[2] - '0') * 10 + (e[3] - '0')
                                     : (e[1] - '0') * 10 + (e[2] - '0'));
  --e;                                                  // the 'e'
  // digits[0] and, when there are more, digits[2..e) after the point
  const int rest = e - digits > 1 ? static_cast<int>(e - digits - 2) : 0;
  const char* tail = digits + 2;
  auto put = [&t](const char* from, int n) {
    std::memcpy(t, from, static_cast<std::size_t>(n));
    t += n;
  };
  auto zeros = [&t](int n) {
    std::memset(t, '0', static_cast<std::size_t>(n));
    t += n;
  };
  if (exponent >= -4 && exponent < 16) {                // Python: fixed notation
    if (exponent < 0) {                                 // 0.000ddd
      put("0.", 2);
      zeros(-exponent - 1);
      *t++ = digits[0];
      put(tail, rest);
    } else if (rest <= exponent) {                      // ddd000.0
      *t++ = digits[0];
      put(tail, rest);
      zeros(exponent - rest);
      put(".0", 2);
    } else {                                            // ddd.ddd
      *t++ = digits[0];
      put(tail, exponent);
      *t++ = '.';
      put(tail + exponent, rest - exponent);
    }
  } else {                                              // d.ddde+XX, as to_chars has it
    put(digits, static_cast<int>(end - digits));
  }
  out.append(text, static_cast<std::size_t>(t - text));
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

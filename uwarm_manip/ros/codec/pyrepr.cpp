#include "pyrepr.hpp"

#define FMT_HEADER_ONLY
#pragma GCC diagnostic push     // GCC 12's -Warray-bounds misfires inside {fmt}'s digit writer
#pragma GCC diagnostic ignored "-Warray-bounds"
#include "fmt/compile.h"
#pragma GCC diagnostic pop

// {fmt} 9 (Debian bookworm, Ubuntu 24.04) to 12.2 (cmeel-fmt) give repr's layout for "{}"
static_assert(FMT_VERSION >= 90000, "uwarm_manip needs {fmt} 9 or newer");

#include <cmath>
#include <cstring>

namespace uwarm_codec {

void append_repr(std::string& out, double value) {
  if (std::isnan(value)) {                              // {fmt} writes -nan for a negative NaN
    out += "nan";
    return;
  }
  // {fmt}'s shortest round-trip text has repr's layout (fixed notation for decimal exponents
  // -4..15, else d.ddde+XX; 'inf', '-inf'), but for the '.0' that Python gives a whole number
  // in fixed notation ('1.0', '-0.0'; '1e+16' stays)
  char text[40];
  char* end = fmt::format_to(text, FMT_COMPILE("{}"), value);
  const char* c = text;
  while (c != end && *c != '.' && *c != 'e' && *c != 'n') ++c;     // 'n': inf
  if (c == end) {
    *end++ = '.';
    *end++ = '0';
  }
  out.append(text, static_cast<std::size_t>(end - text));
}

void append_4g(std::string& out, double value) {
  if (std::isnan(value)) {                              // Python: 'nan' whatever the sign
    out += "nan";
    return;
  }
  char text[40];                                        // {fmt}'s 'g' is C's and Python's
  out.append(text, static_cast<std::size_t>(
                       fmt::format_to(text, FMT_COMPILE("{:.4g}"), value) - text));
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

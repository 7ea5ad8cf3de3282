// Python's text of numbers, written with {fmt}: for the diagnostics values repr(float) (the
// shortest text that reads back to the same double, fixed notation for decimal exponents
// -4..15, else d.ddde+XX) and json.dumps of a list of floats ('NaN', 'Infinity',
// '-Infinity'); for the level messages and marker labels format(value, '.4g').
#pragma once

#include <string>

namespace uwarm_codec {

void append_repr(std::string& out, double value);        // repr(float(value))
void append_json_list(std::string& out, const double* values, std::size_t count);
void append_4g(std::string& out, double value);          // format(float(value), '.4g')

}  // namespace uwarm_codec

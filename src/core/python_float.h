#pragma once
// Python's repr() of a float: the shortest round-trip digits, ".0" on integral values, exponent form below 1e-4
// and from 1e16 on. JSON files (habitat's episode files are written by Python) and config messages use it.
#include <string>

namespace bn {

// Appends repr(v) as Python prints it ("0.25", "1e-05", "-0.0", "100000.0", "1.5e+16").
// Non-finite values have no JSON form: returns false and appends nothing.
bool AppendPythonFloat(std::string* out, double v);

}  // namespace bn

#include "src/core/python_float.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string_view>

namespace bn {

bool AppendPythonFloat(std::string* out, double v) {
  if (!std::isfinite(v)) return false;
  // Shortest round-trip digits in scientific form, e.g. "9.8217e-01"; then laid out the way Python's
  // float_repr_style 'short' does: fixed notation when -4 <= exponent < 16, else d.ddde+XX.
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::scientific);
  std::string_view sci(buf, static_cast<size_t>(res.ptr - buf));
  bool negative = false;
  if (!sci.empty() && sci[0] == '-') {
    negative = true;
    sci.remove_prefix(1);
  }
  const size_t e_pos = sci.find('e');
  std::string digits;
  for (size_t i = 0; i < e_pos; ++i) {
    if (sci[i] != '.') digits.push_back(sci[i]);
  }
  const int exponent = std::atoi(std::string(sci.substr(e_pos + 1)).c_str());
  if (negative) out->push_back('-');
  const int n = static_cast<int>(digits.size());
  if (exponent >= -4 && exponent < 16) {
    if (exponent >= 0) {
      const int int_digits = exponent + 1;
      if (n <= int_digits) {
        out->append(digits);
        out->append(static_cast<size_t>(int_digits - n), '0');
        out->append(".0");
      } else {
        out->append(digits, 0, static_cast<size_t>(int_digits));
        out->push_back('.');
        out->append(digits, static_cast<size_t>(int_digits), std::string::npos);
      }
    } else {
      out->append("0.");
      out->append(static_cast<size_t>(-exponent - 1), '0');
      out->append(digits);
    }
  } else {
    out->push_back(digits[0]);
    if (n > 1) {
      out->push_back('.');
      out->append(digits, 1, std::string::npos);
    }
    char ebuf[16];
    std::snprintf(ebuf, sizeof(ebuf), "e%c%02d", exponent < 0 ? '-' : '+', std::abs(exponent));
    out->append(ebuf);
  }
  return true;
}

}  // namespace bn

#include "core/validation.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace ph {

std::string format_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[40];
  if (x == std::floor(x) && std::abs(x) < 1e15) {  // integers as integers: 1000000, not 1e+06
    std::snprintf(buf, sizeof buf, "%.0f", x);
    return buf;
  }
  for (int prec = 1; prec <= 17; ++prec) {  // shortest form that reads back exactly
    std::snprintf(buf, sizeof buf, "%.*g", prec, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

std::string format_rounded(double x, int digits) {
  if (!std::isfinite(x)) return format_number(x);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return format_number(std::strtod(buf, nullptr));
}

std::string format_vec(const Vec3& v) {
  return "[" + format_number(v.x()) + ", " + format_number(v.y()) + ", " + format_number(v.z()) + "]";
}

}  // namespace ph

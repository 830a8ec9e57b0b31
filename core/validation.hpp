#pragma once
// Text for error messages: numbers and vectors as a user typed them (shortest round-trip form).
#include <string>

#include "core/quaternion.hpp"

namespace ph {

std::string format_number(double x);  // "0.25", "nan", "inf"
// A computed value for a message, to `digits` significant digits: 0.107, not 0.10700000000000001.
std::string format_rounded(double x, int digits = 10);
std::string format_vec(const Vec3& v);  // "[0, 0, 1]"

}  // namespace ph

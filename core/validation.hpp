#pragma once
// Text for error messages: numbers and vectors as a user typed them (shortest round-trip form).
#include <string>

#include "core/quaternion.hpp"

namespace ph {

std::string format_number(double x);  // "0.25", "nan", "inf"
std::string format_vec(const Vec3& v);  // "[0, 0, 1]"

}  // namespace ph

#include "core/quaternion.hpp"

#include <cmath>

namespace ph {

double norm(const Quat& a) { return std::sqrt(norm2(a)); }

Quat phase(double phi) { return {std::cos(phi), std::sin(phi), 0.0, 0.0}; }

Quat star_sqrt(const Vec3& c) {
  const double n = c.stableNorm();  // |c| without overflow or underflow of the squares
  if (n == 0.0) return {};
  if (n < 1e-150 || n > 1e150) {  // rescale so that the squares below stay representable
    const Quat a = star_sqrt(c / n);
    return std::sqrt(n) * a;
  }
  // u = |c| (c^ + i) = (|c| + c_x, c_y, c_z). For c_x < 0, |c| + c_x = (c_y^2 + c_z^2) / (|c| - c_x)
  // avoids the cancellation that would otherwise turn the direction of u into noise near c^ = -i.
  const double yz2 = c.y() * c.y() + c.z() * c.z();
  const double ux = c.x() >= 0.0 ? n + c.x() : yz2 / (n - c.x());
  const double un = std::sqrt(ux * ux + yz2);
  if (un == 0.0) return {0.0, 0.0, 0.0, std::sqrt(n)};  // c = -|c| i: k i k* = -i
  const double s = std::sqrt(n) / un;
  return {0.0, s * ux, s * c.y(), s * c.z()};
}

}  // namespace ph

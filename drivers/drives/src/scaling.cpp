#include "stewart/drives/scaling.hpp"

#include <cmath>
#include <numbers>

namespace stewart::drives {

double DriveScaling::newtons_per_permille() const noexcept {
  return 2.0 * std::numbers::pi * efficiency / lead * rated_torque / 1000.0;
}

std::int16_t DriveScaling::force_to_permille(double force) const noexcept {
  if (!std::isfinite(force)) return 0;
  const double p = force / newtons_per_permille();
  const double lim = max_torque_permille;
  const double s = p > lim ? lim : (p < -lim ? -lim : p);
  return static_cast<std::int16_t>(std::lround(s));
}

double DriveScaling::permille_to_force(std::int32_t permille) const noexcept {
  return static_cast<double>(permille) * newtons_per_permille();
}

std::int32_t DriveScaling::metres_to_counts(double metres) const noexcept {
  const double c = std::round((metres - zero_offset) * counts_per_metre);
  if (!(c > -2147483648.0)) return INT32_MIN;
  if (!(c < 2147483647.0)) return INT32_MAX;
  return static_cast<std::int32_t>(c);
}

}  // namespace stewart::drives

#include "stewart/canopen/scaling.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace stewart::canopen {

namespace {

std::int32_t saturate_i32(double x) noexcept {
  if (!std::isfinite(x)) return 0;
  const double r = std::round(x);
  if (r >= static_cast<double>(std::numeric_limits<std::int32_t>::max())) return std::numeric_limits<std::int32_t>::max();
  if (r <= static_cast<double>(std::numeric_limits<std::int32_t>::min())) return std::numeric_limits<std::int32_t>::min();
  return static_cast<std::int32_t>(r);
}

}  // namespace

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
  return saturate_i32((metres - zero_offset) * counts_per_metre);
}

std::int32_t DriveScaling::mps_to_count_rate(double mps) const noexcept { return saturate_i32(mps * counts_per_metre); }

}  // namespace stewart::canopen

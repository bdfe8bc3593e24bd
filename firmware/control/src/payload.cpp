// Online payload identification (see payload.hpp).
#include "stewart/control/payload.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

namespace stewart::control {

namespace {
// The prior's weight: a thousandth of what half a second of the platform held
// against gravity gives the mass, for the mass and the horizontal first
// moment (whose columns are of the same order: g times the inverse of a
// lever of about a metre). Against the data of any excited direction it is
// noise. The height of the centre of mass is held where the configuration
// puts it: only a tilted platform sees it, and weakly (sin of the tilt), so
// the samples of a platform sagging under a load it does not yet carry --
// whose motion is not the reference's -- would move it by decimetres (a
// 0.3 m forward COM at 250-500 Hz with two or three cycles of delay: 5-20 cm
// by the end of ENGAGING).
constexpr double kPriorFraction = 1e-3;
constexpr double kHeightPriorFraction = 1e6;

Vec3 clamp_about(const Vec3& x, const Vec3& centre, double half_width) noexcept {
  return x.cwiseMax((centre.array() - half_width).matrix()).cwiseMin((centre.array() + half_width).matrix());
}
}  // namespace

PayloadEstimator::PayloadEstimator(const PayloadEstimatorOptions& o) noexcept
    : opt_(o),
      estimate_mass_(o.nominal),
      estimate_com_(o.nominal_com),
      fed_mass_(o.nominal),
      fed_com_(o.nominal_com) {
  prior_.diagonal().setConstant(kPriorFraction * o.excitation);
  prior_(3, 3) = kHeightPriorFraction * o.excitation;
}

void PayloadEstimator::restart() noexcept { restart(fed_mass_, fed_com_); }

void PayloadEstimator::restart(double mass, const Vec3& com) noexcept {
  information_.setZero();
  moment_.setZero();
  estimate_mass_ = opt_.nominal;
  estimate_com_ = opt_.nominal_com;
  accel_peak_ = opt_.accel_gate + 1.0;  // a window of quiet before the first sample counts
  fed_mass_ = std::isfinite(mass) ? std::clamp(mass, opt_.min, opt_.max) : opt_.nominal;
  fed_com_ = com.allFinite() ? clamp_about(com, opt_.nominal_com, opt_.com_max) : opt_.nominal_com;
}

void PayloadEstimator::update(const LegVec& residual, const Mat64& Y, const LegVec& qdd_ref, double dt) noexcept {
  if (!adapts() || !(dt > 0.0)) return;
  const double decay = opt_.accel_window > 0.0 ? std::max(0.0, 1.0 - dt / opt_.accel_window) : 0.0;
  const double acc = qdd_ref.cwiseAbs().maxCoeff();
  accel_peak_ = std::isfinite(acc) ? std::max(acc, decay * accel_peak_) : opt_.accel_gate + 1.0;
  if (!(accel_peak_ < opt_.accel_gate) || !residual.allFinite() || !Y.allFinite()) return;
  // Parameters [Δm; Δh_x; Δh_y; δ] with Δh_z = Δm c0_z + δ: a change of mass
  // at the configured height moves h_z with it, and the prior holds δ, not
  // Δh_z, at zero (so the height stays c0_z whatever the mass).
  Mat64 Yt = Y;
  Yt.col(0) += opt_.nominal_com.z() * Y.col(3);
  const double lambda = std::exp(-dt / opt_.forgetting_time);
  information_ = lambda * information_ + (Yt.transpose() * Yt) * dt;
  moment_ = lambda * moment_ + (Yt.transpose() * residual) * dt;
  const Vec4 d = (information_ + prior_).ldlt().solve(moment_);
  if (!d.allFinite()) return;
  const double m0 = opt_.nominal;
  const double mass = std::clamp(m0 + d[0], opt_.min, opt_.max);
  Vec3 com;
  com.x() = (m0 * opt_.nominal_com.x() + d[1]) / mass;
  com.y() = (m0 * opt_.nominal_com.y() + d[2]) / mass;
  com.z() = opt_.nominal_com.z() + d[3] / mass;
  estimate_mass_ = mass;
  estimate_com_ = clamp_about(com, opt_.nominal_com, opt_.com_max);
}

PayloadEstimator::Vec4 PayloadEstimator::fed_delta() const noexcept {
  Vec4 d = Vec4::Zero();
  if (!adapts()) return d;
  d[0] = fed_mass_ - opt_.nominal;
  d.tail<3>() = fed_mass_ * fed_com_ - opt_.nominal * opt_.nominal_com;
  return d;
}

void PayloadEstimator::advance(double dt) noexcept {
  if (!adapts() || !excited() || !(dt > 0.0)) return;
  const double a = opt_.handover_time > 0.0 ? 1.0 - std::exp(-dt / opt_.handover_time) : 1.0;
  fed_mass_ += a * (estimate_mass_ - fed_mass_);
  fed_com_ += a * (estimate_com_ - fed_com_);
}

}  // namespace stewart::control

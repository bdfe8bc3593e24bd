// Online payload identification (see payload.hpp).
#include "stewart/control/payload.hpp"

#include <algorithm>
#include <cmath>

namespace stewart::control {

PayloadEstimator::PayloadEstimator(const PayloadEstimatorOptions& o) noexcept : opt_(o), fed_(o.nominal) {}

void PayloadEstimator::restart(double fed_forward) noexcept {
  theta_ = 0.0;
  information_ = 0.0;
  accel_peak_ = opt_.accel_gate + 1.0;  // a window of quiet before the first sample counts
  fed_ = std::isfinite(fed_forward) ? std::clamp(fed_forward, opt_.min, opt_.max) : opt_.nominal;
}

void PayloadEstimator::update(const LegVec& residual, const LegVec& column, const LegVec& qdd_ref, double dt) noexcept {
  if (!adapts() || !(dt > 0.0)) return;
  const double decay = opt_.accel_window > 0.0 ? std::max(0.0, 1.0 - dt / opt_.accel_window) : 0.0;
  const double acc = qdd_ref.cwiseAbs().maxCoeff();
  accel_peak_ = std::isfinite(acc) ? std::max(acc, decay * accel_peak_) : opt_.accel_gate + 1.0;
  if (!(accel_peak_ < opt_.accel_gate) || !residual.allFinite() || !column.allFinite()) return;
  const double yy = column.squaredNorm();
  const double info = std::exp(-dt / opt_.forgetting_time) * information_ + yy * dt;
  if (!(info > 0.0)) return;
  const double theta = theta_ + column.dot(residual - column * theta_) * dt / info;
  information_ = info;
  theta_ = std::clamp(theta, opt_.min - opt_.nominal, opt_.max - opt_.nominal);
}

void PayloadEstimator::advance(double dt) noexcept {
  if (!adapts() || !excited() || !(dt > 0.0)) return;
  const double a = opt_.handover_time > 0.0 ? 1.0 - std::exp(-dt / opt_.handover_time) : 1.0;
  fed_ += a * (estimate() - fed_);
}

}  // namespace stewart::control

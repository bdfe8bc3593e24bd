// The checks every control law shares: finite inputs, clamped dt, finite
// output, zero force on a fault.
#include "stewart/control/controller.hpp"

#include <cmath>
#include <cstdio>

namespace stewart::control {
namespace {

// Index of the first non-finite entry, or -1.
int first_non_finite(const LegVec& v) noexcept {
  for (int i = 0; i < kLegs; ++i) {
    if (!std::isfinite(v[i])) return i;
  }
  return -1;
}

bool all_finite(const PlatformContext& c) noexcept {
  return c.position.allFinite() && c.rotation.allFinite() && c.twist.allFinite() &&
         c.twist_ref.allFinite() && c.twist_dot_ref.allFinite();
}

ControlOutput fault(ControlStatus s, int leg) noexcept {
  ControlOutput out;
  out.force.setZero();
  out.status = s;
  out.leg = static_cast<std::int8_t>(leg);
  return out;
}

}  // namespace

const char* to_string(ControlStatus s) noexcept {
  switch (s) {
    case ControlStatus::kOk: return "ok";
    case ControlStatus::kDtClamped: return "dt clamped";
    case ControlStatus::kSaturated: return "force saturated";
    case ControlStatus::kFaultNonFiniteInput: return "fault: non-finite input";
    case ControlStatus::kFaultMissingContext: return "fault: missing platform context";
    case ControlStatus::kFaultNonFiniteOutput: return "fault: non-finite output";
    case ControlStatus::kFaultInvalidReference: return "fault: invalid reference";
  }
  return "unknown";
}

std::string to_string(const GainIssue& issue) {
  char value[64];
  std::snprintf(value, sizeof value, "%.17g", issue.value);
  return issue.key + " = " + value + ": " + issue.accepted;
}

ControlOutput Controller::step(const LegMeasurement& m, const LegReference& ref, double dt) noexcept {
  return run(m, ref, nullptr, dt);
}

ControlOutput Controller::step(const LegMeasurement& m, const LegReference& ref,
                               const PlatformContext& ctx, double dt) noexcept {
  return run(m, ref, &ctx, dt);
}

ControlOutput Controller::run(const LegMeasurement& m, const LegReference& ref,
                              const PlatformContext* ctx, double dt) noexcept {
  for (const LegVec* v : {&m.q, &m.qd, &ref.q, &ref.qd, &ref.qdd, &ref.force}) {
    const int leg = first_non_finite(*v);
    if (leg >= 0) return fault(ControlStatus::kFaultNonFiniteInput, leg);
  }
  if (!std::isfinite(dt) || (ctx != nullptr && !all_finite(*ctx))) {
    return fault(ControlStatus::kFaultNonFiniteInput, -1);
  }
  if (ctx == nullptr && requires_platform_context()) {
    return fault(ControlStatus::kFaultMissingContext, -1);
  }

  bool clamped = false;
  if (dt <= 0.0) {
    dt = 0.0;
    clamped = true;
  } else if (dt > kMaxDt) {
    dt = kMaxDt;
    clamped = true;
  }

  ControlOutput out;
  const ControlStatus s = compute(m, ref, ctx, dt, out.force);
  if (is_fault(s)) return fault(s, -1);
  // Last guard: the laws check their own results, this catches what they miss.
  const int bad = first_non_finite(out.force);
  if (bad >= 0) return fault(ControlStatus::kFaultNonFiniteOutput, bad);
  out.status = (s == ControlStatus::kOk && clamped) ? ControlStatus::kDtClamped : s;
  return out;
}

}  // namespace stewart::control

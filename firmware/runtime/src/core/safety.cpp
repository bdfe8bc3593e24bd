// The safety inputs' debounced states (see safety.hpp).
#include "stewart/runtime/safety.hpp"

namespace stewart::runtime {

const char* to_string(SafetyRole r) noexcept {
  switch (r) {
    case SafetyRole::kEstopChain: return "estop_chain";
    case SafetyRole::kInterlock: return "interlock";
    case SafetyRole::kEnableKey: return "enable_key";
    case SafetyRole::kLimit: return "limit";
    case SafetyRole::kPower: return "power";
  }
  return "?";
}

const char* to_string(OutputRole r) noexcept {
  switch (r) {
    case OutputRole::kMotionActive: return "motion_active";
    case OutputRole::kFault: return "fault";
    case OutputRole::kReady: return "ready";
  }
  return "?";
}

std::vector<hal::DigitalSource> SafetyConfig::input_sources() const {
  std::vector<hal::DigitalSource> v;
  for (const SafetyInput& i : inputs) v.push_back(i.source);
  return v;
}

std::vector<hal::DigitalSource> SafetyConfig::output_sources() const {
  std::vector<hal::DigitalSource> v;
  for (const SafetyOutput& o : outputs) v.push_back(o.source);
  return v;
}

SafetyMonitor::SafetyMonitor(const SafetyConfig& cfg)
    : n_(static_cast<int>(cfg.inputs.size() < kMaxSafetyInputs ? cfg.inputs.size() : kMaxSafetyInputs)),
      timeout_ns_(static_cast<std::int64_t>(cfg.input_timeout * 1e9)) {
  all_ = n_ >= 32 ? 0xFFFFFFFFu : ((1u << n_) - 1u);
  for (int i = 0; i < n_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const SafetyInput& in = cfg.inputs[k];
    role_[k] = in.role;
    healthy_high_[k] = in.healthy_high;
    debounce_ns_[k] = static_cast<std::int64_t>(in.debounce * 1e9);
    leg_[k] = in.leg;
    side_[k] = in.side;
  }
}

void SafetyMonitor::update(std::span<const hal::InputLevel> levels, std::int64_t now_ns) noexcept {
  opened_ = 0;
  unknown_ = 0;
  for (int i = 0; i < n_ && static_cast<std::size_t>(i) < levels.size(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const hal::InputLevel& l = levels[k];
    const bool confirmed = l.known && now_ns - l.stamp_ns <= timeout_ns_;
    if (!confirmed) unknown_ |= 1u << i;
    const bool raw = confirmed && l.high == healthy_high_[k];
    const bool now_closed = closed(i);
    if (confirmed && (heard_ & (1u << i)) == 0) {
      // A line's first reading stands (at start, or when its source is
      // heard for the first time, e.g. a drive that booted late): nothing has
      // changed yet to debounce. An input open then is open (engage is
      // refused), never "opening"; one closed then is closed at once.
      heard_ |= 1u << i;
      pending_[k] = false;
      if (raw) closed_ |= 1u << i;
      else closed_ &= ~(1u << i);
      continue;
    }
    if (raw == now_closed) {
      pending_[k] = false;
      continue;
    }
    if (!pending_[k]) {
      pending_[k] = true;
      pending_since_[k] = now_ns;
    }
    if (now_ns - pending_since_[k] >= debounce_ns_[k]) {
      pending_[k] = false;
      if (raw) {
        closed_ |= 1u << i;
      } else {
        closed_ &= ~(1u << i);
        opened_ |= 1u << i;
      }
    }
  }
}

int SafetyMonitor::first_open_heard(SafetyRole r) const noexcept {
  for (int i = 0; i < n_; ++i)
    if (role_[static_cast<std::size_t>(i)] == r && !closed(i) && (heard_ & (1u << i)) != 0) return i;
  return -1;
}

int SafetyMonitor::first_open(SafetyRole r) const noexcept {
  for (int i = 0; i < n_; ++i)
    if (role_[static_cast<std::size_t>(i)] == r && !closed(i)) return i;
  return -1;
}

}  // namespace stewart::runtime

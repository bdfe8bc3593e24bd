// The trace form and the contract check (see contract.hpp).
#include "contract.hpp"

#include <cmath>
#include <cstdio>
#include <limits>


namespace stewart::test {

const char* to_string(Intent i) noexcept {
  switch (i) {
    case Intent::kDisable: return "disable";
    case Intent::kEnable: return "enable";
    case Intent::kQuickStop: return "quick-stop";
    case Intent::kFaultReset: return "fault-reset";
  }
  return "?";
}

std::string describe(const std::vector<Intent>& sequence) {
  std::string s;
  for (const Intent i : sequence) s += (s.empty() ? "" : " > ") + std::string(to_string(i));
  return s;
}

ContractReport check_contract(const DriveTrace& trace) {
  ContractReport r;
  r.min_abs_force = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < trace.cycle.size(); ++k) {
    for (int i = 0; i < kLegs; ++i) {
      const Received& x = trace.cycle[k][static_cast<std::size_t>(i)];
      auto& seq = r.sequence[static_cast<std::size_t>(i)];
      if (seq.empty() || seq.back() != x.intent) seq.push_back(x.intent);
      if (!x.enabled || x.intent != Intent::kEnable) continue;
      ++r.torque_cycles;
      r.min_abs_force = std::min(r.min_abs_force, std::abs(x.force));
      const char* what = !x.fresh ? "got no command for this cycle (it went on with the last one)"
                         : !(std::abs(x.force) > 0.0) ? "was commanded zero force"
                                                       : nullptr;
      if (what == nullptr) continue;
      if (r.violations.size() < ContractReport::kMaxViolations) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "t=%.3f s (cycle %zu): leg %d, enabled and in torque, %s", trace.t[k], k, i + 1, what);
        r.violations.emplace_back(buf);
      }
      ++r.violation_count;
    }
  }
  if (r.torque_cycles == 0) r.min_abs_force = 0.0;
  return r;
}

}  // namespace stewart::test

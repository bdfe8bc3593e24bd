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

// A force of zero while a drive runs in torque is the loop saying nothing,
// unless the force is crossing zero: a run of at most kCrossing zero cycles
// between forces of opposite sign (on CAN a force under half a permille of
// the rated torque, a few newtons, is sent as 0).
ContractReport check_contract(const DriveTrace& trace) {
  constexpr std::size_t kCrossing = 2;
  ContractReport r;
  r.min_abs_force = std::numeric_limits<double>::infinity();
  auto report = [&](std::size_t k, int leg, const char* what) {
    if (r.violations.size() < ContractReport::kMaxViolations) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "t=%.3f s (cycle %zu): leg %d, enabled and in torque, %s", trace.t[k], k, leg + 1, what);
      r.violations.emplace_back(buf);
    }
    ++r.violation_count;
  };
  for (int i = 0; i < kLegs; ++i) {
    const auto li = static_cast<std::size_t>(i);
    auto& seq = r.sequence[li];
    double before = 0.0;       // the last nonzero force in torque (0: none yet)
    std::size_t run_start = 0;  // the first cycle of the current run of zeros
    std::size_t run = 0;
    auto close_run = [&](double after, std::size_t k_end) {
      if (run == 0) return;
      const bool crossing = run <= kCrossing && before != 0.0 && after != 0.0 && (before > 0.0) != (after > 0.0);
      if (!crossing)
        for (std::size_t j = run_start; j < run_start + run && j < k_end; ++j) report(j, i, "was commanded zero force");
      run = 0;
    };
    for (std::size_t k = 0; k < trace.cycle.size(); ++k) {
      const Received& x = trace.cycle[k][li];
      if (seq.empty() || seq.back() != x.intent) seq.push_back(x.intent);
      if (!x.enabled || x.intent != Intent::kEnable) {
        close_run(0.0, trace.cycle.size());
        before = 0.0;
        continue;
      }
      ++r.torque_cycles;
      r.min_abs_force = std::min(r.min_abs_force, std::abs(x.force));
      if (!x.fresh) report(k, i, "got no command for this cycle (it went on with the last one)");
      if (x.force == 0.0) {
        if (run++ == 0) run_start = k;
        continue;
      }
      close_run(x.force, trace.cycle.size());
      before = x.force;
    }
    close_run(0.0, trace.cycle.size());
  }
  if (r.torque_cycles == 0) r.min_abs_force = 0.0;
  return r;
}

}  // namespace stewart::test

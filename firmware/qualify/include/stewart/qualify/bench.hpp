// One host session on the simulated plant, as an operator's qualification
// runs it: stewartd's runtime and host reference (the same HostReference
// the host interface feeds, here on the simulated clock), a host sending
// setpoints with velocities at its rate (60 Hz), engage, the test signal
// about neutral, park. Every cycle is recorded: the measured pose (forward
// kinematics of the measured legs), the limiter's output, the host's input
// at that instant, the legs' forces. The watchdogs stay as configured.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "stewart/daemon/daemon_config.hpp"
#include "stewart/model/platform.hpp"

namespace stewart::qualify {

// What the host sends: an offset about neutral and its rate at time t of
// the signal (0 at its start); zero before and after.
class HostSignal {
 public:
  virtual ~HostSignal() = default;
  virtual double duration() const = 0;
  virtual void at(double t, Vec6& offset, Vec6& rate) const = 0;
};

struct BenchSample {
  double t = 0.0;        // since the signal started [s]
  std::uint8_t state = 0;
  Vec6 pose, pose_ref, host;  // measured, the limiter's output, the host's input (absolute)
  std::array<double, 6> tau{};
};

struct BenchResult {
  std::vector<BenchSample> samples;  // from the signal's start to its end + the tail
  std::string fault;                 // the first fault latched, "" if none
  bool engaged = false, parked = false;
};

struct BenchOptions {
  double host_rate_hz = 60.0;
  // Setpoints with velocities (our protocol); without (the Moog and output-
  // string hosts' frames: played linearly, extrapolated on their slope).
  bool send_velocity = true;
  double settle = 0.5;  // [s] engaged at neutral before the signal, and after it
  double max_seconds = 3600.0;
};

BenchResult run_host_session(const daemon::DaemonConfig& cfg, const HostSignal& signal, const BenchOptions& opt = {});

}  // namespace stewart::qualify

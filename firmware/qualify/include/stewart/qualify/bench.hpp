// One host session on the simulated plant, as an operator's qualification
// runs it: stewartd's runtime and host reference (the same HostReference
// the host interface feeds, here on the simulated clock), a host sending
// setpoints with velocities at its rate (60 Hz), engage, the test signal
// about neutral, park. Every cycle is recorded: the measured pose (forward
// kinematics of the measured legs), the limiter's output, the host's input
// at that instant, the legs' forces. The watchdogs stay as configured.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "stewart/daemon/daemon_config.hpp"
#include "stewart/hal/actuators.hpp"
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
  LegVec friction_estimate = LegVec::Zero();  // [N] fed forward at the end ([controller] friction_*)
};

struct BenchOptions {
  double host_rate_hz = 60.0;
  // Setpoints with velocities (our protocol); without (the Moog and output-
  // string hosts' frames: played linearly, extrapolated on their slope).
  bool send_velocity = true;
  double settle = 0.5;  // [s] engaged at neutral before the signal, and after it
  double max_seconds = 3600.0;
};

// What a session runs on other than the simulated plant in this process:
// the actuators and the loop's clock of a backend (stewartd's CAN backend:
// the master and six drives), made fresh for each session (booted, then
// closed, disabling the drives, when it ends).
class BenchBackend {
 public:
  virtual ~BenchBackend() = default;
  virtual hal::Actuators& actuators() noexcept = 0;
  virtual hal::Clock& clock() noexcept = 0;
};
// Makes one; on failure returns nullptr with the reason in `error`.
using BenchBackendFactory = std::function<std::unique_ptr<BenchBackend>(const daemon::DaemonConfig&, std::string& error)>;

// The largest offset from neutral a session's signal may command: each
// signal is checked before anything is enabled (sampled every 1 ms over its
// duration) and refused above it. The defaults admit every test of
// qualify.hpp and nothing much larger: on real drives the qualification
// stays within a few centimetres and degrees of the engaged neutral pose.
struct OffsetLimit {
  double translation_m = 0.03;
  double rotation_rad = 0.035;  // 2 deg
};

// Runs one session on the simulated plant (backend == nullptr) or on what
// the factory makes. A signal beyond `limit` (or outside [limits]'s pose
// box about neutral) is refused: BenchResult::fault says why, nothing ran.
BenchResult run_host_session(const daemon::DaemonConfig& cfg, const HostSignal& signal, const BenchOptions& opt = {},
                             const BenchBackendFactory* backend = nullptr, const OffsetLimit& limit = {});

}  // namespace stewart::qualify

// stewartd's CAN backend: the CANopen master and its six CiA 402 drives
// (drivers/drives) as the HAL, on the buses [can] names, and the clock the
// loop runs on with it. Built after the configuration was validated and
// before any thread starts; building it boots the drives (NMT, SDO checks and
// PDO configuration), so a drive that does not answer stops the start here,
// named in the message, and nothing moves.
#pragma once

#include <memory>
#include <string>

#include "stewart/hal/digital_io.hpp"

#include "stewart/hal/actuators.hpp"
#include "stewart/daemon/daemon_config.hpp"
#include "stewart/drives/can_actuators.hpp"

namespace stewartd {

class CanBackend {
 public:
  virtual ~CanBackend() = default;
  virtual stewart::hal::Actuators& actuators() noexcept = 0;
  virtual stewart::hal::Clock& clock() noexcept = 0;
  // One line for the exit summary (bus counters, lost frames, EMCYs), or "".
  virtual std::string summary() const = 0;
  // Booted for homing (stewartd --home): homing starts in every enabled drive while on.
  virtual void start_homing(bool on) noexcept = 0;
  // The drives' digital inputs and the CiA 401 modules' lines ([safety]), or
  // null where this build's master serves none.
  virtual stewart::hal::DigitalIo* digital_io() noexcept { return nullptr; }
};

struct CanBackendResult {
  std::unique_ptr<CanBackend> backend;
  int exit_code = 0;    // when !backend: 2 the configuration cannot run, 1 the drives or buses failed
  std::string error;    // when !backend: the whole message, naming the bus / drive
};

// Whether every bus of [can] buses can only carry simulated drives (the
// user-space bus udp:PATH, or a vcan): lockstep is possible, and nothing
// real moves.
bool simulated_buses(const stewart::daemon::DaemonConfig& cfg);

// speed: stewartd's --speed ("max" or "1").
// homing: booted for stewartd --home (CiA 402 mode 6, the homing objects
// written) instead of for control (mode 10); nullptr for a normal start.
CanBackendResult make_can_backend(const stewart::daemon::DaemonConfig& cfg, const std::string& speed,
                                  const stewart::drives::HomingOptions* homing = nullptr);

}  // namespace stewartd

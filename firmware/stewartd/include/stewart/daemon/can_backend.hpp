// stewartd's CAN backend: the CANopen master and its six CiA 402 drives
// (drivers/drives) as the HAL, on the buses [can] names, and the clock the
// loop runs on with it. Built after the configuration was validated and
// before any thread starts; building it boots the drives (NMT, SDO checks and
// PDO configuration), so a drive that does not answer stops the start here,
// named in the message, and nothing moves.
#pragma once

#include <memory>
#include <span>
#include <string>

#include "stewart/hal/digital_io.hpp"

#include "stewart/hal/actuators.hpp"
#include "stewart/hal/digital_io.hpp"
#include "stewart/daemon/daemon_config.hpp"
#include "stewart/drives/can_actuators.hpp"

namespace stewartd {

class CanBackend {
 public:
  virtual ~CanBackend() = default;
  virtual stewart::hal::Actuators& actuators() noexcept = 0;
  virtual stewart::hal::Clock& clock() noexcept = 0;
  // The safety lines make_can_backend() was given (CanLines), as configured
  // and booted: read_inputs()/write_outputs() on the cyclic path.
  virtual stewart::hal::DigitalIo& digital_io() noexcept = 0;
  // One line for the exit summary (bus counters, lost frames, EMCYs), or "".
  virtual std::string summary() const = 0;
  // Booted for homing (stewartd --home): homing starts in every enabled drive while on.
  virtual void start_homing(bool on) noexcept = 0;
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

// The safety lines the CAN backend serves, in the runtime's order (the
// indices of read_inputs()/write_outputs()): a drive's 0x60FD bits and CiA
// 401 module lines; a GPIO line is refused (it is not the master's). The
// spans need to live only during make_can_backend().
struct CanLines {
  std::span<const stewart::hal::DigitalSource> inputs, outputs;
};

// speed: stewartd's --speed ("max" or "1").
// homing: booted for stewartd --home (CiA 402 mode 6, the homing objects
// written) instead of for control (mode 10); nullptr for a normal start.
// lines: checked before anything is opened (exit code 2, the line named),
// counted in the bus load, let through the receive filters, then mapped
// and booted with the drives (docs/can-backend.md, "Safety lines").
CanBackendResult make_can_backend(const stewart::daemon::DaemonConfig& cfg, const std::string& speed,
                                  const stewart::drives::HomingOptions* homing = nullptr, const CanLines& lines = {});

}  // namespace stewartd

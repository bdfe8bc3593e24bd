// stewartctl --protocol string: stewartctl as a hobby motion host (SimTools,
// FlyPT Mover, SimHub) that sends the output string of [host.string]: one
// frame per tick of a trajectory, each axis the value of its DOF about
// neutral (or its leg's length) between the axis's min and max, over UDP to
// [host.string] port or written to a serial port (--device). Such hosts send
// no commands: stewartd engages on the first frame (engage = "first-frame")
// or on an operator's command (--protocol stewart command engage).
//   stream TRAJ   frames of a trajectory at --rate (60 Hz), the last pose
//                 held --hold-end seconds
#pragma once

#include <cstdint>
#include <string>

#include "stewart/daemon/daemon_config.hpp"

namespace stewartctl {

struct StringRequest {
  std::string trajectory;
  std::string device;  // "" = UDP
  double rate = 60.0;
  double hold_start = 0.0, hold_end = 0.5;  // [s] the first / last pose held
};

// Exit code: 0 done, 1 it could not send, 2 usage or configuration.
int run_string(const stewart::daemon::DaemonConfig& cfg, std::uint32_t ip, std::uint16_t port, const StringRequest& r,
               volatile int& interrupted);

}  // namespace stewartctl

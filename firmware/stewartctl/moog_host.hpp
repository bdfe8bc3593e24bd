// stewartctl --protocol moog: stewartctl as a host of a Moog 6DOF2000E (or of
// stewartd with [host] protocol = "moog"): 32-byte command datagrams, one
// 40-byte status datagram back for each (stewart/host/moog.hpp).
//   command NAME       engage (ENGAGE), park (PARK), reset (RESET), stop
//                      (DISABLE), inhibit (INHIBIT), resume (START)
//   status [--follow]  the machine state, fault word and DOF feedback
//   stream TRAJ        DOF-mode NEW_POSITION frames of a trajectory about
//                      neutral at --rate (60 Hz, the base's), with --engage and
//                      --park-at-end waiting on the machine state
//   mda NAME           MDA-mode frames of a synthetic manoeuvre (braking, turn,
//                      runway: stewart/cueing/manoeuvres.hpp) at --rate, engaged
//                      first, parked after
#pragma once

#include <cstdint>
#include <string>

#include "stewart/daemon/daemon_config.hpp"

namespace stewartctl {

struct MoogRequest {
  std::string what;   // "command", "status", "stream", "mda"
  std::string name;   // the command, trajectory or manoeuvre
  double rate = 60.0;
  bool engage = false, park_at_end = false, follow = false;
  double wait_timeout = 30.0;  // [s]
  double hold_end = 1.0;       // [s]
};

// Exit code: 0 done, 1 the base did not do what was asked (or did not answer), 2 usage.
int run_moog(const stewart::daemon::DaemonConfig& cfg, std::uint32_t ip, std::uint16_t port, const MoogRequest& r,
             volatile int& interrupted);

}  // namespace stewartctl

// What stewartctl streams, for every protocol: "paper" (the paper's
// trajectory), "demo" (the MATLAB demo's sinusoid, scaled 0.8) or a CSV file
// t,X,Y,Z,alpha,beta,gamma checked against the [limits] pose box, as
// stewartd would.
#pragma once

#include <memory>
#include <string>

#include "stewart/daemon/daemon_config.hpp"
#include "stewart/trajectory/trajectory.hpp"

namespace stewartctl {

// nullptr after printing why (a CSV file's errors) to stderr.
std::unique_ptr<stewart::trajectory::Trajectory> load_host_trajectory(const stewart::daemon::DaemonConfig& cfg,
                                                                       const std::string& name);

}  // namespace stewartctl

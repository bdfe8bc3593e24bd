// The host interface's configuration ([host] in stewartd.toml): the UDP
// setpoint/command socket, authentication, telemetry. Plain values; read and
// checked by src/config/host_config.cpp, used by firmware/host.
#pragma once

namespace stewart::runtime {

struct HostConfig {
  bool enable = false;  // listen for a host; the reference comes from its setpoints
  // Filled in by the host-interface work (issue 6).
};

}  // namespace stewart::runtime

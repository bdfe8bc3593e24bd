// The CAN backend's configuration ([can] in stewartd.toml): buses, which leg
// is which drive, the drive's scaling and the protocol timing. Plain values;
// read and checked by src/config/can_config.cpp, used by drivers/drives.
#pragma once

namespace stewart::runtime {

struct CanConfig {
  // Filled in by the CAN backend work (issue 5).
};

}  // namespace stewart::runtime

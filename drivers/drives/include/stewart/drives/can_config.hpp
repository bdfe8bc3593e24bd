// The CAN backend's configuration ([can] in stewartd.toml): buses, which leg
// is which drive, the drive's scaling and the protocol timing. Plain values,
// read and checked by src/can_config.cpp; used by the master (through
// stewartd's can_backend.cpp) and by stewart-drive-sim, which read the table
// with the same reader. The contract behind each key: docs/can-backend.md.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "stewart/canopen/eds.hpp"
#include "stewart/canopen/scaling.hpp"
#include "stewart/config/backend.hpp"
#include "stewart/config/section.hpp"

namespace stewart::drives {

// [can.drive]: the drives' scaling, the same for the six legs except
// zero_offset. Defaults: lead, efficiency, rated_torque and counts_per_metre
// from [platform.actuator], max_torque_permille 1000 x its peak_torque_ratio
// (0x6072), zero_offset [platform.legs] hard_min. rated_torque is checked
// against the drive's 0x6076 at boot.
struct CanDriveConfig {
  canopen::DriveScaling scaling;        // its zero_offset is unused: see below
  std::uint32_t expect_vendor = 0;      // 0x1018 sub 1 every drive must report; 0 = any
  std::uint32_t expect_product = 0;     // 0x1018 sub 2 every drive must report; 0 = any
  // [ms] from a disable to the drives' holding brakes holding (the brake
  // engage delay the drive sequences); PARKED, and leaving, wait for it.
  std::uint32_t brake_engage_ms = 0;
  // [V] a drive's DC-link voltage (0x6079, in its TPDO4) below which its
  // leg reports a power warning: the platform parks at once, as on a lost
  // `power` input. 0 = 0x6079 not read.
  double dc_link_min = 0.0;
  // [m/s^2] the drives' quick stop deceleration (0x6085, written where the
  // drive has it): a quick stop (FAULT_HOLD) slows each leg at this rate,
  // then holds it. 0 = not written (the drive's own).
  double quick_stop_deceleration = 20.0;
  // Homing (CiA 402 mode 6, `stewartd --home`): 0 = the drives need none
  // (absolute encoders, see zero_offset); 19 or 21 (each leg's home switch,
  // active above or below its home position), 37 (the position where it is
  // now), or a drive's own method (negative). All legs home together at
  // homing_speed, each drive's force limited to homing_force, the legs still
  // homing never further apart than homing_spread.
  int homing_method = 0;
  std::array<double, 6> home_length{};  // [m] each leg's length at its home position (the switch's edge)
  bool home_length_given = false;
  double homing_speed = 0.01;           // [m/s]
  double homing_acceleration = 0.05;    // [m/s^2]
  double homing_force = 0.0;            // [N] per leg; 0 = 1.5 x the largest static leg force at the park pose
  double homing_spread = 0.01;          // [m]
  double homing_timeout = 0.0;          // [s]; 0 = the whole stroke at homing_speed, plus 5 s
  std::array<double, 6> zero_offset{};  // [m] leg length at count 0, per leg
  bool zero_offset_given = false;       // false: zero_offset was filled from the platform
  // The drive profile (CiA 306 DCF or EDS), as given and as read: what it
  // writes at boot (its ParameterValues but the PDOs'), then [can.drive.sdo].
  std::string dcf;
  std::vector<canopen::BootWrite> boot_writes;
  int dcf_pdo_skipped = 0;  // PDO entries of the DCF left out (the master maps the PDOs)
  std::vector<std::pair<std::string, std::string>> sdo;  // [can.drive.sdo] as given, for describe()
  std::optional<canopen::EdsFile> profile;               // the dcf as read (types for [can.drive.sdo])
  // drive_watches_master per leg: "heartbeat" (0x1016) or "none".
  std::array<std::string, 6> watches_master{"heartbeat", "heartbeat", "heartbeat", "heartbeat", "heartbeat", "heartbeat"};
  // The scaling of one leg's drive (zero_offset included).
  canopen::DriveScaling for_leg(int leg) const noexcept {
    canopen::DriveScaling s = scaling;
    s.zero_offset = zero_offset[static_cast<std::size_t>(leg)];
    return s;
  }
};

struct CanConfig {
  std::vector<std::string> buses{"can0"};   // can::open_transport specs ("vcan0", "socketcan:can1", "udp:/run/x")
  std::uint32_t bitrate = 1000000;          // [bit/s] of every bus, for the bus-load check
  double load_limit = 0.8;                  // worst-case bus load per cycle above which the start is refused
  std::array<int, 6> leg_bus{0, 0, 0, 0, 0, 0};   // index into buses, per leg
  std::array<int, 6> leg_node{1, 2, 3, 4, 5, 6};  // CANopen node id per leg, 1..127, unique per bus
  int master_node = 127;                    // node id of the master's heartbeat
  std::uint32_t heartbeat_ms = 20;          // drives' heartbeat producer time (0x1017)
  std::uint32_t heartbeat_timeout_ms = 60;  // the master's consumer timeout per drive
  std::uint32_t master_heartbeat_ms = 20;   // the master's heartbeat; drives consume it with 3x this
  double sdo_timeout = 0.05;                // [s] per SDO request at boot
  int sdo_retries = 1;                      // a failed SDO transfer at boot (no answer, a broken exchange) is tried this many times more
  double boot_timeout = 2.0;                // [s] for a boot-up message after NMT reset communication
  bool lockstep = false;                    // the loop's clock is the SYNC count (simulated drives)
  double lockstep_timeout = 0.1;            // [s] wall-clock wait per lockstep cycle for the TPDOs
  bool velocity_pdo = false;                // TPDO2 = velocity actual; false: velocity from position
  double velocity_bandwidth_hz = 0.0;       // [Hz] >= 0, the observer's bandwidth when velocity_pdo = false; 0 = the loop rate / 4
  CanDriveConfig drive;
};

// Reads [can] (every key optional; the drive's scaling defaults to the
// platform's actuator and leg limits) into `into`; errors go to doc.errors().
// `context.selected`: the checks that only matter when this backend runs.
void read_can_config(const config::Document& doc, const config::BackendContext& context, CanConfig& into);
// [can] and [can.drive] as TOML that read_can_config reads back to the same values.
std::string describe_can_config(const CanConfig& c, const PlatformDescription& platform);
// [can]'s and [can.drive]'s keys for the check of their documentation lines
// (firmware/config/stewartd-can.toml, tests/runtime_config).
std::vector<config::KeyDoc> documented_can_keys();

// The CAN backend's section of stewartd's configuration (type "can"): reads
// [can] into `into` (which must outlive it). Its feedback: one cycle late (a
// drive answers the SYNC of the cycle before), velocity measured by the drive
// (velocity_pdo) or estimated by the master from positions.
std::unique_ptr<config::BackendSection> config_section(CanConfig& into);

}  // namespace stewart::drives

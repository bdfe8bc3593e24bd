// What one control cycle costs on each bus, computed at start: SYNC, per
// drive RPDO1 and its TPDOs, the safety lines' PDOs (a drive's TPDO3, a
// CiA 401 module's TPDO1 and RPDO1), and the heartbeats and event-timer
// repeats averaged over the cycle (docs/can-backend.md, "Bus load"). A
// configuration above the limit is refused with the figures and what would
// fit.
#pragma once

#include <string>
#include <vector>

namespace stewart::drives {

// A CiA 401 I/O module on the bus: TPDO1 of in_bytes (0: not mapped) every
// event timer period, RPDO1 of out_bytes (0: none) every cycle, and its
// heartbeat every heartbeat_ms.
struct ModuleTraffic {
  int in_bytes = 0;
  int out_bytes = 0;
};

struct BusTraffic {
  int drives = 0;
  int rpdo_bytes = 4;                 // RPDO1 per drive
  std::vector<int> tpdo_bytes{8};     // each TPDO a drive sends per SYNC
  double heartbeat_ms = 20.0;         // drives' heartbeat period
  double master_heartbeat_ms = 20.0;  // the master's
  // The safety lines: event-driven PDOs (transmission type 254) are counted
  // at their event timer's repeat; each change of an input costs one frame
  // more, which is not counted (a line that changes rarely), and the
  // figures say so.
  bool input_pdo = false;             // every drive's TPDO3 = 0x60FD (4 bytes)
  int dc_link_every = 0;              // every drive's TPDO4 = 0x6079 (4 bytes) every N SYNCs; 0 = not mapped
  std::vector<ModuleTraffic> modules;
  double event_timer_ms = 100.0;
};

struct BusLoad {
  double frames = 0.0;        // frames per cycle (heartbeats averaged)
  double bits_nominal = 0.0;  // per cycle, without stuffing
  double bits_worst = 0.0;    // per cycle, worst-case stuffing
  double time_worst_s = 0.0;  // bits_worst / bitrate
  double load_nominal = 0.0;  // share of the period
  double load_worst = 0.0;
};

BusLoad bus_load(const BusTraffic& t, double rate_hz, double bitrate) noexcept;

// "" when load_worst <= limit; else "bus NAME: 6 drives at 1000 Hz need
// 1.46 ms of 1.00 ms per cycle worst case (146 %, limit 80 %): use 2 ms, or
// split the legs over two buses" (with the safety lines' PDOs, what they
// add is named after the drives: "6 drives, their TPDO3 every 100 ms and 1
// I/O module at 1000 Hz need ...").
std::string check_bus_load(const std::string& bus_name, const BusTraffic& t, double rate_hz, double bitrate,
                           double limit, int total_drives);

// One line per bus for a report: "can0: 6 drives, 1.46 ms per cycle worst case (73 % at 500 Hz, nominal 60 %)".
std::string describe_bus_load(const std::string& bus_name, const BusTraffic& t, double rate_hz, double bitrate);

}  // namespace stewart::drives

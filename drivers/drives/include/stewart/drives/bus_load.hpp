// What one control cycle costs on each bus, computed at start: SYNC, per
// drive RPDO1 and its TPDOs, and the heartbeats averaged over the cycle
// (docs/can-backend.md, "Bus load"). A configuration above the limit is
// refused with the figures and what would fit.
#pragma once

#include <string>
#include <vector>

namespace stewart::drives {

struct BusTraffic {
  int drives = 0;
  int rpdo_bytes = 4;                 // RPDO1 per drive
  std::vector<int> tpdo_bytes{8};     // each TPDO a drive sends per SYNC
  double heartbeat_ms = 20.0;         // drives' heartbeat period
  double master_heartbeat_ms = 20.0;  // the master's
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
// split the legs over two buses".
std::string check_bus_load(const std::string& bus_name, const BusTraffic& t, double rate_hz, double bitrate,
                           double limit, int total_drives);

// One line per bus for a report: "can0: 6 drives, 1.46 ms per cycle worst case (73 % at 500 Hz, nominal 60 %)".
std::string describe_bus_load(const std::string& bus_name, const BusTraffic& t, double rate_hz, double bitrate);

}  // namespace stewart::drives

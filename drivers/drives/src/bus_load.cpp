#include "stewart/drives/bus_load.hpp"

#include <cmath>
#include <cstdio>

#include "stewart/canopen/canopen.hpp"

namespace stewart::drives {

BusLoad bus_load(const BusTraffic& t, double rate_hz, double bitrate) noexcept {
  using canopen::frame_bits;
  using canopen::frame_bits_worst;
  const double period_ms = 1000.0 / rate_hz;
  BusLoad l;
  const double n = t.drives;
  l.frames = 1.0 + n * (1.0 + static_cast<double>(t.tpdo_bytes.size()));
  l.bits_nominal = frame_bits(0) + n * frame_bits(t.rpdo_bytes);
  l.bits_worst = frame_bits_worst(0) + n * frame_bits_worst(t.rpdo_bytes);
  for (const int b : t.tpdo_bytes) {
    l.bits_nominal += n * frame_bits(b);
    l.bits_worst += n * frame_bits_worst(b);
  }
  // The event-driven PDOs at their event timer's rate (changes on top: see bus_load.hpp).
  const double per_event = period_ms / t.event_timer_ms;
  auto add = [&](double frames, int bytes) {
    l.frames += frames;
    l.bits_nominal += frames * frame_bits(bytes);
    l.bits_worst += frames * frame_bits_worst(bytes);
  };
  if (t.input_pdo) add(n * per_event, 4);
  if (t.dc_link_every > 0) add(n / t.dc_link_every, 4);
  double hb = n * period_ms / t.heartbeat_ms + period_ms / t.master_heartbeat_ms;
  for (const ModuleTraffic& m : t.modules) {
    if (m.in_bytes > 0) add(per_event, m.in_bytes);
    if (m.out_bytes > 0) add(1.0, m.out_bytes);
    hb += period_ms / t.heartbeat_ms;
  }
  add(hb, 1);
  l.time_worst_s = l.bits_worst / bitrate;
  l.load_nominal = l.bits_nominal / bitrate * rate_hz;
  l.load_worst = l.time_worst_s * rate_hz;
  return l;
}

namespace {
std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
const char* count_word(int n) {
  static const char* const w[] = {"zero", "one", "two", "three", "four", "five", "six"};
  return n >= 0 && n <= 6 ? w[n] : "more";
}
// "6 drives", or with the safety lines "6 drives (TPDO3 0x60FD every 100 ms) and 1 I/O module (TPDO1 every 100 ms, RPDO1 every cycle)".
std::string what(const BusTraffic& t) {
  std::string s = std::to_string(t.drives) + (t.drives == 1 ? " drive" : " drives");
  if (t.drives > 0 && (t.input_pdo || t.dc_link_every > 0)) {
    s += " (";
    if (t.input_pdo) s += "TPDO3 0x60FD every " + fmt("%g", t.event_timer_ms) + " ms";
    if (t.dc_link_every > 0) s += std::string(t.input_pdo ? ", " : "") + "TPDO4 0x6079 every " + std::to_string(t.dc_link_every) + " SYNCs";
    s += ")";
  }
  if (t.modules.empty()) return s;
  bool in = false, out = false;
  for (const ModuleTraffic& m : t.modules) {
    in = in || m.in_bytes > 0;
    out = out || m.out_bytes > 0;
  }
  s += " and " + std::to_string(t.modules.size()) + (t.modules.size() == 1 ? " I/O module" : " I/O modules");
  if (in || out) {
    s += " (";
    if (in) s += "TPDO1 every " + fmt("%g", t.event_timer_ms) + " ms";
    if (out) s += std::string(in ? ", " : "") + "RPDO1 every cycle";
    s += ")";
  }
  return s;
}
// Whether an input PDO is counted at its event timer alone: each change costs one frame more.
bool event_inputs(const BusTraffic& t) {
  if (t.input_pdo && t.drives > 0) return true;
  for (const ModuleTraffic& m : t.modules)
    if (m.in_bytes > 0) return true;
  return false;
}
}  // namespace

std::string check_bus_load(const std::string& bus_name, const BusTraffic& t, double rate_hz, double bitrate,
                           double limit, int total_drives) {
  const BusLoad l = bus_load(t, rate_hz, bitrate);
  if (l.load_worst <= limit) return {};
  std::string s = "bus " + bus_name + ": " + what(t) + " at " +
                  fmt("%g", rate_hz) + " Hz need " + fmt("%.2f", l.time_worst_s * 1e3) + " ms of " +
                  fmt("%.2f", 1e3 / rate_hz) + " ms per cycle worst case (" + fmt("%.0f", l.load_worst * 100.0) +
                  " %, limit " + fmt("%.0f", limit * 100.0) + " %" +
                  (event_inputs(t) ? "; each input change adds one frame)" : ")");
  // The shortest period, in 0.5 ms steps, at which the same bus fits.
  double period_ms = 0.5;
  for (; period_ms < 100.0; period_ms += 0.5) {
    if (bus_load(t, 1000.0 / period_ms, bitrate).load_worst <= limit) break;
  }
  s += ": use " + fmt("%g", period_ms) + " ms";
  // The fewest buses that fit at this rate, legs split evenly.
  for (int buses = 2; buses <= total_drives; ++buses) {
    BusTraffic split = t;
    split.drives = (total_drives + buses - 1) / buses;
    if (bus_load(split, rate_hz, bitrate).load_worst <= limit) {
      s += std::string(", or split the legs over ") + count_word(buses) + " buses";
      break;
    }
  }
  return s;
}

std::string describe_bus_load(const std::string& bus_name, const BusTraffic& t, double rate_hz, double bitrate) {
  const BusLoad l = bus_load(t, rate_hz, bitrate);
  return bus_name + ": " + what(t) + ", " + fmt("%.2f", l.time_worst_s * 1e3) + " ms per cycle worst case (" +
         fmt("%.0f", l.load_worst * 100.0) + " % at " + fmt("%g", rate_hz) + " Hz, nominal " +
         fmt("%.0f", l.load_nominal * 100.0) + " %" + (event_inputs(t) ? "; each input change adds one frame)" : ")");
}

}  // namespace stewart::drives

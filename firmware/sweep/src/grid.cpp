// The sweep's cells and grids (see grid.hpp).
#include "stewart/sweep/grid.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "stewart/config/reader.hpp"
#include "stewart/control/factory.hpp"

namespace stewart::sweep {

namespace {

template <typename T>
bool contains(const std::vector<T>& v, const T& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

bool contains_number(const std::vector<double>& v, double x) {
  return std::any_of(v.begin(), v.end(), [x](double y) { return std::abs(x - y) <= 1e-9 * std::max(1.0, std::abs(x)); });
}

Cell make(double rate, int delay, double payload, sim::VelocitySource v, double noise, const char* controller,
          const char* feedforward = nullptr, double com = 0.0) {
  Cell c;
  c.rate_hz = rate;
  c.delay_cycles = delay;
  c.payload_scale = payload;
  c.velocity = v;
  c.noise_um = noise;
  c.controller = controller;
  c.feedforward = feedforward != nullptr ? feedforward : control::default_feedforward(controller);
  c.com_m = com;
  return c;
}

// The (rate, delay) points where the reduced grid varies the other
// dimensions: tau = 1, 2 and 4 ms, one in each band of the |dq| bounds that
// payload 1.6 is held to or not.
constexpr struct {
  double rate;
  int delay;
} kCornerPoints[] = {{2000.0, 1}, {1000.0, 1}, {500.0, 1}};

}  // namespace

std::string payload_text(double scale) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", scale);
  return buf;
}

std::string rate_text(double rate_hz) { return config::format_number(rate_hz); }

std::string noise_name(double noise_um) {
  if (noise_um <= 0.0) return "none";
  return config::format_number(noise_um) + "um";
}

std::optional<double> parse_noise(std::string_view text) {
  if (text == "none") return 0.0;
  if (text.size() < 3 || text.substr(text.size() - 2) != "um") return std::nullopt;
  const std::string_view number = text.substr(0, text.size() - 2);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(number.data(), number.data() + number.size(), v);
  if (ec != std::errc{} || end != number.data() + number.size() || !(v > 0.0) || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string Cell::key() const {
  return "rate=" + rate_text(rate_hz) + " delay=" + std::to_string(delay_cycles) + " payload=" + payload_text(payload_scale) +
         " velocity=" + sim::to_string(velocity) + " noise=" + noise_name(noise_um) + " controller=" + controller + " feedforward=" + feedforward +
         (com_m != 0.0 ? " com=" + config::format_number(com_m) : std::string());
}

std::uint64_t Cell::seed() const noexcept {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a, 64 bit
  for (const char ch : key()) {
    h ^= static_cast<unsigned char>(ch);
    h *= 1099511628211ull;
  }
  return h & 0x7fffffffffffffffull;  // [sim.sensor] seed is a non-negative TOML integer
}

Dimensions full_dimensions() {
  Dimensions d;
  d.rates_hz = {250.0, 500.0, 1000.0, 2000.0};
  d.delays = {0, 1, 2, 3};
  d.payloads = {0.8, 1.0, 1.3, 1.6};
  d.velocities = {sim::VelocitySource::kExact, sim::VelocitySource::kEstimated};
  d.noises_um = {0.0, 2.0};
  d.controllers = {"proposed", "pid"};
  d.feedforwards = {"model", "decentralised"};
  d.coms_m = {0.0, 0.3};
  return d;
}

std::vector<Cell> product(const Dimensions& d) {
  std::vector<Cell> out;
  for (double r : d.rates_hz)
    for (int dl : d.delays)
      for (double p : d.payloads)
        for (double com : d.coms_m.empty() ? std::vector<double>{0.0} : d.coms_m)
        for (auto v : d.velocities)
          for (double n : d.noises_um)
            for (const std::string& c : d.controllers)
              for (const std::string& f : d.feedforwards)
                if (c != "as" || f != "model")  // A-S feeds its own model forward (the loader refuses "model")
                  out.push_back(make(r, dl, p, v, n, c.c_str(), f.c_str(), com));
  return out;
}

std::vector<Cell> reduced_grid() {
  using sim::VelocitySource;
  std::vector<Cell> out;
  // Every rate x every delay, the default law on the nominal installation.
  for (double r : {250.0, 500.0, 1000.0, 2000.0})
    for (int d = 0; d <= 3; ++d) out.push_back(make(r, d, 1.0, VelocitySource::kExact, 0.0, "proposed"));
  // The other dimensions at three (rate, delay) points.
  for (const auto& pt : kCornerPoints) {
    for (double p : {0.8, 1.3, 1.6}) out.push_back(make(pt.rate, pt.delay, p, VelocitySource::kExact, 0.0, "proposed"));
    out.push_back(make(pt.rate, pt.delay, 1.0, VelocitySource::kEstimated, 0.0, "proposed"));
    out.push_back(make(pt.rate, pt.delay, 1.0, VelocitySource::kExact, 2.0, "proposed"));
  }
  // Two combined corners at 1 kHz with one cycle of delay (CAN).
  out.push_back(make(1000.0, 1, 1.0, VelocitySource::kEstimated, 2.0, "proposed"));
  out.push_back(make(1000.0, 1, 1.6, VelocitySource::kEstimated, 2.0, "proposed"));
  // The PID baseline, reported only.
  out.push_back(make(1000.0, 0, 1.0, VelocitySource::kExact, 0.0, "pid"));
  for (const auto& pt : kCornerPoints) out.push_back(make(pt.rate, pt.delay, 1.0, VelocitySource::kExact, 0.0, "pid"));
  // The default law with the decentralised feedforward (the paper's), beside
  // the model's: every rate x every delay, and the payloads and the
  // estimated velocity at 1 kHz with one cycle.
  for (double r : {250.0, 500.0, 1000.0, 2000.0})
    for (int d = 0; d <= 3; ++d) out.push_back(make(r, d, 1.0, VelocitySource::kExact, 0.0, "proposed", "decentralised"));
  for (double p : {0.8, 1.3, 1.6}) out.push_back(make(1000.0, 1, p, VelocitySource::kExact, 0.0, "proposed", "decentralised"));
  out.push_back(make(1000.0, 1, 1.0, VelocitySource::kEstimated, 0.0, "proposed", "decentralised"));
  // What rides on the plate 0.3 m forward of its centre (the controller not
  // told), at payloads 1.0 and 1.3, both feedforwards, at (1000 Hz, d 1).
  for (double p : {1.0, 1.3})
    for (const char* f : {"model", "decentralised"}) out.push_back(make(1000.0, 1, p, VelocitySource::kExact, 0.0, "proposed", f, 0.3));
  return out;
}

std::string reduced_grid_description() {
  return "61 cells: each law with its default feedforward (proposed: model; pid: decentralised) unless said:\n"
         "  the default law (proposed) at every rate x every delay, payload 1.0, exact velocity, no noise (16);\n"
         "  at (2000 Hz, d 1), (1000 Hz, d 1), (500 Hz, d 1), i.e. tau = 1, 2, 4 ms: payloads 0.8, 1.3, 1.6, estimated\n"
         "    velocity, 2um noise, one at a time (15);\n"
         "  at (1000 Hz, d 1): estimated velocity with 2um noise at payloads 1.0 and 1.6 (2);\n"
         "  pid at (1000 Hz, d 0) and at the three points above (4, reported only);\n"
         "  proposed with feedforward decentralised: every rate x every delay (16), and at (1000 Hz, d 1) payloads 0.8,\n"
         "    1.3, 1.6 and estimated velocity (4);\n"
         "  the plant's centre of mass 0.3 m forward at (1000 Hz, d 1), payloads 1.0 and 1.3, both feedforwards (4)";
}

std::vector<Cell> filter(const std::vector<Cell>& cells, const Dimensions& d) {
  std::vector<Cell> out;
  for (const Cell& c : cells) {
    if (!d.rates_hz.empty() && !contains_number(d.rates_hz, c.rate_hz)) continue;
    if (!d.delays.empty() && !contains(d.delays, c.delay_cycles)) continue;
    if (!d.payloads.empty() && !contains_number(d.payloads, c.payload_scale)) continue;
    if (!d.velocities.empty() && !contains(d.velocities, c.velocity)) continue;
    if (!d.noises_um.empty() && !contains_number(d.noises_um, c.noise_um)) continue;
    if (!d.controllers.empty() && !contains(d.controllers, c.controller)) continue;
    if (!d.feedforwards.empty() && !contains(d.feedforwards, c.feedforward)) continue;
    if (!d.coms_m.empty() && !contains_number(d.coms_m, c.com_m)) continue;
    out.push_back(c);
  }
  return out;
}

}  // namespace stewart::sweep

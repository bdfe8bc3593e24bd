// The cells stewart-sweep runs: one installation each (loop rate, feedback
// delay, payload, velocity source, sensor noise) and one control law, and the
// two grids (full: the whole product; reduced: the subset CTest runs).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stewart/sim/plant_config.hpp"

namespace stewart::sweep {

struct Cell {
  double rate_hz = 1000.0;
  int delay_cycles = 1;              // [sim.sensor] latency_cycles and [controller] feedback_delay_cycles
  double payload_scale = 1.0;        // the plant's platform mass and inertia (not the controller's model)
  double com_m = 0.0;                // the plant's platform centre of mass this far forward (+X) [m] (the controller's stays centred)
  sim::VelocitySource velocity = sim::VelocitySource::kExact;
  double noise_um = 0.0;             // 0 = none; N: position noise N um, velocity noise N mm/s (exact velocity)
  std::string controller = "proposed";
  // [controller] feedforward: "model" or "decentralised" (control::default_feedforward(controller) unless a grid varies it).
  std::string feedforward = "model";

  double period_s() const noexcept { return 1.0 / rate_hz; }
  // tau = (d + 1) / rate: the delay from a sample to the force that answers
  // it reaching the plant (d cycles of feedback delay, one of the loop).
  double tau_s() const noexcept { return (delay_cycles + 1) / rate_hz; }
  double tau_ms() const noexcept { return 1e3 * tau_s(); }
  // "rate=500 delay=2 payload=1.3 velocity=exact noise=2um controller=pid"
  std::string key() const;
  // The sensor-noise seed: FNV-1a of key(), so a cell has the same seed in
  // every grid and every run (in the range the loader accepts).
  std::uint64_t seed() const noexcept;
};

// "none" or "2um".
std::string noise_name(double noise_um);
// "none" -> 0, "2um" -> 2; nullopt when it is neither "none" nor a positive
// number followed by "um".
std::optional<double> parse_noise(std::string_view text);
// Payload and rate as the CSV and the table print them ("1.30", "500").
std::string payload_text(double scale);
std::string rate_text(double rate_hz);

// The values of each dimension of a product grid.
struct Dimensions {
  std::vector<double> rates_hz;
  std::vector<int> delays;
  std::vector<double> payloads;
  std::vector<sim::VelocitySource> velocities;
  std::vector<double> noises_um;
  std::vector<std::string> controllers;
  std::vector<std::string> feedforwards;  // "model", "decentralised"
  std::vector<double> coms_m;             // the plant's centre of mass forward [m]
};

// The full grid's dimensions: rates 250, 500, 1000, 2000 Hz; delays 0..3
// cycles; payloads 0.8, 1.0, 1.3, 1.6; velocity exact, estimated; noise none,
// 2um; controllers proposed, pid; feedforward model, decentralised; centre
// of mass 0, 0.3 m forward (2048 cells).
Dimensions full_dimensions();
// Every combination, rate outermost, controller innermost.
std::vector<Cell> product(const Dimensions& d);
// The reduced grid (CTest's): see reduced_grid_description().
std::vector<Cell> reduced_grid();
// What reduced_grid() holds, in words, for --help.
std::string reduced_grid_description();

// Keeps the cells whose value of each dimension is in `d` (an empty list
// keeps every value of that dimension).
std::vector<Cell> filter(const std::vector<Cell>& cells, const Dimensions& d);

// The default law: the one --check asserts.
inline constexpr std::string_view kDefaultLaw = "proposed";
// The feedforwards a cell can have ([controller] feedforward).
inline constexpr std::string_view kFeedforwards[] = {"model", "decentralised"};

}  // namespace stewart::sweep

// stewart-platform: validates a platform config file and prints the platform
// it resolves to (every value, the joint points, derived figures such as the
// leg lengths at the named poses and the static leg forces at neutral), so an
// operator can see exactly what the firmware would run with.
//
// Exit status: 0 valid; 2 on any config error (every error printed to stderr
// as `file:line: key: message`) or on bad command-line usage.
//
// The tool judges the whole file, so it also rejects unknown top-level
// tables: a loader added for a new table must be called here as well.
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "stewart/config/platform_config.hpp"
#include "stewart/config/reader.hpp"
#include "stewart/model/dynamics.hpp"
#include "stewart/model/kinematics.hpp"
#include "stewart/sim/config_loader.hpp"

namespace {

constexpr int kExitConfigError = 2;
constexpr int kExitUsage = 2;

using stewart::config::format_number;

std::string num(double v) { return format_number(v); }

std::string vec(const auto& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v(i));
  return s + "]";
}

std::string points(const std::array<stewart::Vec3, stewart::kLegs>& p) {
  std::string s = "[\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    s += "  " + vec(p[i]) + ",  # leg " + std::to_string(i + 1) + "\n";
  }
  return s + "]";
}

void print(std::ostream& o, const std::string& source, const stewart::PlatformDescription& d,
           const stewart::sim::PlantConfig& sim) {
  const stewart::ActuatorProps& a = d.actuator;
  o << "# Resolved from " << source << " (explicit joint form; '#' lines are derived)\n"
    << "[platform]\n"
    << "name = \"" << d.name << "\"\n"
    << "gravity = " << num(d.mass.gravity) << "\n\n"
    << "[platform.geometry]\n"
    << "base_joints = " << points(d.geometry.base_joints) << "\n"
    << "top_joints = " << points(d.geometry.top_joints) << "\n\n"
    << "[platform.bodies.platform]\n"
    << "mass = " << num(d.mass.platform.mass) << "\n"
    << "inertia = " << vec(d.mass.platform.inertia) << "\n\n";
  const auto leg_body = [&](const char* name, const stewart::LegBodyProps& b) {
    o << "[platform.bodies." << name << "]\n"
      << "mass = " << num(b.mass) << "\n"
      << "inertia_transverse = " << num(b.inertia_transverse) << "\n"
      << "inertia_axial = " << num(b.inertia_axial) << "\n"
      << "com_from_joint = " << num(b.com_from_joint) << "\n\n";
  };
  leg_body("upper_leg", d.mass.upper);
  leg_body("lower_leg", d.mass.lower);
  o << "[platform.legs]\n"
    << "hard_min = " << num(d.limits.hard_min) << "\n"
    << "soft_min = " << num(d.limits.soft_min) << "\n"
    << "soft_max = " << num(d.limits.soft_max) << "\n"
    << "hard_max = " << num(d.limits.hard_max) << "\n\n"
    << "[platform.actuator]\n"
    << "screw_lead = " << num(a.screw_lead) << "\n"
    << "efficiency = " << num(a.efficiency) << "\n"
    << "rated_torque = " << num(a.rated_torque) << "\n"
    << "peak_torque_ratio = " << num(a.peak_torque_ratio) << "\n"
    << "counts_per_metre = " << num(a.counts_per_metre) << "\n"
    << "# force per torque [N/(N m)]: " << num(a.force_per_torque()) << "\n"
    << "# force limit [N]: " << num(a.force_limit()) << "\n\n"
    << "[platform.poses]\n"
    << "neutral = " << vec(d.neutral.as_vec()) << "\n"
    << "park = " << vec(d.park.as_vec()) << "\n"
    << "# neutral leg lengths [m]: " << vec(stewart::leg_lengths(d.geometry, d.neutral)) << "\n"
    << "# park leg lengths [m]: " << vec(stewart::leg_lengths(d.geometry, d.park)) << "\n";
  const stewart::Dynamics dyn(d.geometry, d.mass);
  o << "# static leg forces at neutral [N]: " << vec(dyn.static_forces(d.neutral)) << "\n\n";

  o << "[sim]\n"
    << "rate_hz = " << num(sim.rate_hz) << "\n\n"
    << "[sim.end_stop]\n"
    << "stiffness = " << num(sim.end_stop.stiffness) << "\n"
    << "damping = " << num(sim.end_stop.damping) << "\n\n"
    << "[sim.friction]\n"
    << "viscous = " << vec(sim.friction.viscous) << "\n"
    << "coulomb = " << vec(sim.friction.coulomb) << "\n"
    << "coulomb_smoothing = " << num(sim.friction.coulomb_smoothing) << "\n\n"
    << "[sim.drive]\n"
    << "force_limit = " << num(sim.drive.force_limit) << "\n"
    << "force_lag = " << num(sim.drive.force_lag) << "\n\n"
    << "[sim.sensor]\n"
    << "position_quantum = " << num(sim.sensor.position_quantum) << "\n"
    << "position_noise = " << num(sim.sensor.position_noise) << "\n"
    << "velocity_noise = " << num(sim.sensor.velocity_noise) << "\n"
    << "latency_cycles = " << sim.sensor.latency_cycles << "\n"
    << "seed = " << sim.sensor.seed << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Validate a Stewart platform config file and print the platform it describes."};
  std::string path;
  bool check_only = false;
  app.add_option("--config,-c", path, "TOML config file (see firmware/config/platforms/reference.toml)")
      ->required();
  app.add_flag("--check", check_only, "only validate (prints FILE: ok on success)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kExitUsage;
  }

  stewart::config::ConfigErrors errors;
  const auto doc = stewart::config::Document::load(path, errors);
  const auto platform = stewart::config::read_platform(doc);
  const auto sim = stewart::sim::read_plant_config(doc);
  if (doc.ok()) doc.report_unknown_keys(true);
  if (!errors.empty() || !platform || !sim) {
    errors.sort_by_line();
    std::cerr << errors.text();
    std::cerr << path << ": " << errors.size() << (errors.size() == 1 ? " error" : " errors") << "\n";
    return kExitConfigError;
  }
  if (check_only) {
    std::cout << path << ": ok\n";
    return 0;
  }
  print(std::cout, path, *platform, *sim);
  return 0;
}

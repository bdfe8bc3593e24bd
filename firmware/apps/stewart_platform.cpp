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

void print(std::ostream& o, const std::string& source, const stewart::PlatformDescription& d,
           const stewart::sim::PlantConfig& sim) {
  const stewart::ActuatorProps& a = d.actuator;
  const auto derived = [&](stewart::config::TomlWriter& w, std::string_view table) {
    if (table == "platform.actuator") {
      w.comment("force per torque [N/(N m)]: " + num(a.force_per_torque()));
      w.comment("force limit [N]: " + num(a.force_limit()));
    } else if (table == "platform.poses") {
      w.comment("neutral leg lengths [m]: " + vec(stewart::leg_lengths(d.geometry, d.neutral)));
      w.comment("park leg lengths [m]: " + vec(stewart::leg_lengths(d.geometry, d.park)));
      const stewart::Dynamics dyn(d.geometry, d.mass);
      w.comment("static leg forces at neutral [N]: " + vec(dyn.static_forces(d.neutral)));
    }
  };
  o << "# Resolved from " << source << " (explicit joint form; '#' lines are derived)\n"
    << stewart::config::describe_platform(d, derived) << stewart::sim::describe_plant_config(sim);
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

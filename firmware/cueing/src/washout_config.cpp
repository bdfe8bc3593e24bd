#include "stewart/cueing/washout_config.hpp"

#include <span>

#include "stewart/config/toml_writer.hpp"

namespace stewart::cueing {

namespace {

using config::Key;
using config::Range;
using config::Three;

// [washout], each key once, in the order of the documentation.
const Key<WashoutConfig> kWashout[] = {
    {"gravity", &WashoutConfig::gravity, Range::positive(), 0, 0, "[m/s^2]", "the g in the host's specific force"},
    {"force_scale", &WashoutConfig::force_scale, Range::closed(0.0, 1.0), 0, 0, "", "specific force (less gravity) scale"},
    {"rotation_scale", &WashoutConfig::rotation_scale, Range::closed(0.0, 1.0), 0, 0, "", "angular rate scale"},
    {"translation_omega", &WashoutConfig::translation_omega, Range::left_open(0.0, 50.0), 0, 0, "[rad/s]",
     "x, y, z: high-pass natural frequency", false, true},
    {"translation_zeta", &WashoutConfig::translation_zeta, Range::left_open(0.0, 5.0), 0, 0, "", "x, y, z: high-pass damping",
     false, true},
    {"translation_break", &WashoutConfig::translation_break, Range::left_open(0.0, 50.0), 0, 0, "[rad/s]",
     "x, y, z: first-order break (returns a sustained acceleration's travel to neutral)", false, true},
    {"tilt_omega", &WashoutConfig::tilt_omega, Range::left_open(0.0, 50.0), 0, 0, "[rad/s]", "low-pass natural frequency"},
    {"tilt_zeta", &WashoutConfig::tilt_zeta, Range::left_open(0.0, 5.0), 0, 0, "", "low-pass damping"},
    {"tilt_rate_max", &WashoutConfig::tilt_rate_max, Range::left_open(0.0, 90.0), 0, 0, "[deg/s]", "tilt rate limit"},
    {"tilt_acceleration_max", &WashoutConfig::tilt_acceleration_max, Range::left_open(0.0, 1000.0), 0, 0, "[deg/s^2]",
     "tilt acceleration limit"},
    {"rotation_omega", &WashoutConfig::rotation_omega, Range::left_open(0.0, 50.0), 0, 0, "[rad/s]",
     "roll, pitch, yaw: high-pass natural frequency", false, true},
    {"rotation_zeta", &WashoutConfig::rotation_zeta, Range::left_open(0.0, 5.0), 0, 0, "", "roll, pitch, yaw: high-pass damping",
     false, true},
};

}  // namespace

void read_washout_config(const config::Table& washout, WashoutConfig& into) {
  config::read_keys<WashoutConfig>(washout, into, kWashout);
}

std::string describe_washout_config(const WashoutConfig& c) {
  config::TomlWriter o;
  o.table("washout");
  config::describe_keys<WashoutConfig>(o, c, kWashout);
  return "\n" + o.take();
}

std::vector<config::KeyDoc> documented_washout_keys() {
  std::vector<config::KeyDoc> out;
  config::add_docs<WashoutConfig>(out, "washout", kWashout);
  return out;
}

}  // namespace stewart::cueing

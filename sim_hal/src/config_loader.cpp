// [sim] loader: the simulated plant's integrator rate, end stops, friction,
// drive and sensor models, each key optional with PlantConfig{}'s default.
#include "stewart/sim/config_loader.hpp"

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "stewart/config/section.hpp"
#include "stewart/config/toml_writer.hpp"

namespace stewart::sim {

namespace {

using config::Key;
using config::Range;

// [sim] and its tables, each key once. [sim.sensor] velocity (a choice of
// two) is read apart.
const Key<PlantConfig> kSim[] = {
    {"rate_hz", &PlantConfig::rate_hz, Range::positive(), 0, 0, "[Hz]", "RK4 steps per second"},
};
const Key<EndStopConfig> kEndStop[] = {
    {"stiffness", &EndStopConfig::stiffness, Range::positive(), 0, 0, "[N/m]", "spring beyond a hard limit"},
    {"damping", &EndStopConfig::damping, Range::non_negative(), 0, 0, "[N s/m]", "damper while in contact"},
};
const Key<FrictionConfig> kFriction[] = {
    {"viscous", &FrictionConfig::viscous, Range::non_negative(), 0, 0, "[N s/m]", "per leg", false, true},
    {"coulomb", &FrictionConfig::coulomb, Range::non_negative(), 0, 0, "[N]", "per leg", false, true},
    {"coulomb_smoothing", &FrictionConfig::coulomb_smoothing, Range::positive(), 0, 0, "[m/s]", "tanh(v / this) for sign(v)"},
};
const Key<PayloadConfig> kPayload[] = {
    {"mass_scale", &PayloadConfig::mass_scale, Range::closed(0.1, 10.0), 0, 0, "",
     "the plant's platform mass and inertia over [platform]'s (the controller is not told)"},
    {"com", &PayloadConfig::com, Range::closed(-1.0, 1.0), 0, 0, "[m]", "added to the plant's platform centre of mass, platform frame"},
};
const Key<DriveConfig> kDrive[] = {
    // 0 keeps PlantConfig's meaning "the actuator's peak force".
    {"force_limit", &DriveConfig::force_limit, Range::non_negative(), 0, 0, "[N]", "0 = the actuator's peak"},
    {"force_lag", &DriveConfig::force_lag, Range::non_negative(), 0, 0, "[s]", "first-order lag; 0 = none"},
    {"brake_engage_delay", &DriveConfig::brake_engage_delay, Range::closed(0.0, 2.0), 0, 0, "[s]",
     "from a drive letting go to its brake holding; 0 = at once"},
    {"quick_stop_deceleration", &DriveConfig::quick_stop_deceleration, Range::closed(0.0, 1000.0), 0, 0, "[m/s^2]",
     "a quick stop slows each leg at this rate; 0 = at once"},
};
// Split around velocity (read apart), in the order of the file.
const Key<SensorConfig> kSensor[] = {
    {"position_quantum", &SensorConfig::position_quantum, Range::non_negative(), 0, 0, "[m]", "0 = none"},
    {"position_noise", &SensorConfig::position_noise, Range::non_negative(), 0, 0, "[m]", "standard deviation"},
    {"velocity_noise", &SensorConfig::velocity_noise, Range::non_negative(), 0, 0, "[m/s]", "standard deviation"},
    {"latency_cycles", &SensorConfig::latency_cycles, {}, 0, SensorConfig::kMaxLatency, "", "feedback delay in cycles"},
    {"velocity_bandwidth_hz", &SensorConfig::velocity_bandwidth_hz, Range::non_negative(), 0, 0, "[Hz]", "0 = rate / 4"},
    {"seed", &SensorConfig::seed, {}, 0, std::numeric_limits<std::int64_t>::max(), "", "noise generator seed"},
};
constexpr std::size_t kSensorBeforeVelocity = 4;

template <typename Read>
config::LoadResult<PlantConfig> finish(const config::Document& doc, config::ConfigErrors& errors, Read read) {
  config::LoadResult<PlantConfig> r;
  auto value = read(doc);
  doc.report_unknown_keys(false);
  errors.sort_by_line();
  if (errors.empty()) r.value = value;
  r.errors = errors.lines();
  return r;
}

}  // namespace

std::optional<PlantConfig> read_plant_config(const config::Document& doc) {
  const std::size_t errors_before = doc.errors().size();
  PlantConfig c;
  const config::Table sim = doc.root().optional_table("sim");
  if (!sim.present()) return doc.ok() && doc.errors().size() == errors_before ? std::optional(c) : std::nullopt;

  config::read_keys<PlantConfig>(sim, c, kSim);
  config::read_keys<EndStopConfig>(sim.optional_table("end_stop"), c.end_stop, kEndStop);
  config::read_keys<FrictionConfig>(sim.optional_table("friction"), c.friction, kFriction);
  config::read_keys<PayloadConfig>(sim.optional_table("payload"), c.payload, kPayload);
  config::read_keys<DriveConfig>(sim.optional_table("drive"), c.drive, kDrive);
  const config::Table sensor = sim.optional_table("sensor");
  const std::span<const Key<SensorConfig>> sensor_keys(kSensor);
  config::read_keys(sensor, c.sensor, sensor_keys.first(kSensorBeforeVelocity));
  const std::string velocity = sensor.optional_string("velocity", to_string(c.sensor.velocity), {"exact", "estimated"});
  c.sensor.velocity = velocity == "estimated" ? VelocitySource::kEstimated : VelocitySource::kExact;
  config::read_keys(sensor, c.sensor, sensor_keys.subspan(kSensorBeforeVelocity));

  if (doc.errors().size() != errors_before) return std::nullopt;
  return c;
}

config::LoadResult<PlantConfig> load_plant_config(const std::string& path) {
  config::ConfigErrors errors;
  const config::Document doc = config::Document::load(path, errors);
  return finish(doc, errors, read_plant_config);
}

config::LoadResult<PlantConfig> parse_plant_config(std::string_view text, std::string source_name) {
  config::ConfigErrors errors;
  const config::Document doc = config::Document::parse(text, std::move(source_name), errors);
  return finish(doc, errors, read_plant_config);
}

std::string describe_plant_config(const PlantConfig& s) {
  config::TomlWriter o;
  o.table("sim");
  config::describe_keys<PlantConfig>(o, s, kSim);
  o.table("sim.end_stop");
  config::describe_keys<EndStopConfig>(o, s.end_stop, kEndStop);
  o.table("sim.friction");
  config::describe_keys<FrictionConfig>(o, s.friction, kFriction);
  o.table("sim.payload");
  config::describe_keys<PayloadConfig>(o, s.payload, kPayload);
  o.table("sim.drive");
  config::describe_keys<DriveConfig>(o, s.drive, kDrive);
  o.table("sim.sensor");
  const std::span<const Key<SensorConfig>> sensor_keys(kSensor);
  config::describe_keys(o, s.sensor, sensor_keys.first(kSensorBeforeVelocity));
  o.kv("velocity", config::toml_string(to_string(s.sensor.velocity)));
  config::describe_keys(o, s.sensor, sensor_keys.subspan(kSensorBeforeVelocity));
  return "\n" + o.take();
}

std::vector<config::KeyDoc> documented_keys() {
  std::vector<config::KeyDoc> out;
  config::add_docs<PlantConfig>(out, "sim", kSim);
  config::add_docs<EndStopConfig>(out, "sim.end_stop", kEndStop);
  config::add_docs<FrictionConfig>(out, "sim.friction", kFriction);
  config::add_docs<PayloadConfig>(out, "sim.payload", kPayload);
  config::add_docs<DriveConfig>(out, "sim.drive", kDrive);
  config::add_docs<SensorConfig>(out, "sim.sensor", kSensor);
  return out;
}

namespace {

class SimSection final : public config::BackendSection {
 public:
  explicit SimSection(PlantConfig& into) : into_(into) {}
  std::string_view type() const noexcept override { return "sim"; }
  void read(const config::Document& doc, const config::BackendContext&) override {
    // After an error the defaults stay (the error fails the load).
    if (auto c = read_plant_config(doc)) into_ = *c;
  }
  config::FeedbackTraits feedback() const override {
    const SensorConfig& s = into_.sensor;
    return config::FeedbackTraits{.delay_cycles = s.latency_cycles,
                                  .velocity_estimated = s.velocity == VelocitySource::kEstimated,
                                  .observer_bandwidth_hz = s.velocity_bandwidth_hz,
                                  .velocity_noise = s.velocity_noise,
                                  .position_noise = s.position_noise};
  }
  std::string describe(const PlatformDescription&) const override { return describe_plant_config(into_); }

 private:
  PlantConfig& into_;
};

}  // namespace

std::unique_ptr<config::BackendSection> config_section(PlantConfig& into) { return std::make_unique<SimSection>(into); }

}  // namespace stewart::sim

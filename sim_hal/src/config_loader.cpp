// [sim] loader: the simulated plant's integrator rate, end stops, friction,
// drive and sensor models, each key optional with PlantConfig{}'s default.
#include "stewart/sim/config_loader.hpp"

#include <cstdint>
#include <limits>
#include <vector>

#include "stewart/config/toml_writer.hpp"

namespace stewart::sim {

namespace {

LegVec leg_vec(const std::vector<double>& v) {
  LegVec out;
  for (int i = 0; i < kLegs; ++i) out(i) = v[static_cast<std::size_t>(i)];
  return out;
}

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
  using config::Range;
  const std::size_t errors_before = doc.errors().size();
  PlantConfig c;
  const config::Table sim = doc.root().optional_table("sim");
  if (!sim.present()) return doc.ok() && doc.errors().size() == errors_before ? std::optional(c) : std::nullopt;

  c.rate_hz = sim.optional_double("rate_hz", c.rate_hz, Range::positive());

  const config::Table end_stop = sim.optional_table("end_stop");
  c.end_stop.stiffness = end_stop.optional_double("stiffness", c.end_stop.stiffness, Range::positive());
  c.end_stop.damping = end_stop.optional_double("damping", c.end_stop.damping, Range::non_negative());

  const config::Table friction = sim.optional_table("friction");
  if (const auto v = friction.optional_scalar_or_array("viscous", kLegs, Range::non_negative())) {
    c.friction.viscous = leg_vec(*v);
  }
  if (const auto v = friction.optional_scalar_or_array("coulomb", kLegs, Range::non_negative())) {
    c.friction.coulomb = leg_vec(*v);
  }
  c.friction.coulomb_smoothing =
      friction.optional_double("coulomb_smoothing", c.friction.coulomb_smoothing, Range::positive());

  const config::Table drive = sim.optional_table("drive");
  // 0 keeps PlantConfig's meaning "the actuator's peak force".
  c.drive.force_limit = drive.optional_double("force_limit", c.drive.force_limit, Range::non_negative());
  c.drive.force_lag = drive.optional_double("force_lag", c.drive.force_lag, Range::non_negative());

  const config::Table sensor = sim.optional_table("sensor");
  c.sensor.position_quantum =
      sensor.optional_double("position_quantum", c.sensor.position_quantum, Range::non_negative());
  c.sensor.position_noise = sensor.optional_double("position_noise", c.sensor.position_noise, Range::non_negative());
  c.sensor.velocity_noise = sensor.optional_double("velocity_noise", c.sensor.velocity_noise, Range::non_negative());
  c.sensor.latency_cycles =
      static_cast<int>(sensor.optional_int("latency_cycles", c.sensor.latency_cycles, 0, SensorConfig::kMaxLatency));
  const std::string velocity = sensor.optional_string("velocity", to_string(c.sensor.velocity), {"exact", "estimated"});
  c.sensor.velocity = velocity == "estimated" ? VelocitySource::kEstimated : VelocitySource::kExact;
  c.sensor.velocity_bandwidth_hz =
      sensor.optional_double("velocity_bandwidth_hz", c.sensor.velocity_bandwidth_hz, Range::non_negative());
  c.sensor.seed = static_cast<std::uint64_t>(sensor.optional_int("seed", static_cast<std::int64_t>(c.sensor.seed), 0,
                                                                 std::numeric_limits<std::int64_t>::max()));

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
  using config::toml_array;
  using config::toml_number;
  config::TomlWriter o;
  o.table("sim");
  o.kv("rate_hz", toml_number(s.rate_hz));
  o.table("sim.end_stop");
  o.kv("stiffness", toml_number(s.end_stop.stiffness));
  o.kv("damping", toml_number(s.end_stop.damping));
  o.table("sim.friction");
  o.kv("viscous", toml_array(s.friction.viscous));
  o.kv("coulomb", toml_array(s.friction.coulomb));
  o.kv("coulomb_smoothing", toml_number(s.friction.coulomb_smoothing));
  o.table("sim.drive");
  o.kv("force_limit", toml_number(s.drive.force_limit));
  o.kv("force_lag", toml_number(s.drive.force_lag));
  o.table("sim.sensor");
  o.kv("position_quantum", toml_number(s.sensor.position_quantum));
  o.kv("position_noise", toml_number(s.sensor.position_noise));
  o.kv("velocity_noise", toml_number(s.sensor.velocity_noise));
  o.kv("latency_cycles", std::to_string(s.sensor.latency_cycles));
  o.kv("velocity", config::toml_string(to_string(s.sensor.velocity)));
  o.kv("velocity_bandwidth_hz", toml_number(s.sensor.velocity_bandwidth_hz));
  o.kv("seed", std::to_string(s.sensor.seed));
  return "\n" + o.take();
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

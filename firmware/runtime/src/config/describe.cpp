// describe(): the resolved RuntimeConfig and the backends' tables as TOML,
// every value written out, in the schema the loader reads (so the output is
// itself a complete, loadable config: `stewartd --check-config` shows what
// would run).
#include <span>
#include <string>
#include <string_view>

#include "stewart/cueing/washout_config.hpp"
#include "stewart/config/toml_writer.hpp"
#include "stewart/runtime/config_loader.hpp"
#include "stewart/runtime/config_sections.hpp"
#include "safety_config.hpp"
#include "section_keys.hpp"

namespace stewart::runtime {

namespace {

using config::toml_array;
using config::toml_bool;
using config::toml_number;
using config::toml_string;
using Out = config::TomlWriter;

std::string num(double v) { return toml_number(v); }
std::string str(std::string_view s) { return toml_string(s); }
template <typename V>
std::string arr(const V& v) {
  return toml_array(v);
}

void platform(Out& o, const PlatformDescription& p) {
  o.table("platform");
  o.kv("name", str(p.name));
  o.kv("gravity", num(p.mass.gravity));
  o.table("platform.geometry");
  auto joints = [](const std::array<Vec3, kLegs>& j) {
    std::string s = "[";
    for (std::size_t i = 0; i < j.size(); ++i) s += (i ? ", " : "") + arr(j[i]);
    return s + "]";
  };
  o.kv("base_joints", joints(p.geometry.base_joints));
  o.kv("top_joints", joints(p.geometry.top_joints));
  o.table("platform.bodies.platform");
  o.kv("mass", num(p.mass.platform.mass));
  o.kv("inertia", arr(p.mass.platform.inertia));
  auto leg_body = [&o](const char* name, const LegBodyProps& b) {
    o.table(name);
    o.kv("mass", num(b.mass));
    o.kv("inertia_transverse", num(b.inertia_transverse));
    o.kv("inertia_axial", num(b.inertia_axial));
    o.kv("com_from_joint", num(b.com_from_joint));
  };
  leg_body("platform.bodies.upper_leg", p.mass.upper);
  leg_body("platform.bodies.lower_leg", p.mass.lower);
  o.table("platform.legs");
  o.kv("hard_min", num(p.limits.hard_min));
  o.kv("soft_min", num(p.limits.soft_min));
  o.kv("soft_max", num(p.limits.soft_max));
  o.kv("hard_max", num(p.limits.hard_max));
  o.table("platform.actuator");
  o.kv("screw_lead", num(p.actuator.screw_lead));
  o.kv("efficiency", num(p.actuator.efficiency));
  o.kv("rated_torque", num(p.actuator.rated_torque));
  o.kv("peak_torque_ratio", num(p.actuator.peak_torque_ratio));
  o.kv("counts_per_metre", num(p.actuator.counts_per_metre));
  o.comment("peak force " + num(p.actuator.force_limit()) + " N");
  o.table("platform.poses");
  o.kv("neutral", arr(p.neutral.as_vec()));
  o.kv("park", arr(p.park.as_vec()));
}

template <typename Gains>
void gain_table(Out& o, const Gains& g, std::span<const control::GainKey<Gains>> keys) {
  for (const auto& k : keys) o.kv(k.key, k.number != nullptr ? num(g.*k.number) : arr(g.*k.vector));
}

void gains(Out& o, const control::ControllerGains& g) {
  o.table("controller.proposed");
  o.kv("coupling", str(control::to_string(g.proposed.coupling)));
  gain_table(o, g.proposed, control::proposed_gain_keys());
  o.table("controller.pid");
  gain_table(o, g.pid, control::pid_gain_keys());
  o.table("controller.as");
  gain_table(o, g.as, control::as_gain_keys());
}

}  // namespace

std::string describe(const RuntimeConfig& c, BackendSections backends) {
  Out o;
  o.comment("stewartd configuration as resolved from " + (c.source.empty() ? std::string("(built in code)") : c.source));
  o.comment("Every value, defaults included; load it back with stewartd --check-config.");
  o.table("backend");
  o.kv("type", str(c.backend));

  o.table("loop");
  config::describe_keys<LoopConfig>(o, c.loop, keys::kLoop);

  o.table("realtime");
  config::describe_keys<RealtimeConfig>(o, c.realtime, keys::kRealtime);

  o.table("limits");
  config::describe_keys<LimitsConfig>(o, c.limits, keys::kLimits);
  o.table("watchdog");
  config::describe_keys<WatchdogConfig>(o, c.watchdog, keys::kWatchdog);

  o.table("motion");
  config::describe_keys<MotionConfig>(o, c.motion, keys::kMotion);

  o.table("controller");
  o.kv("name", str(c.controller.name));
  o.kv("feedforward", str(c.controller.feedforward));
  config::describe_keys<ControllerConfig>(o, c.controller, keys::kController);
  o.table("controller.tuning");
  config::describe_keys<ControllerConfig::Tuning>(o, c.controller.tuning, keys::kTuning);
  if (!c.controller.derivation.empty()) o.comment("[controller.proposed] " + c.controller.derivation);
  gains(o, c.controller.gains);

  o.table("log");
  const std::span<const config::Key<LogConfig>> log_keys(keys::kLog);
  config::describe_keys(o, c.log, log_keys.first(1));  // path, then ring_capacity (read apart), then the rest
  o.kv("ring_capacity", std::to_string(c.log.ring_capacity));
  config::describe_keys(o, c.log, log_keys.subspan(1));

  platform(o, c.platform);
  std::string text = o.take();
  // The backends and the optional subsystems write their own tables.
  for (const config::BackendSection* b : backends) text += b->describe(c.platform);
  text += describe_host_config(c);
  text += cueing::describe_washout_config(c.washout);
  text += describe_safety(c.safety);
  return text;
}

}  // namespace stewart::runtime

// describe(): the resolved RuntimeConfig as TOML, every value written out, in
// the schema load_runtime_config reads (so the output is itself a complete,
// loadable config: `stewartd --check-config` shows what would run).
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

#include "stewart/config/reader.hpp"
#include "stewart/runtime/config_loader.hpp"
#include "stewart/runtime/config_sections.hpp"

namespace stewart::runtime {

namespace {

// Shortest exact form; a large whole number gets an exponent, since TOML would
// read a long digit string as an integer that may not fit 64 bits.
std::string num(double v) {
  std::string s = config::format_number(v);
  if (s.find_first_not_of("-0123456789") == std::string::npos && std::fabs(v) >= 1e15) {
    char buf[64];
    const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
    s.assign(buf, res.ptr);
  }
  return s;
}

std::string str(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

template <typename V>
std::string arr(const V& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v(i));
  return s + "]";
}

std::string boolean(bool b) { return b ? "true" : "false"; }

class Out {
 public:
  void table(const std::string& name) { text_ += (text_.empty() ? "[" : "\n[") + name + "]\n"; }
  void kv(const char* key, const std::string& value) { text_ += std::string(key) + " = " + value + "\n"; }
  void comment(const std::string& c) { text_ += "# " + c + "\n"; }
  std::string take() { return std::move(text_); }

 private:
  std::string text_;
};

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

void plant(Out& o, const sim::PlantConfig& s) {
  o.table("sim");
  o.kv("rate_hz", num(s.rate_hz));
  o.table("sim.end_stop");
  o.kv("stiffness", num(s.end_stop.stiffness));
  o.kv("damping", num(s.end_stop.damping));
  o.table("sim.friction");
  o.kv("viscous", arr(s.friction.viscous));
  o.kv("coulomb", arr(s.friction.coulomb));
  o.kv("coulomb_smoothing", num(s.friction.coulomb_smoothing));
  o.table("sim.drive");
  o.kv("force_limit", num(s.drive.force_limit));
  o.kv("force_lag", num(s.drive.force_lag));
  o.table("sim.sensor");
  o.kv("position_quantum", num(s.sensor.position_quantum));
  o.kv("position_noise", num(s.sensor.position_noise));
  o.kv("velocity_noise", num(s.sensor.velocity_noise));
  o.kv("latency_cycles", std::to_string(s.sensor.latency_cycles));
  o.kv("velocity", str(sim::to_string(s.sensor.velocity)));
  o.kv("velocity_bandwidth_hz", num(s.sensor.velocity_bandwidth_hz));
  o.kv("seed", std::to_string(s.sensor.seed));
}

void gains(Out& o, const control::ControllerGains& g) {
  const control::ProposedGains& p = g.proposed;
  o.table("controller.proposed");
  o.kv("coupling", str(control::to_string(p.coupling)));
  o.kv("q_ref", num(p.q_ref));
  o.kv("mu", num(p.mu));
  o.kv("lambda", num(p.lambda));
  o.kv("KM", num(p.km));
  o.kv("KC", num(p.kc));
  o.kv("KG", num(p.kg));
  o.kv("Keps", num(p.k_eps));
  o.kv("kr", num(p.kr_rate));
  o.kv("Kr0", num(p.kr0));
  o.kv("Kr_max", num(p.kr_max));
  o.kv("dM", num(p.dm_rate));
  o.kv("DM0", num(p.dm0));
  o.kv("DM_max", num(p.dm_max));
  o.kv("dC", num(p.dc_rate));
  o.kv("DC0", num(p.dc0));
  o.kv("DC_max", num(p.dc_max));
  o.kv("dG", num(p.dg_rate));
  o.kv("DG0", num(p.dg0));
  o.kv("DG_max", num(p.dg_max));
  o.kv("kn_max", num(p.kn_max));
  o.kv("bias_rate", num(p.bias_rate));
  o.kv("bias_max", num(p.bias_max));
  o.kv("leakage", num(p.leakage));
  o.kv("dead_zone", num(p.dead_zone));
  o.kv("phi", num(p.phi));
  o.kv("coupling_integral_max", num(p.coupling_integral_max));
  o.kv("force_limit", num(p.force_limit));

  o.table("controller.pid");
  o.kv("Kp", num(g.pid.kp));
  o.kv("Ki", num(g.pid.ki));
  o.kv("Kd", num(g.pid.kd));
  o.kv("F_max", num(g.pid.force_max));
  o.kv("preload_force", num(g.pid.preload_force));

  const control::AsGains& a = g.as;
  o.table("controller.as");
  o.kv("Kr", num(a.kr));
  o.kv("Ke", num(a.ke));
  o.kv("mu", num(a.mu));
  o.kv("lambda", num(a.lambda));
  o.kv("theta0", arr(a.theta0));
  o.kv("theta_min", arr(a.theta_min));
  o.kv("theta_max", arr(a.theta_max));
  o.kv("P0", arr(a.p0));
  o.kv("prediction_weight", num(a.prediction_weight));
  o.kv("lambda0", num(a.lambda0));
  o.kv("k0", num(a.k0));
  o.kv("filter_bandwidth", num(a.filter_bandwidth));
  o.kv("coupling_integral_max", num(a.coupling_integral_max));
  o.kv("force_limit", num(a.force_limit));
}

}  // namespace

std::string describe(const RuntimeConfig& c) {
  Out o;
  o.comment("stewartd configuration as resolved from " + (c.source.empty() ? std::string("(built in code)") : c.source));
  o.comment("Every value, defaults included; load it back with stewartd --check-config.");
  o.table("backend");
  o.kv("type", str(c.backend == Backend::kCan ? "can" : "sim"));

  o.table("loop");
  o.kv("rate_hz", num(c.loop.rate_hz));

  const RealtimeConfig& r = c.realtime;
  o.table("realtime");
  o.kv("enable", boolean(r.enable));
  o.kv("required", boolean(r.required));
  o.kv("priority", std::to_string(r.priority));
  o.kv("cpu", std::to_string(r.cpu));
  o.kv("prefault_stack_kib", std::to_string(r.prefault_stack_kib));
  o.kv("prefault_heap_kib", std::to_string(r.prefault_heap_kib));

  const LimitsConfig& l = c.limits;
  o.table("limits");
  o.kv("force", num(l.force));
  o.kv("pose_min", arr(l.pose_min));
  o.kv("pose_max", arr(l.pose_max));
  o.kv("velocity", arr(l.velocity));
  o.kv("acceleration", arr(l.acceleration));
  o.kv("jerk", arr(l.jerk));

  const WatchdogConfig& w = c.watchdog;
  o.table("watchdog");
  o.kv("overrun_consecutive", std::to_string(w.overrun_consecutive));
  o.kv("overrun_max_periods", num(w.overrun_max_periods));
  o.kv("feedback_timeout", num(w.feedback_timeout));
  o.kv("feedback_jump", num(w.feedback_jump));
  o.kv("reference_timeout", num(w.reference_timeout));
  o.kv("reference_park_after", num(w.reference_park_after));
  o.kv("following_error", num(w.following_error));
  o.kv("following_time", num(w.following_time));
  o.kv("oscillation_force", num(w.oscillation_force));
  o.kv("oscillation_min_hz", num(w.oscillation_min_hz));
  o.kv("oscillation_time", num(w.oscillation_time));
  o.kv("systemd", boolean(w.systemd));
  o.kv("device", str(w.device));
  o.kv("device_timeout", num(w.device_timeout));

  const MotionConfig& m = c.motion;
  o.table("motion");
  o.kv("engage_velocity", num(m.engage_velocity));
  o.kv("engage_acceleration", num(m.engage_acceleration));
  o.kv("stop_deceleration", num(m.stop_deceleration));
  o.kv("settle_time", num(m.settle_time));

  o.table("controller");
  o.kv("name", str(c.controller.name));
  o.kv("feedback_delay_cycles", std::to_string(c.controller.feedback_delay_cycles));
  const ControllerConfig::Tuning& tu = c.controller.tuning;
  o.table("controller.tuning");
  o.kv("torque_lag", num(tu.torque_lag));
  o.kv("payload_min", num(tu.payload_min));
  o.kv("payload_max", num(tu.payload_max));
  o.kv("gain_margin_db", num(tu.gain_margin_db));
  o.kv("phase_margin_deg", num(tu.phase_margin_deg));
  o.kv("velocity_noise", num(tu.velocity_noise));
  if (!c.controller.derivation.empty()) o.comment("[controller.proposed] " + c.controller.derivation);
  gains(o, c.controller.gains);

  o.table("log");
  o.kv("path", str(c.log.path));
  o.kv("ring_capacity", std::to_string(c.log.ring_capacity));
  o.kv("every", std::to_string(c.log.every));

  platform(o, c.platform);
  plant(o, c.sim);
  std::string text = o.take();
  // The optional subsystems write their own tables (config_sections.hpp).
  text += describe_can_config(c);
  text += describe_host_config(c);
  return text;
}

}  // namespace stewart::runtime

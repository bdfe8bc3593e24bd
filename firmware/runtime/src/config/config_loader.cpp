// stewartd's config loader: reads every table of the file through the shared
// TOML reader (stewart/config/reader.hpp), then checks the values against each
// other and against the platform. A cross-check runs only when the values it
// needs were read without error, so one mistake is reported once.
#include "stewart/runtime/config_loader.hpp"

#include "stewart/cueing/washout_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <span>
#include <vector>

#include "stewart/config/reader.hpp"
#include "stewart/control/tuning.hpp"
#include "stewart/runtime/config_sections.hpp"
#include "safety_config.hpp"
#include "section_keys.hpp"

namespace stewart::runtime {

namespace {

using config::ConfigErrors;
using config::Document;
using config::format_number;
using config::Range;
using config::Table;

// A feedback timeout (or a following time) shorter than two periods would
// fault on one late frame.
constexpr double kMinFeedbackTimeoutPeriods = 2.0;
constexpr std::int64_t kMaxRingCapacity = std::int64_t{1} << 30;

const char* const kAxisNames[6] = {"X", "Y", "Z", "alpha", "beta", "gamma"};
const char* const kAxisUnits[6] = {"m", "m", "m", "rad", "rad", "rad"};

// Counts the errors a block of reads adds, so cross-checks can be skipped when
// their inputs were bad.
class ErrorMark {
 public:
  explicit ErrorMark(const ConfigErrors& e) : errors_(e), before_(e.size()) {}
  bool clean() const { return errors_.size() == before_; }

 private:
  const ConfigErrors& errors_;
  std::size_t before_;
};

std::uint32_t to_u32(std::int64_t v) { return static_cast<std::uint32_t>(v); }

// ------------------------------------------------------------------ tables

// [backend] type: one of the sections' types; the default "sim" when the
// program links it, else the first. Returns the selected section (null after
// an error).
config::BackendSection* read_backend(const Table& root, RuntimeConfig& c, BackendSections backends) {
  std::vector<std::string_view> types;
  config::BackendSection* fallback = backends.empty() ? nullptr : backends.front();
  for (config::BackendSection* b : backends) {
    types.push_back(b->type());
    if (b->type() == "sim") fallback = b;
  }
  const Table t = root.optional_table("backend");
  if (types.empty()) {
    t.error("type", "this program links no backend");
    return nullptr;
  }
  const std::string type = t.optional_string("type", fallback->type(), types);
  for (config::BackendSection* b : backends)
    if (b->type() == type) {
      c.backend = type;
      return b;
    }
  c.backend = std::string(fallback->type());  // reported by optional_string
  return nullptr;
}

bool read_loop(const Table& root, RuntimeConfig& c, const ConfigErrors& errors) {
  const ErrorMark mark(errors);
  const Table t = root.optional_table("loop");
  config::read_keys<LoopConfig>(t, c.loop, keys::kLoop);
  return mark.clean();
}

void read_realtime(const Table& root, RuntimeConfig& c, const ConfigErrors& errors) {
  const ErrorMark mark(errors);
  RealtimeConfig& r = c.realtime;
  const Table t = root.optional_table("realtime");
  config::read_keys<RealtimeConfig>(t, r, keys::kRealtime);
  if (mark.clean() && r.required && !r.enable) {
    t.error("required", "true needs enable = true (nothing is attempted while enable = false)");
  }
}

bool read_limits(const Table& root, RuntimeConfig& c, const ConfigErrors& errors) {
  const ErrorMark mark(errors);
  LimitsConfig& l = c.limits;
  const Table t = root.optional_table("limits");
  config::read_keys<LimitsConfig>(t, l, keys::kLimits);
  if (!mark.clean()) return false;
  std::string bad;
  for (int i = 0; i < 6; ++i) {
    if (!(l.pose_min(i) < l.pose_max(i))) {
      bad += (bad.empty() ? "" : ", ") + std::string(kAxisNames[i]) + ": " + format_number(l.pose_max(i)) +
             " <= " + format_number(l.pose_min(i));
    }
  }
  if (!bad.empty()) {
    t.error("pose_max", "every entry must be > the same entry of pose_min; not so for " + bad);
    return false;
  }
  return true;
}

// Which [watchdog] keys the file gave (the others are derived).
struct WatchdogGiven {
  bool oscillation_force = false;
};

bool read_watchdog(const Table& root, RuntimeConfig& c, const ConfigErrors& errors, WatchdogGiven& g) {
  const ErrorMark mark(errors);
  WatchdogConfig& w = c.watchdog;
  const Table t = root.optional_table("watchdog");
  config::read_keys<WatchdogConfig>(t, w, keys::kWatchdog);
  g.oscillation_force = !std::isnan(w.oscillation_force);
  if (!mark.clean()) return false;
  if (!(w.reference_park_after >= w.reference_timeout)) {
    t.error("reference_park_after", "must be >= reference_timeout = " + format_number(w.reference_timeout) +
                                        " s, got " + format_number(w.reference_park_after));
  }
  return mark.clean();
}

// The derived keys the file did not give (NaN after reading), from the loop
// rate, the delay and the force limit as read (their own defaults when those
// were bad: the error is reported there).
void resolve_watchdog(RuntimeConfig& c, bool platform_ok) {
  const double force_limit = c.limits.force > 0.0 ? c.limits.force : platform_ok ? c.platform.actuator.force_limit() : 1e300;
  const WatchdogDefaults d = watchdog_defaults(c.loop.rate_hz, c.controller.feedback_delay_cycles, force_limit);
  WatchdogConfig& w = c.watchdog;
  auto fill = [](double& v, double derived) {
    if (std::isnan(v)) v = derived;
  };
  fill(w.feedback_timeout, d.feedback_timeout);
  fill(w.feedback_jump, d.feedback_jump);
  fill(w.following_error, d.following_error);
  fill(w.following_time, d.following_time);
  fill(w.oscillation_force, d.oscillation_force);
  fill(w.oscillation_min_hz, d.oscillation_min_hz);
  fill(w.oscillation_time, d.oscillation_time);
}

void read_motion(const Table& root, RuntimeConfig& c) {
  config::read_keys<MotionConfig>(root.optional_table("motion"), c.motion, keys::kMotion);
}

void read_log(const Table& root, RuntimeConfig& c) {
  LogConfig& l = c.log;
  const Table t = root.optional_table("log");
  config::read_keys<LogConfig>(t, l, keys::kLog);
  // The ring indexes with a mask, hence the power of two.
  if (t.has("ring_capacity")) {
    if (const auto v = t.required_int("ring_capacity", 2, kMaxRingCapacity)) {
      if ((*v & (*v - 1)) != 0) {
        t.error("ring_capacity", "must be a power of two in [2, " + std::to_string(kMaxRingCapacity) + "], got " +
                                     std::to_string(*v));
      } else {
        l.ring_capacity = to_u32(*v);
      }
    }
  } else {
    t.accept({"ring_capacity"});
  }
}

// ------------------------------------------------------------------ gains

// A law's table, key by key from the law's own list (control::GainKey).
template <typename Gains>
void read_gains(const Table& t, Gains& g, std::span<const control::GainKey<Gains>> keys) {
  for (const auto& k : keys) {
    if (k.number != nullptr) {
      g.*k.number = t.optional_double(k.key, g.*k.number);
    } else if (!t.has(k.key)) {
      t.accept({k.key});
    } else if (const auto v = t.required_array(k.key, 3)) {
      g.*k.vector = Vec3((*v)[0], (*v)[1], (*v)[2]);
    }
  }
}

// Turns validate()'s issues into file:line errors at the key's line ("theta0[1]"
// is found on the line of "theta0"); a key not in the file is reported at its
// table's line, since the value it has is a default made invalid by another.
void report_issues(const Document& doc, const Table& t, const std::vector<control::GainIssue>& issues) {
  for (const auto& issue : issues) {
    const std::string base = issue.key.substr(0, issue.key.find('['));
    doc.errors().add(doc.source(), t.line_of(base), t.key_path(issue.key),
                     "must be " + issue.accepted + ", got " + format_number(issue.value));
  }
}


// tune_proposed() for this installation, remembered: a configuration is
// loaded more than once (--check-config, tests, the fuzzer's inputs share
// their platform), and the tuner's bisection takes tens of milliseconds.
control::TuningResult derive_gains(const RuntimeConfig& c) {
  const control::TuningInputs in = tuning_inputs(c);
  // The key: every number the tuner reads, bit for bit.
  std::string key;
  const auto add = [&key](const double* v, std::size_t n) { key.append(reinterpret_cast<const char*>(v), n * sizeof(double)); };
  const double scalars[] = {in.timing.rate_hz, static_cast<double>(in.timing.delay_cycles), in.timing.torque_lag,
                            in.timing.velocity_estimated ? 1.0 : 0.0, in.timing.observer_bandwidth_hz, in.payload_min,
                            in.payload_max, in.gain_margin_db, in.phase_margin_deg, in.force_limit, in.velocity_noise,
                            c.platform.mass.platform.mass, c.platform.mass.upper.mass, c.platform.mass.lower.mass,
                            c.platform.mass.upper.inertia_transverse, c.platform.mass.lower.inertia_transverse,
                            c.platform.mass.upper.com_from_joint, c.platform.mass.lower.com_from_joint, c.platform.mass.gravity,
                            c.platform.limits.soft_min, c.platform.limits.soft_max};
  add(scalars, std::size(scalars));
  for (const Vec6* v : {&in.pose_min, &in.pose_max, &in.velocity_limit, &in.acceleration_limit}) add(v->data(), 6);
  add(c.platform.mass.platform.inertia.data(), 3);
  for (int i = 0; i < kLegs; ++i) {
    add(c.platform.geometry.base_joints[static_cast<std::size_t>(i)].data(), 3);
    add(c.platform.geometry.top_joints[static_cast<std::size_t>(i)].data(), 3);
  }
  const Vec6 neutral = c.platform.neutral.as_vec(), park = c.platform.park.as_vec();
  add(neutral.data(), 6);
  add(park.data(), 6);

  static std::mutex mutex;
  static std::map<std::string, control::TuningResult> memo;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = memo.find(key); it != memo.end()) return it->second;
  }
  control::TuningResult r = control::tune_proposed(c.platform, in);
  const std::lock_guard<std::mutex> lock(mutex);
  if (memo.size() >= 256) memo.clear();
  memo.emplace(key, r);
  return r;
}

void read_tuning(const Table& t, RuntimeConfig& c, const ConfigErrors& errors) {
  const ErrorMark mark(errors);
  ControllerConfig::Tuning& u = c.controller.tuning;
  config::read_keys<ControllerConfig::Tuning>(t, u, keys::kTuning);
  if (mark.clean() && !(u.payload_max >= u.payload_min)) {
    t.error("payload_max", "must be >= payload_min = " + format_number(u.payload_min) + ", got " + format_number(u.payload_max));
  }
}

void read_controller(const Document& doc, RuntimeConfig& c, bool derive, const std::string& name_override) {
  const Table t = doc.root().optional_table("controller");
  const auto& names = control::controller_names();
  std::string name = t.optional_string("name", c.controller.name);
  if (!name_override.empty()) name = name_override;  // stewartd --controller (checked by the caller)
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string allowed;
    for (const auto& n : names) allowed += (allowed.empty() ? "\"" : ", \"") + n + "\"";
    t.error("name", "must be one of " + allowed + ", got \"" + name + "\"");
    name = c.controller.name;
  }
  c.controller.name = name;
  c.controller.feedforward = t.optional_string("feedforward", control::default_feedforward(name), {"model", "decentralised"});
  if (c.controller.feedforward == "model" && name == "as")
    t.error("feedforward", "the as law feeds its own adaptive model forward; accepted with it: \"decentralised\", got \"model\"");
  // Default: the backend's (one cycle over CAN, where a drive answers the
  // SYNC of the cycle before; the simulated sensor's latency on the sim
  // backend, known exactly).
  c.controller.feedback_delay_cycles = std::clamp(c.feedback.delay_cycles, 0, ControllerConfig::kMaxFeedbackDelayCycles);
  config::read_keys<ControllerConfig>(t, c.controller, keys::kController);
  // A memory shorter than a couple of seconds never gathers the excitation
  // the estimate needs (half a second of the platform held against gravity).
  if (const double T = c.controller.payload_forgetting_time; T > 0.0 && T < 2.0)
    t.error("payload_forgetting_time", "must be 0 (off) or at least 2 s (a shorter memory never gathers the information the estimate "
                                       "needs: about half a second of the platform held against gravity), got " + format_number(T));
  const ErrorMark tuning_mark(doc.errors());
  read_tuning(t.optional_table("tuning"), c, doc.errors());
  control::ControllerGains g = control::default_gains(name);
  // The default law's gains follow from the installation (the presets
  // proposed-paper and sun are published gains and stay as they are).
  if (name != "proposed-paper" && name != "sun") {
    if (derive && tuning_mark.clean()) {
      const control::TuningResult r = derive_gains(c);
      g.proposed = r.gains;
      c.controller.derivation = r.summary;
      if (!r.met) {
        // No gains: refuse rather than run a law without the margins asked for.
        const Table tuning = t.optional_table("tuning");
        tuning.error("phase_margin_deg",
                     "no gains of the default law keep a gain margin of " + format_number(c.controller.tuning.gain_margin_db) +
                         " dB and a phase margin of " + format_number(c.controller.tuning.phase_margin_deg) + " deg at loop.rate_hz = " +
                         format_number(c.loop.rate_hz) + " with controller.feedback_delay_cycles = " +
                         std::to_string(c.controller.feedback_delay_cycles) + " and torque_lag = " +
                         format_number(c.controller.tuning.torque_lag) +
                         " s; accepted: smaller margins, a higher rate, a shorter delay, or a narrower payload range");
      }
    } else {
      c.controller.derivation = "not derived (the configuration has errors): the reference platform's 1 kHz gains";
    }
  } else {
    c.controller.derivation = "the published preset \"" + name + "\" (not derived)";
  }

  const Table proposed = t.optional_table("proposed");
  const std::string coupling = proposed.optional_string(
      "coupling", control::to_string(g.proposed.coupling), {"constant", "length_normalised"});
  g.proposed.coupling =
      coupling == "constant" ? control::CouplingMode::kConstant : control::CouplingMode::kLengthNormalised;
  read_gains(proposed, g.proposed, control::proposed_gain_keys());

  const Table pid = t.optional_table("pid");
  read_gains(pid, g.pid, control::pid_gain_keys());

  const Table as = t.optional_table("as");
  read_gains(as, g.as, control::as_gain_keys());

  // Every law's gains are checked, not only the selected one's: a bad value
  // in the file is a mistake whichever law runs today.
  report_issues(doc, proposed, control::validate(g.proposed));
  report_issues(doc, pid, control::validate(g.pid));
  report_issues(doc, as, control::validate(g.as));
  c.controller.gains = g;
}

// ------------------------------------------------------------------ platform

// ------------------------------------------------------------------ cross-checks

// One error per bound, naming every pose and axis outside it.
void check_poses_in_box(const Table& limits, const PlatformDescription& p, const LimitsConfig& l) {
  const struct {
    const char* name;
    Vec6 x;
  } poses[] = {{"neutral", p.neutral.as_vec()}, {"park", p.park.as_vec()}};
  std::string below, above;
  for (const auto& pose : poses) {
    for (int i = 0; i < 6; ++i) {
      const std::string what =
          std::string(pose.name) + " " + kAxisNames[i] + " = " + format_number(pose.x(i)) + " " + kAxisUnits[i];
      if (pose.x(i) < l.pose_min(i)) {
        below += (below.empty() ? "" : ", ") + what + " < " + format_number(l.pose_min(i));
      }
      if (pose.x(i) > l.pose_max(i)) {
        above += (above.empty() ? "" : ", ") + what + " > " + format_number(l.pose_max(i));
      }
    }
  }
  const std::string head = "the platform's neutral and park poses ([platform.poses]) must lie inside the pose box: ";
  if (!below.empty()) limits.error("pose_min", head + below);
  if (!above.empty()) limits.error("pose_max", head + above);
}

void cross_checks(const Document& doc, const RuntimeConfig& c, bool platform_ok, bool loop_ok, bool limits_ok,
                  bool watchdog_ok, const WatchdogGiven& given) {
  const Table root = doc.root();
  const Table limits = root.optional_table("limits");
  if (platform_ok && limits_ok) {
    check_poses_in_box(limits, c.platform, c.limits);
    const double peak = c.platform.actuator.force_limit();
    if (c.limits.force > peak) {
      limits.error("force", "must be <= the actuator's peak force " + format_number(peak) +
                                " N ([platform.actuator]), or 0 for the peak; got " + format_number(c.limits.force));
    }
  }
  if (loop_ok && watchdog_ok) {
    // Against the control period: a timeout shorter than two periods would
    // fault on one late frame; a swing cannot reverse more than once a cycle.
    const Table wd = root.optional_table("watchdog");
    const double period = 1.0 / c.loop.rate_hz;
    const std::string at_rate = " at loop.rate_hz = " + format_number(c.loop.rate_hz) + ", got ";
    const double min_timeout = kMinFeedbackTimeoutPeriods * period;
    if (c.watchdog.feedback_timeout < min_timeout) {
      wd.error("feedback_timeout", "must be >= 2 control periods = " + format_number(min_timeout) + " s" + at_rate +
                                       format_number(c.watchdog.feedback_timeout));
    }
    if (c.watchdog.following_time < min_timeout) {
      wd.error("following_time", "must be >= 2 control periods = " + format_number(min_timeout) + " s" + at_rate +
                                     format_number(c.watchdog.following_time));
    }
    const double nyquist = 0.5 * c.loop.rate_hz;
    if (c.watchdog.oscillation_min_hz > nyquist) {
      wd.error("oscillation_min_hz", "must be <= half the loop rate = " + format_number(nyquist) + " Hz" + at_rate +
                                         format_number(c.watchdog.oscillation_min_hz));
    }
    // (The default never exceeds the limit.)
    if (platform_ok && limits_ok && given.oscillation_force) {
      const double limit = c.limits.force > 0.0 ? c.limits.force : c.platform.actuator.force_limit();
      if (c.watchdog.oscillation_force > limit) {
        wd.error("oscillation_force", "must be <= the force limit " + format_number(limit) +
                                          " N ([limits] force, or the actuator's peak): no force swings by twice more; got " +
                                          format_number(c.watchdog.oscillation_force));
      }
    }
  }
}

LoadResult<RuntimeConfig> read_all(const Document& doc, ConfigErrors& errors, const std::string& base_dir,
                                   BackendSections backends, const LoadOptions& options) {
  RuntimeConfig c;
  c.source = doc.source();
  ConfigErrors included;
  const Table root = doc.root();

  const ErrorMark platform_mark(errors);
  auto platform = config::read_platform_or_file(doc, base_dir, included);
  const bool platform_ok = platform.has_value() && platform_mark.clean();
  if (platform) c.platform = *platform;

  config::BackendSection* selected = read_backend(root, c, backends);
  const bool loop_ok = read_loop(root, c, errors);
  // Every backend's tables, whichever runs (each reads only its own).
  for (config::BackendSection* b : backends)
    b->read(doc, config::BackendContext{.platform = c.platform, .rate_hz = c.loop.rate_hz, .selected = b == selected, .base_dir = base_dir});
  if (selected) c.feedback = selected->feedback();
  read_realtime(root, c, errors);
  const bool limits_ok = read_limits(root, c, errors);
  WatchdogGiven watchdog_given;
  const bool watchdog_ok = read_watchdog(root, c, errors, watchdog_given);
  read_motion(root, c);
  read_safety(root, c);
  read_host_config(doc, c);
  cueing::read_washout_config(root.optional_table("washout"), c.washout);
  // After everything the default law's gains are derived from.
  read_controller(doc, c, options.derive_gains && platform_ok && loop_ok && limits_ok && doc.ok(), options.controller_name);
  resolve_watchdog(c, platform_ok);
  read_log(root, c);
  if (doc.ok()) cross_checks(doc, c, platform_ok, loop_ok, limits_ok, watchdog_ok, watchdog_given);
  if (doc.ok() && platform_ok && limits_ok) check_safety(root, c);

  doc.report_unknown_keys(true);
  errors.sort_by_line();

  LoadResult<RuntimeConfig> r;
  r.errors = errors.lines();
  r.errors.insert(r.errors.end(), included.lines().begin(), included.lines().end());
  if (r.errors.empty() && doc.ok() && platform) r.value = std::move(c);
  return r;
}

}  // namespace

control::TuningInputs tuning_inputs(const RuntimeConfig& c) {
  control::TuningInputs in;
  in.timing.rate_hz = c.loop.rate_hz;
  in.timing.delay_cycles = c.controller.feedback_delay_cycles;
  in.timing.torque_lag = c.controller.tuning.torque_lag;
  in.timing.velocity_estimated = c.feedback.velocity_estimated;  // e.g. the CAN master's observer on positions
  in.timing.observer_bandwidth_hz = c.feedback.observer_bandwidth_hz;
  in.payload_min = c.controller.tuning.payload_min;
  in.payload_max = c.controller.tuning.payload_max;
  in.gain_margin_db = c.controller.tuning.gain_margin_db;
  in.phase_margin_deg = c.controller.tuning.phase_margin_deg;
  in.pose_min = c.limits.pose_min;
  in.pose_max = c.limits.pose_max;
  in.velocity_limit = c.limits.velocity;
  in.acceleration_limit = c.limits.acceleration;
  in.force_limit = c.limits.force > 0.0 ? c.limits.force : c.platform.actuator.force_limit();
  // The velocity noise the gains are sized for: the key, or the backend's
  // (measured velocity, or the observer's from the position noise; the sim
  // sensor's as configured, none known on CAN).
  in.velocity_noise = c.controller.tuning.velocity_noise;
  if (in.velocity_noise <= 0.0)
    in.velocity_noise = in.timing.velocity_estimated ? control::observer_velocity_noise(in.timing, c.feedback.position_noise)
                                                     : c.feedback.velocity_noise;
  return in;
}

std::vector<config::KeyDoc> documented_keys() {
  std::vector<config::KeyDoc> out;
  config::add_docs<LoopConfig>(out, "loop", keys::kLoop);
  config::add_docs<RealtimeConfig>(out, "realtime", keys::kRealtime);
  config::add_docs<LimitsConfig>(out, "limits", keys::kLimits);
  config::add_docs<WatchdogConfig>(out, "watchdog", keys::kWatchdog);
  config::add_docs<MotionConfig>(out, "motion", keys::kMotion);
  config::add_docs<LogConfig>(out, "log", keys::kLog);
  config::add_docs<ControllerConfig>(out, "controller", keys::kController);
  config::add_docs<ControllerConfig::Tuning>(out, "controller.tuning", keys::kTuning);
  for (config::KeyDoc& k : documented_host_keys()) out.push_back(std::move(k));
  for (config::KeyDoc& k : cueing::documented_washout_keys()) out.push_back(std::move(k));
  return out;
}

LoadResult<RuntimeConfig> load_runtime_config(const std::string& path, BackendSections backends,
                                              const LoadOptions& options) {
  ConfigErrors errors;
  const Document doc = Document::load(path, errors);
  return read_all(doc, errors, std::filesystem::path(path).parent_path().string(), backends, options);
}

LoadResult<RuntimeConfig> parse_runtime_config(std::string_view text, std::string source_name, BackendSections backends,
                                               std::string base_dir, const LoadOptions& options) {
  if (base_dir.empty()) base_dir = std::filesystem::path(source_name).parent_path().string();
  ConfigErrors errors;
  const Document doc = Document::parse(text, std::move(source_name), errors);
  return read_all(doc, errors, base_dir, backends, options);
}

}  // namespace stewart::runtime

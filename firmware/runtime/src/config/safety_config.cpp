// [safety]: the base's safety inputs and outputs (runtime/safety.hpp),
// read by hand: named sub-tables, each with a role and a source whose keys
// depend on its kind, which a key list cannot say.
//
//   [safety]
//   input_timeout = 0.3        # [s]
//   power_hold_time = 60.0     # [s] with a power input
//   [safety.inputs.NAME]
//   role = "estop_chain" | "interlock" | "enable_key" | "limit" | "power"
//   source = "drive" (leg, bit) | "io" (bus, node, group, bit) | "gpio" (chip, line)
//   healthy = "low" | "high"   # default: "low" for a drive's 0x60FD bit (the function inactive), "high" otherwise
//   debounce = 0.005           # [s]
//   leg = 1..6, side = "lower" | "upper"   # limit (a drive's bit 0 / 1 gives both)
//   [safety.outputs.NAME]
//   role = "motion_active" | "fault" | "ready"
//   source = "io" | "gpio", on = "high" | "low"
#include "safety_config.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "stewart/config/toml_writer.hpp"
#include "stewart/runtime/motion.hpp"

namespace stewart::runtime {

namespace {

using config::Range;
using config::Table;

constexpr std::string_view kInputRoles[] = {"estop_chain", "interlock", "enable_key", "limit", "power"};
constexpr std::string_view kOutputRoles[] = {"motion_active", "fault", "ready"};

// The source keys of one line; nullopt after an error (reported).
std::optional<hal::DigitalSource> read_source(const Table& t, bool output) {
  const auto kind = output ? t.required_string("source", {"io", "gpio"}) : t.required_string("source", {"drive", "io", "gpio"});
  if (!kind) return std::nullopt;
  hal::DigitalSource s;
  if (*kind == "drive") {
    s.kind = hal::DigitalSource::Kind::kDrive;
    const auto leg = t.required_int("leg", 1, kLegs);
    const auto bit = t.required_int("bit", 0, 31);
    if (!leg || !bit) return std::nullopt;
    s.leg = static_cast<int>(*leg) - 1;
    s.bit = static_cast<std::uint8_t>(*bit);
  } else if (*kind == "io") {
    s.kind = hal::DigitalSource::Kind::kIoModule;
    const auto bus = t.required_int("bus", 0, 7);
    const auto node = t.required_int("node", 1, 127);
    const std::int64_t group = t.optional_int("group", 1, 1, 8);
    const auto bit = t.required_int("bit", 0, 7);
    if (!bus || !node || !bit) return std::nullopt;
    s.bus = static_cast<int>(*bus);
    s.node = static_cast<std::uint8_t>(*node);
    s.group = static_cast<std::uint8_t>(group);
    s.bit = static_cast<std::uint8_t>(*bit);
  } else {
    s.kind = hal::DigitalSource::Kind::kGpio;
    const auto chip = t.required_string("chip");
    const auto line = t.required_int("line", 0, 1023);
    if (!chip || !line) return std::nullopt;
    if (chip->empty()) {
      t.error("chip", "must name a GPIO chip (e.g. \"gpiochip0\"), got \"\"");
      return std::nullopt;
    }
    s.chip = *chip;
    s.line = static_cast<int>(*line);
  }
  return s;
}

bool same_line(const hal::DigitalSource& a, const hal::DigitalSource& b) {
  if (a.kind != b.kind) return false;
  switch (a.kind) {
    case hal::DigitalSource::Kind::kDrive: return a.leg == b.leg && a.bit == b.bit;
    case hal::DigitalSource::Kind::kIoModule: return a.bus == b.bus && a.node == b.node && a.group == b.group && a.bit == b.bit;
    case hal::DigitalSource::Kind::kGpio: return a.chip == b.chip && a.line == b.line;
  }
  return false;
}

// A table's sub-table names in file order (the reader gives them sorted):
// the inputs are numbered as the file lists them.
std::vector<std::string> in_file_order(const Table& t) {
  std::vector<std::string> names = t.keys();
  std::stable_sort(names.begin(), names.end(),
                   [&t](const std::string& a, const std::string& b) { return t.line_of(a) < t.line_of(b); });
  return names;
}

}  // namespace

void read_safety(const Table& root, RuntimeConfig& c) {
  const Table t = root.optional_table("safety");
  if (!t.present()) return;
  SafetyConfig& s = c.safety;
  s.input_timeout = t.optional_double("input_timeout", s.input_timeout, Range::left_open(0.0, 10.0));
  s.power_hold_time = t.optional_double("power_hold_time", s.power_hold_time, Range::closed(0.0, 86400.0));
  s.rescue_velocity = t.optional_double("rescue_velocity", s.rescue_velocity, Range::left_open(0.0, 0.1));
  s.rescue_acceleration = t.optional_double("rescue_acceleration", s.rescue_acceleration, Range::left_open(0.0, 1.0));
  s.brake_test_factor = t.optional_double("brake_test_factor", s.brake_test_factor, Range::left_open(1.0, 3.0));
  s.brake_test_time = t.optional_double("brake_test_time", s.brake_test_time, Range::left_open(0.0, 10.0));
  s.brake_test_ramp = t.optional_double("brake_test_ramp", s.brake_test_ramp, Range::left_open(0.0, 2.0));
  s.brake_test_max_travel = t.optional_double("brake_test_max_travel", s.brake_test_max_travel, Range::left_open(0.0, 0.05));
  s.brake_test_record = t.optional_string("brake_test_record", s.brake_test_record);
  s.brake_test_fail_refuses = t.optional_bool("brake_test_fail_refuses", s.brake_test_fail_refuses);
  s.brake_test_every_parks = static_cast<int>(t.optional_int("brake_test_every_parks", s.brake_test_every_parks, 0, 1000000));
  if (s.brake_test_every_parks > 0 && s.brake_test_record.empty())
    t.error("brake_test_every_parks", "counts the parks in brake_test_record: set brake_test_record too (e.g. "
                                      "\"/var/lib/stewart/brake-test.toml\")");
  s.brake_test_at_park = t.optional_bool("brake_test_at_park", s.brake_test_at_park);
  if (s.brake_test_at_park && s.brake_test_every_parks == 0)
    t.error("brake_test_at_park", "runs the test brake_test_every_parks asks for: set brake_test_every_parks > 0 too");

  const Table inputs = t.optional_table("inputs");
  for (const std::string& name : in_file_order(inputs)) {
    const Table in = inputs.required_table(name);
    if (static_cast<int>(s.inputs.size()) >= kMaxSafetyInputs) {
      inputs.error(name, "at most " + std::to_string(kMaxSafetyInputs) + " inputs");
      break;
    }
    SafetyInput x;
    x.name = name;
    const auto role = in.required_string("role", kInputRoles);
    const auto src = read_source(in, false);
    if (!role || !src) {
      in.accept({"healthy", "debounce", "leg", "side", "bit", "bus", "node", "group", "chip", "line"});
      continue;
    }
    const std::size_t r = static_cast<std::size_t>(std::find(std::begin(kInputRoles), std::end(kInputRoles), *role) - std::begin(kInputRoles));
    x.role = static_cast<SafetyRole>(r);
    x.source = *src;
    const bool drive = src->kind == hal::DigitalSource::Kind::kDrive;
    x.healthy_high = in.optional_string("healthy", drive ? "low" : "high", {"low", "high"}) == "high";
    x.debounce = in.optional_double("debounce", x.debounce, Range::closed(0.0, 1.0));
    if (x.role == SafetyRole::kLimit) {
      // A drive's limit switch bits name the leg and the side themselves.
      const bool drive_limit = drive && src->bit <= 1;
      const int leg_default = drive ? src->leg + 1 : 0;
      const std::int64_t leg = drive ? leg_default : in.optional_int("leg", 0, 1, kLegs);
      if (leg == 0) {
        in.error("leg", "a limit switch on an I/O module or a GPIO line must say its leg: leg = 1..6");
        continue;
      }
      if (drive && in.has("leg")) in.accept({"leg"});
      x.leg = static_cast<int>(leg) - 1;
      const std::string side_default = drive_limit ? (src->bit == 0 ? "lower" : "upper") : "";
      const std::string side = in.optional_string("side", side_default, {"lower", "upper"});
      if (side.empty()) {
        in.error("side", "a limit switch must say which end it guards: side = \"lower\" or \"upper\" (a drive's 0x60FD bit 0 "
                         "and 1 say it themselves)");
        continue;
      }
      x.side = side == "lower" ? -1 : 1;
    } else {
      in.accept({"leg", "side"});
    }
    for (const SafetyInput& y : s.inputs)
      if (same_line(y.source, x.source)) in.error("source", "the same line as input \"" + y.name + "\"");
    s.inputs.push_back(x);
  }

  const Table outputs = t.optional_table("outputs");
  for (const std::string& name : in_file_order(outputs)) {
    const Table out = outputs.required_table(name);
    if (static_cast<int>(s.outputs.size()) >= kMaxSafetyOutputs) {
      outputs.error(name, "at most " + std::to_string(kMaxSafetyOutputs) + " outputs");
      break;
    }
    SafetyOutput x;
    x.name = name;
    const auto role = out.required_string("role", kOutputRoles);
    const auto src = read_source(out, true);
    if (!role || !src) {
      out.accept({"on", "bit", "bus", "node", "group", "chip", "line"});
      continue;
    }
    const std::size_t r = static_cast<std::size_t>(std::find(std::begin(kOutputRoles), std::end(kOutputRoles), *role) - std::begin(kOutputRoles));
    x.role = static_cast<OutputRole>(r);
    x.source = *src;
    x.on_high = out.optional_string("on", "high", {"low", "high"}) == "high";
    for (const SafetyOutput& y : s.outputs)
      if (same_line(y.source, x.source)) out.error("source", "the same line as output \"" + y.name + "\"");
    s.outputs.push_back(x);
  }
}

void check_safety(const Table& root, const RuntimeConfig& c) {
  const SafetyConfig& s = c.safety;
  const bool power = std::any_of(s.inputs.begin(), s.inputs.end(), [](const SafetyInput& i) { return i.role == SafetyRole::kPower; });
  const Table t = root.optional_table("safety");
  if (!power) return;
  if (!(s.power_hold_time > 0.0)) {
    t.error("power_hold_time", "a power input is configured: say how long the UPS holds the base after mains fail, in (0, 86400] s");
    return;
  }
  // The park that power loss starts must end before the UPS does: from
  // standing at any corner of the [limits] pose box (the farthest the
  // platform can be), at the engage speed (a moving platform first comes to
  // rest: [motion] stop_deceleration from the [limits] velocity).
  double worst = 0.0;
  for (int corner = 0; corner < 64; ++corner) {
    Vec6 p;
    for (int a = 0; a < 6; ++a) p[a] = (corner >> a) & 1 ? c.limits.pose_max[a] : c.limits.pose_min[a];
    const MovePath park(Pose::from_vec(p), c.platform.park, c.motion.engage_velocity, c.motion.engage_acceleration);
    worst = std::max(worst, park.duration());
  }
  const double stop = c.limits.velocity.maxCoeff() / c.motion.stop_deceleration;
  if (worst + stop > s.power_hold_time)
    t.error("power_hold_time",
            "the UPS holds " + config::format_number(s.power_hold_time) + " s, but the park after a mains failure can take " +
                config::format_number(std::ceil((worst + stop) * 10.0) / 10.0) + " s (from a corner of the [limits] pose box at " +
                "[motion] engage_velocity = " + config::format_number(c.motion.engage_velocity) +
                " m/s, after a stop from the [limits] velocity at stop_deceleration = " + config::format_number(c.motion.stop_deceleration) +
                "); accepted: a longer hold time, a faster engage_velocity/engage_acceleration, or a smaller pose box");
}

std::string describe_safety_line(const SafetyInput& i) {
  std::string s = "input \"" + i.name + "\": " + to_string(i.role) + ", " + hal::describe(i.source) + ", healthy " +
                  (i.healthy_high ? "high" : "low") + ", debounce " + config::format_number(i.debounce * 1e3) + " ms";
  if (i.role == SafetyRole::kLimit) s += ", leg " + std::to_string(i.leg + 1) + (i.side < 0 ? " lower" : " upper") + " end";
  return s;
}

std::string describe_safety(const SafetyConfig& s) {
  config::TomlWriter o;
  o.table("safety");
  o.kv("input_timeout", config::toml_number(s.input_timeout));
  o.kv("power_hold_time", config::toml_number(s.power_hold_time));
  o.kv("rescue_velocity", config::toml_number(s.rescue_velocity));
  o.kv("rescue_acceleration", config::toml_number(s.rescue_acceleration));
  o.kv("brake_test_factor", config::toml_number(s.brake_test_factor));
  o.kv("brake_test_time", config::toml_number(s.brake_test_time));
  o.kv("brake_test_ramp", config::toml_number(s.brake_test_ramp));
  o.kv("brake_test_max_travel", config::toml_number(s.brake_test_max_travel));
  o.kv("brake_test_record", config::toml_string(s.brake_test_record));
  o.kv("brake_test_fail_refuses", s.brake_test_fail_refuses ? "true" : "false");
  o.kv("brake_test_every_parks", std::to_string(s.brake_test_every_parks));
  o.kv("brake_test_at_park", s.brake_test_at_park ? "true" : "false");
  auto source = [&o](const hal::DigitalSource& src) {
    switch (src.kind) {
      case hal::DigitalSource::Kind::kDrive:
        o.kv("source", config::toml_string("drive"));
        o.kv("leg", std::to_string(src.leg + 1));
        o.kv("bit", std::to_string(src.bit));
        break;
      case hal::DigitalSource::Kind::kIoModule:
        o.kv("source", config::toml_string("io"));
        o.kv("bus", std::to_string(src.bus));
        o.kv("node", std::to_string(src.node));
        o.kv("group", std::to_string(src.group));
        o.kv("bit", std::to_string(src.bit));
        break;
      case hal::DigitalSource::Kind::kGpio:
        o.kv("source", config::toml_string("gpio"));
        o.kv("chip", config::toml_string(src.chip));
        o.kv("line", std::to_string(src.line));
        break;
    }
  };
  int n = 0;
  for (const SafetyInput& i : s.inputs) {
    o.table("safety.inputs." + i.name);
    const std::string number = std::to_string(++n);
    o.comment("input " + number + " (stewartd --inject input-open@SECONDS:" + number + "): " + describe_safety_line(i));
    o.kv("role", config::toml_string(to_string(i.role)));
    source(i.source);
    o.kv("healthy", config::toml_string(i.healthy_high ? "high" : "low"));
    o.kv("debounce", config::toml_number(i.debounce));
    if (i.role == SafetyRole::kLimit) {
      if (i.source.kind != hal::DigitalSource::Kind::kDrive) o.kv("leg", std::to_string(i.leg + 1));
      o.kv("side", config::toml_string(i.side < 0 ? "lower" : "upper"));
    }
  }
  for (const SafetyOutput& out : s.outputs) {
    o.table("safety.outputs." + out.name);
    o.kv("role", config::toml_string(to_string(out.role)));
    source(out.source);
    o.kv("on", config::toml_string(out.on_high ? "high" : "low"));
  }
  return o.take();
}

}  // namespace stewart::runtime

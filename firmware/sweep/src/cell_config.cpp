// A cell's configuration from the base file (see cell_config.hpp).
#include "stewart/sweep/cell_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "stewart/config/reader.hpp"
#include "stewart/daemon/daemon_config.hpp"

namespace stewart::sweep {

namespace {

using config::format_number;

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// The header of an explicit table, "[sim.sensor]  # comment" -> "sim.sensor";
// empty for anything else (keys, arrays of tables, quoted names).
std::string header_name(std::string_view line) {
  std::string_view s = trim(line);
  if (s.size() < 3 || s[0] != '[' || s[1] == '[') return {};
  const auto close = s.find(']');
  if (close == std::string_view::npos) return {};
  const std::string_view rest = trim(s.substr(close + 1));
  if (!rest.empty() && rest[0] != '#') return {};
  std::string name;
  for (const char ch : s.substr(1, close - 1))
    if (ch != ' ' && ch != '\t') name += ch;
  if (name.find_first_of("\"'") != std::string::npos) return {};
  return name;
}

// Whether `line` is `key = ...` (a bare key on its own line).
bool is_key_line(std::string_view line, std::string_view key) {
  std::string_view s = trim(line);
  if (s.substr(0, key.size()) != key) return false;
  s = trim(s.substr(key.size()));
  return !s.empty() && s[0] == '=';
}

std::vector<std::string> split_lines(std::string_view text) {
  std::vector<std::string> lines;
  std::size_t at = 0;
  while (at < text.size()) {
    const auto nl = text.find('\n', at);
    if (nl == std::string_view::npos) {
      lines.emplace_back(text.substr(at));
      break;
    }
    lines.emplace_back(text.substr(at, nl - at));
    at = nl + 1;
  }
  return lines;
}

config::Table find_table(const config::Document& doc, const std::string& dotted) {
  config::Table t = doc.root();
  std::size_t at = 0;
  while (at <= dotted.size()) {
    const auto dot = dotted.find('.', at);
    const std::string part = dotted.substr(at, dot == std::string::npos ? std::string::npos : dot - at);
    t = t.optional_table(part);
    if (dot == std::string::npos) break;
    at = dot + 1;
  }
  return t;
}

bool same(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(b)); }

}  // namespace

config::LoadResult<BaseConfig> load_base(const std::string& path) {
  config::LoadResult<BaseConfig> out;
  config::LoadResult<daemon::DaemonConfig> loaded = daemon::load_daemon_config(path);
  if (!loaded.ok()) {
    out.errors = std::move(loaded.errors);
    return out;
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) {
    out.errors.push_back(path + ": cannot read the file again after loading it");
    return out;
  }
  BaseConfig b;
  b.path = path;
  b.text = text.str();
  b.base_dir = std::filesystem::path(path).parent_path().string();
  b.config = std::move(*loaded.value);
  if (b.config.backend != "sim")
    b.notes.push_back("[backend] type = \"can\" is not used: every cell runs on the simulated plant");
  if (b.config.host.enable) b.notes.push_back("[host] enable = true is not used: every cell is a scripted run");
  if (!b.config.log.path.empty())
    b.notes.push_back("[log] path = \"" + b.config.log.path + "\" is not used: --logs writes one log per cell into DIR/logs");
  out.value = std::move(b);
  return out;
}

double feedback_timeout_floor(const Cell& c) { return (c.delay_cycles + 2) / c.rate_hz; }

std::vector<OverlayKey> cell_overlay(const Cell& c, bool feedback_timeout) {
  const bool exact = c.velocity == sim::VelocitySource::kExact;
  std::vector<OverlayKey> k = {
      {"loop", "rate_hz", format_number(c.rate_hz)},
      {"sim.sensor", "latency_cycles", std::to_string(c.delay_cycles)},
      {"sim.sensor", "velocity", std::string("\"") + sim::to_string(c.velocity) + "\""},
      {"sim.sensor", "position_noise", format_number(c.noise_um * 1e-6)},
      // Noise on a measured velocity only; an estimate carries the position noise.
      {"sim.sensor", "velocity_noise", format_number(exact ? c.noise_um * 1e-3 : 0.0)},
      {"sim.sensor", "seed", std::to_string(c.seed())},
      {"controller", "name", "\"" + c.controller + "\""},
      {"controller", "feedforward", "\"" + c.feedforward + "\""},
      {"controller", "feedback_delay_cycles", std::to_string(c.delay_cycles)},
  };
  if (feedback_timeout) k.push_back({"watchdog", "feedback_timeout", format_number(feedback_timeout_floor(c))});
  return k;
}

std::string overlay_toml(const std::vector<OverlayKey>& keys) {
  std::string out;
  std::string table;
  for (const OverlayKey& k : keys) {
    if (k.table != table) {
      out += (out.empty() ? "[" : "\n[") + k.table + "]\n";
      table = k.table;
    }
    out += k.key + " = " + k.value + "\n";
  }
  return out;
}

OverlayResult apply_overlay(std::string_view text, const std::string& source, const std::vector<OverlayKey>& keys) {
  config::ConfigErrors errors;
  const config::Document doc = config::Document::parse(text, source, errors);
  if (!doc.ok()) return {{}, errors.empty() ? source + ": cannot parse" : errors.lines().front()};
  const std::vector<std::string> lines = split_lines(text);
  std::map<std::size_t, std::string> replaced;              // line index -> new line
  std::map<std::size_t, std::vector<std::string>> inserted;  // below line index
  std::vector<std::pair<std::string, std::vector<std::string>>> appended;  // new tables, in order
  for (const OverlayKey& k : keys) {
    const std::string line = k.key + " = " + k.value + "  # stewart-sweep";
    const config::Table t = find_table(doc, k.table);
    const auto where = [&](int n) { return source + ":" + std::to_string(n) + ": [" + k.table + "] " + k.key; };
    if (!t.present()) {
      auto it = std::find_if(appended.begin(), appended.end(), [&](const auto& a) { return a.first == k.table; });
      if (it == appended.end()) {
        appended.push_back({k.table, {}});
        it = appended.end() - 1;
      }
      it->second.push_back(line);
      continue;
    }
    if (t.has(k.key)) {
      const int n = t.line_of(k.key);
      const auto i = static_cast<std::size_t>(n - 1);
      if (n < 1 || i >= lines.size() || !is_key_line(lines[i], k.key))
        return {{}, where(n) + ": the sweep sets this key; write it as `" + k.key + " = VALUE` on a line of its own under [" + k.table + "]"};
      replaced[i] = line;
      continue;
    }
    const int h = t.line();
    const auto i = static_cast<std::size_t>(h - 1);
    if (h < 1 || i >= lines.size() || header_name(lines[i]) != k.table)
      return {{}, where(h) + ": the sweep adds this key; write the table as a `[" + k.table + "]` header (not dotted keys or an inline table)"};
    inserted[i].push_back(line);
  }
  std::string out;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto r = replaced.find(i);
    out += r != replaced.end() ? r->second : lines[i];
    out += '\n';
    if (const auto in = inserted.find(i); in != inserted.end())
      for (const std::string& l : in->second) out += l + '\n';
  }
  for (const auto& [table, ls] : appended) {
    out += "\n[" + table + "]  # stewart-sweep\n";
    for (const std::string& l : ls) out += l + '\n';
  }
  return {out, {}};
}

namespace {

struct Parsed {
  config::LoadResult<daemon::DaemonConfig> loaded;
  std::vector<OverlayKey> keys;
  std::string overlay_error;
};

Parsed parse_cell(const BaseConfig& base, const Cell& c, const std::string& source, bool feedback_timeout) {
  Parsed p;
  p.keys = cell_overlay(c, feedback_timeout);
  const OverlayResult merged = apply_overlay(base.text, base.path, p.keys);
  if (!merged.error.empty()) {
    p.overlay_error = merged.error;
    return p;
  }
  p.loaded = daemon::parse_daemon_config(merged.text, source, base.base_dir);
  return p;
}

}  // namespace

CellConfig make_cell_config(const BaseConfig& base, const Cell& c) {
  CellConfig out;
  const std::string source = base.path + " (with the sweep's keys for " + c.key() + ")";
  // The watchdog as the file (or the loader's default) has it, unless the
  // loader refuses it or it is shorter than the cell's delay needs.
  Parsed p = parse_cell(base, c, source, false);
  const bool timeout_fits = p.overlay_error.empty() && p.loaded.ok() && p.loaded.value->watchdog.feedback_timeout >= feedback_timeout_floor(c);
  if (p.overlay_error.empty() && !timeout_fits) {
    p = parse_cell(base, c, source, true);
    out.feedback_timeout_raised = true;
  }
  if (!p.overlay_error.empty()) {
    out.errors.push_back(p.overlay_error);
    return out;
  }
  config::LoadResult<daemon::DaemonConfig>& loaded = p.loaded;
  if (!loaded.ok()) {
    out.errors = std::move(loaded.errors);
    out.errors.push_back("(the keys the sweep wrote into " + base.path + ":\n" + overlay_toml(p.keys) + ")");
    return out;
  }
  out.runtime = std::move(*loaded.value);
  const daemon::DaemonConfig& r = out.runtime;
  const sim::SensorConfig& s = r.sim.sensor;
  const bool exact = c.velocity == sim::VelocitySource::kExact;
  // The loader read the cell's values back, or the overlay went wrong.
  const auto expect = [&](bool ok, const std::string& what) {
    if (!ok) out.errors.push_back(source + ": " + what + " does not read back as the sweep wrote it");
  };
  expect(same(r.loop.rate_hz, c.rate_hz), "[loop] rate_hz");
  expect(s.latency_cycles == c.delay_cycles, "[sim.sensor] latency_cycles");
  expect(r.controller.feedback_delay_cycles == c.delay_cycles, "[controller] feedback_delay_cycles");
  expect(s.velocity == c.velocity, "[sim.sensor] velocity");
  expect(same(s.position_noise, c.noise_um * 1e-6), "[sim.sensor] position_noise");
  expect(same(s.velocity_noise, exact ? c.noise_um * 1e-3 : 0.0), "[sim.sensor] velocity_noise");
  expect(s.seed == c.seed(), "[sim.sensor] seed");
  expect(r.controller.name == c.controller, "[controller] name");
  expect(r.controller.feedforward == c.feedforward, "[controller] feedforward");
  // The observer reads the plant at the cycle's instant: a period must be a
  // whole number of plant steps, or the plant would run ahead of the cycle.
  const double steps = r.sim.rate_hz / c.rate_hz;
  if (!(steps >= 1.0) || std::abs(steps - std::round(steps)) > 1e-9) {
    char period[32];
    std::snprintf(period, sizeof period, "%.4g", 1e3 / c.rate_hz);
    out.errors.push_back("rate " + format_number(c.rate_hz) + " Hz: the plant steps at [sim] rate_hz = " + format_number(r.sim.rate_hz) +
                         " Hz, and a control period of " + period +
                         " ms is not a whole number of its steps (the plant would not be at the cycle's instant when measured); "
                         "use a rate that divides " + format_number(r.sim.rate_hz) + " Hz");
  }
  // The payload: the plant's platform body only; the runtime keeps the
  // nominal platform its controller (and FK, limits) were configured with.
  out.plant_platform = r.platform;
  out.plant_platform.mass.platform.mass *= c.payload_scale;
  out.plant_platform.mass.platform.inertia *= c.payload_scale;
  out.plant_platform.mass.platform.com.x() += c.com_m;
  return out;
}

}  // namespace stewart::sweep

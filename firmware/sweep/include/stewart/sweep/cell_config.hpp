// A cell's configuration: the base file (stewartd's TOML) with the cell's keys
// written into it, as a user would edit the file, then read by the real loader
// (stewart/runtime/config_loader.hpp), so that every default the loader
// derives from the rate and the delay applies to the cell as it would to the
// user's file. The payload is the exception: it changes the plant only (a
// modified copy of the platform's mass properties), never what the runtime
// and its controller are told.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "stewart/config/platform_config.hpp"
#include "stewart/daemon/daemon_config.hpp"
#include "stewart/sweep/grid.hpp"

namespace stewart::sweep {

struct BaseConfig {
  std::string path;               // as given
  std::string text;               // the file's text
  std::string base_dir;           // its directory: platform_file is relative to it
  daemon::DaemonConfig config;  // the file alone, as stewartd loads it
  std::vector<std::string> notes; // what the sweep does not take from it (backend, host, log)
};

// Reads and validates the base file; every error as `file:line: key: message`.
config::LoadResult<BaseConfig> load_base(const std::string& path);

// One key the sweep writes: `key = value` (value a TOML literal) in [table].
struct OverlayKey {
  std::string table;  // dotted: "sim.sensor"
  std::string key;
  std::string value;
};

// The keys of a cell: [loop] rate_hz; [sim.sensor] latency_cycles, velocity,
// position_noise, velocity_noise, seed; [controller] name,
// feedback_delay_cycles; with `feedback_timeout`, also [watchdog]
// feedback_timeout = feedback_timeout_floor(c).
std::vector<OverlayKey> cell_overlay(const Cell& c, bool feedback_timeout = false);
// The shortest feedback timeout a cell runs with [s]: d cycles of delay plus
// the two periods the loader asks for anyway. make_cell_config() writes it
// only when the cell's configuration without it (the base's value, or what
// the loader derives) is shorter or refused: a delayed sample would read
// stale, or the loader refuse the rate.
double feedback_timeout_floor(const Cell& c);

// Writes the keys into `text` (a valid TOML document named `source`): a key
// already in its table has its line replaced, a missing key goes below its
// table's header, a missing table is appended. Error (text empty) when a key
// cannot be placed that way (e.g. written as a dotted key or inline table).
struct OverlayResult {
  std::string text;
  std::string error;
};
OverlayResult apply_overlay(std::string_view text, const std::string& source, const std::vector<OverlayKey>& keys);

// `[table]\nkey = value` blocks, for messages.
std::string overlay_toml(const std::vector<OverlayKey>& keys);

struct CellConfig {
  daemon::DaemonConfig runtime;     // what the runtime (and its controller) is told
  PlatformDescription plant_platform; // the plant's platform: the payload applied
  bool feedback_timeout_raised = false;
  std::vector<std::string> errors;    // empty when the cell can run
};
CellConfig make_cell_config(const BaseConfig& base, const Cell& c);

}  // namespace stewart::sweep

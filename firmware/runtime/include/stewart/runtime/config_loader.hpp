// Loads stewartd's whole configuration (stewart/runtime/config.hpp) from one
// TOML file and validates it before anything is enabled: each table on its
// own, then the values against each other and against the platform's geometry
// (poses inside the pose box, force limit within the actuator's peak, timeouts
// against the control period). The schema is documented, key by key, in
// firmware/config/stewartd.toml.
//
// The platform comes either from the file's own [platform] table or from the
// file named by the top-level key `platform_file` (relative to the directory
// of the file that names it); only [platform] is read from that file.
//
// Nothing throws: every error found is returned as `file:line: key: message`,
// all of them in one run. Start-up code only: it allocates.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

#include "stewart/config/platform_config.hpp"
#include "stewart/runtime/config.hpp"

namespace stewart::runtime {

using config::LoadResult;

// Reads and validates the file at `path`. RuntimeConfig::source is set to path.
// A `controller_name` (one of control::controller_names(); stewartd
// --controller) replaces [controller] name: the file's gains for that law,
// and the gains derived for the installation, apply as they would had the
// file named it.
LoadResult<RuntimeConfig> load_runtime_config(const std::string& path, const std::string& controller_name = {});
// The same, for a program that runs the drives, not the control law
// (stewart-drive-sim): every table is read and checked, but the default law's
// gains are not derived (the file's and the built-in ones stay; the
// derivation is what takes time on a slow machine or an emulated guest).
LoadResult<RuntimeConfig> load_runtime_config_for_drives(const std::string& path);

// The same from text (tests, stdin). `source_name` names the text in errors
// and becomes RuntimeConfig::source; `platform_file` is resolved against
// `base_dir`, or against source_name's directory when base_dir is empty.
LoadResult<RuntimeConfig> parse_runtime_config(std::string_view text, std::string source_name,
                                               std::string base_dir = {});

// The resolved configuration as TOML that load_runtime_config reads back to
// the same values: every key, defaults included, the platform inline (joints
// as explicit points), numbers in their shortest exact form.
std::string describe(const RuntimeConfig& c);

// What the default law's gains are derived from (stewart/control/tuning.hpp)
// for this configuration: the loop rate, the feedback delay, [controller.tuning],
// the velocity source of the backend, the pose box and the reference limits.
control::TuningInputs tuning_inputs(const RuntimeConfig& c);

// `stewartd --check-config FILE`: on success prints describe() to `out` and
// returns 0; otherwise prints every error, one per line, to `err` and returns 2.
int check_config_main(const std::string& path, std::FILE* out, std::FILE* err);

}  // namespace stewart::runtime

// Loads the runtime's part of stewartd's configuration
// (stewart/runtime/config.hpp) from one TOML file and validates it before
// anything is enabled: each table on its own, then the values against each
// other and against the platform's geometry (poses inside the pose box, force
// limit within the actuator's peak, timeouts against the control period). The
// backends' tables are read by the sections the caller passes (one per
// backend it links; stewart/config/backend.hpp), in the same pass, so every
// error of the file is reported at once and a key no one reads is unknown.
// The schema is documented, key by key, in firmware/config/stewartd.toml.
//
// The platform comes either from the file's own [platform] table or from the
// file named by the top-level key `platform_file` (relative to the directory
// of the file that names it); only [platform] is read from that file.
//
// Nothing throws: every error found is returned as `file:line: key: message`,
// all of them in one run. Start-up code only: it allocates.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "stewart/config/backend.hpp"
#include "stewart/config/platform_config.hpp"
#include "stewart/config/section.hpp"
#include "stewart/runtime/config.hpp"

namespace stewart::runtime {

using config::LoadResult;

// The backends' sections a load runs; [backend] type must name one of them.
using BackendSections = std::span<config::BackendSection* const>;

struct LoadOptions {
  // One of control::controller_names() (stewartd --controller): replaces
  // [controller] name; the file's gains for that law, and the gains derived
  // for the installation, apply as they would had the file named it.
  std::string controller_name;
  // false: the default law's gains are not derived (the file's and the
  // built-in ones stay): for a program that runs the drives, not the law;
  // the derivation is what takes time on a slow machine or an emulated guest.
  bool derive_gains = true;
};

// Reads and validates the file at `path`. RuntimeConfig::source is set to path.
LoadResult<RuntimeConfig> load_runtime_config(const std::string& path, BackendSections backends,
                                              const LoadOptions& options = {});

// The same from text (tests, stdin). `source_name` names the text in errors
// and becomes RuntimeConfig::source; `platform_file` is resolved against
// `base_dir`, or against source_name's directory when base_dir is empty.
LoadResult<RuntimeConfig> parse_runtime_config(std::string_view text, std::string source_name, BackendSections backends,
                                               std::string base_dir = {}, const LoadOptions& options = {});

// The resolved configuration as TOML that the loader reads back to the same
// values: every key, defaults included, the platform inline (joints as
// explicit points), each backend's tables, numbers in their shortest exact form.
std::string describe(const RuntimeConfig& c, BackendSections backends);

// What the default law's gains are derived from (stewart/control/tuning.hpp)
// for this configuration: the loop rate, the feedback delay, [controller.tuning],
// the backend's feedback (velocity source, noise), the pose box and the
// reference limits.
control::TuningInputs tuning_inputs(const RuntimeConfig& c);

// The keys of the runtime's tables declared as key lists
// (stewart/config/section.hpp), for the documentation check.
std::vector<config::KeyDoc> documented_keys();

}  // namespace stewart::runtime

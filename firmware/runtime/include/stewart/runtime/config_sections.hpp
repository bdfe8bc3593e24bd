// Extension point of the config loader for the table of an optional
// subsystem ([host]): its own reader and its own part of describe(), in its
// own source file, so the loader's core stays small. Readers run inside the
// loader before unknown keys are reported, after the [backend]/[loop] tables
// have been read into `c` (so a reader may cross-check against c.loop,
// c.platform, c.backend).
#pragma once

#include <vector>

#include "stewart/config/section.hpp"

#include <string>

#include "stewart/config/reader.hpp"
#include "stewart/runtime/config.hpp"

namespace stewart::runtime {

void read_host_config(const config::Document& doc, RuntimeConfig& c);

// TOML text (tables with every resolved value) appended to describe().
std::string describe_host_config(const RuntimeConfig& c);
// [host]'s keys for the documentation check (documented_keys()).
std::vector<config::KeyDoc> documented_host_keys();

}  // namespace stewart::runtime

// Loads the simulated plant's parameters (stewart/sim/plant_config.hpp) from
// the optional [sim] table of a config file; every key is optional and
// defaults to PlantConfig{}. The schema is documented in
// firmware/config/platforms/reference.toml. No exceptions: errors come back as
// `file:line: key: message` lines.
#pragma once

#include <vector>

#include "stewart/config/section.hpp"

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "stewart/config/backend.hpp"
#include "stewart/config/platform_config.hpp"
#include "stewart/config/reader.hpp"
#include "stewart/sim/plant_config.hpp"

namespace stewart::sim {

// Reads [sim] from a parsed document (defaults when the table is absent);
// nullopt after any error, reported into doc.errors().
std::optional<PlantConfig> read_plant_config(const config::Document& doc);

// Whole-file forms: parse, read [sim], report unknown keys in the tables read.
config::LoadResult<PlantConfig> load_plant_config(const std::string& path);
config::LoadResult<PlantConfig> parse_plant_config(std::string_view text, std::string source_name);

// [sim] as TOML that read_plant_config reads back to the same values.
std::string describe_plant_config(const PlantConfig& c);
// [sim]'s keys for the check of their documentation lines
// (platforms/reference.toml's [sim] tables, tests/runtime_config).
std::vector<config::KeyDoc> documented_keys();

// The sim backend's section of stewartd's configuration (type "sim"): reads
// [sim] into `into` (which must outlive it); its feedback is the simulated
// sensor's (latency, velocity source, noise).
std::unique_ptr<config::BackendSection> config_section(PlantConfig& into);

}  // namespace stewart::sim

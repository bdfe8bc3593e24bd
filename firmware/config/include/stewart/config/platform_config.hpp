// Loads a PlatformDescription (stewart/model/platform.hpp) from the [platform]
// table of a TOML file and validates it: every number finite, masses and
// actuator values positive, leg limits ordered, joints distinct and not
// collinear, the neutral and park poses inside the soft leg limits. The schema
// is a key list per table (platform_config.cpp, section.hpp), documented in
// firmware/config/platforms/reference.toml.
//
// Nothing throws: a load returns the description or every error found, each as
// `file:line: key: message`.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stewart/config/reader.hpp"
#include "stewart/config/section.hpp"
#include "stewart/config/toml_writer.hpp"
#include "stewart/model/platform.hpp"

namespace stewart::config {

template <typename T>
struct LoadResult {
  std::optional<T> value;           // set only when errors is empty
  std::vector<std::string> errors;  // `file:line: key: message`, ordered by line
  bool ok() const noexcept { return value.has_value(); }
};

// Reads and validates [platform] from an already parsed document; errors go to
// doc.errors(). Returns nullopt when anything in [platform] is wrong. Does not
// report unknown keys (call doc.report_unknown_keys afterwards, once every
// loader has run on the document).
std::optional<PlatformDescription> read_platform(const Document& doc);

// The platform of a file that holds other tables too (stewartd's): either its
// own [platform] table, or the file named by the top-level key
// `platform_file` (relative to `base_dir`, the naming file's directory), of
// which only [platform] is read. Errors in the named file, in its own name,
// go to `included`; nullopt after any error.
std::optional<PlatformDescription> read_platform_or_file(const Document& doc, const std::string& base_dir,
                                                         ConfigErrors& included);

// Whole-file convenience forms: parse, read [platform], report unknown keys in
// the tables read. Other top-level tables are left to their own loaders.
LoadResult<PlatformDescription> load_platform(const std::string& path);
LoadResult<PlatformDescription> parse_platform(std::string_view text, std::string source_name);

// Validation that needs the whole description (joints, limits, poses), for
// descriptions built in code as well. Each message names the leg or joint.
// Returns one message per problem (empty: valid).
std::vector<std::string> check_platform(const PlatformDescription& d);

// [platform] as TOML that load_platform reads back to the same description
// (joints in the explicit form), every key of the schema's lists.
// `after_table` (optional) may add lines at the end of each table, e.g.
// derived figures as comments.
std::string describe_platform(const PlatformDescription& d,
                              const std::function<void(TomlWriter&, std::string_view table)>& after_table = {});

// Each [platform] key with its unit and accepted range, for the check that
// platforms/reference.toml documents them.
std::vector<KeyDoc> documented_platform_keys();

}  // namespace stewart::config

// libFuzzer target: the configuration readers, on arbitrary text:
//   - stewart::config::Document::parse (toml++ behind the typed layer), then a
//     walk over every table and key through the typed getters, then
//     report_unknown_keys;
//   - config::parse_platform ([platform] alone) and sim::parse_plant_config ([sim]);
//   - runtime::parse_runtime_config, stewartd's whole loader and validator
//     (platform_file resolves against firmware/config, so the seed's
//     `platform_file = "platforms/reference.toml"` reads the shipped platform).
// Beyond "no crash, no sanitizer report": every error is one non-empty line,
// a load that fails has errors and one that succeeds has none, and a
// configuration that loads survives describe() -> parse -> describe()
// unchanged (describe() promises TOML that reads back to the same values).
//
// Input format: the bytes are the TOML text (any bytes; toml++ rejects
// invalid UTF-8 itself). Seeds (tests/fuzz/corpus/config/): the shipped
// stewartd.toml, platforms/reference.toml, the many-errors test file, and
// small files for [sim], inline [platform] and the [can]/[host] tables.
#include <cstddef>
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "stewart/config/platform_config.hpp"
#include "stewart/config/reader.hpp"
#include "stewart/daemon/daemon_config.hpp"
#include "stewart/runtime/config_loader.hpp"
#include "stewart/sim/config_loader.hpp"

using namespace stewart;

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

void check_errors(const std::vector<std::string>& errors) {
  for (const std::string& e : errors) require(!e.empty() && e.find('\n') == std::string::npos);
}

template <typename T>
void check_result(const config::LoadResult<T>& r) {
  require(r.ok() == r.errors.empty());
  check_errors(r.errors);
}

// Reads every key of `t` through each typed getter (a wrong type is a
// reported error, never a crash) and descends into sub-tables.
void walk(const config::Table& t, int depth) {
  if (!t.present() || depth > 8) return;
  (void)t.path();
  (void)t.line();
  for (const std::string& key : t.keys()) {
    require(t.has(key));
    (void)t.line_of(key);
    (void)t.key_path(key);
    const config::Table sub = t.optional_table(key);
    if (sub.present()) {
      walk(sub, depth + 1);
      continue;
    }
    (void)t.optional_double(key, 0.0, config::Range::any());
    (void)t.optional_int(key, 0, -1000000, 1000000);
    (void)t.optional_bool(key, false);
    (void)t.optional_string(key, "");
    (void)t.optional_scalar_or_array(key, 6);
    (void)t.required_matrix(key, 6, 3);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  {
    config::ConfigErrors errors;
    const config::Document doc = config::Document::parse(text, "fuzz.toml", errors);
    require(doc.ok() == errors.empty());
    walk(doc.root(), 0);
    doc.report_unknown_keys(true);
    errors.sort_by_line();
    check_errors(errors.lines());
  }

  check_result(config::parse_platform(text, "fuzz.toml"));
  check_result(sim::parse_plant_config(text, "fuzz.toml"));

  const config::LoadResult<daemon::DaemonConfig> loaded =
      daemon::parse_daemon_config(text, "fuzz.toml", STEWART_FUZZ_CONFIG_DIR);
  check_result(loaded);
  if (loaded.ok()) {
    const std::string described = daemon::describe(*loaded.value);
    const config::LoadResult<daemon::DaemonConfig> again =
        daemon::parse_daemon_config(described, "fuzz.toml", STEWART_FUZZ_CONFIG_DIR);  // same name: describe() prints it
    if (!again.ok()) {
      for (const std::string& e : again.errors) std::fprintf(stderr, "fuzz_config: describe() output does not load back: %s\n", e.c_str());
      std::abort();
    }
    const std::string twice = daemon::describe(*again.value);
    if (twice != described) {
      std::size_t at = 0;
      while (at < twice.size() && at < described.size() && twice[at] == described[at]) ++at;
      const std::size_t line_start = described.rfind('\n', at) == std::string::npos ? 0 : described.rfind('\n', at) + 1;
      std::fprintf(stderr, "fuzz_config: describe() changes on a round trip, first at: %.120s\n  then: %.120s\n",
                   described.c_str() + line_start, twice.c_str() + std::min(line_start, twice.size()));
      std::abort();
    }
  }
  return 0;
}

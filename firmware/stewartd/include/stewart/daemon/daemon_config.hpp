// stewartd's whole configuration: the runtime's tables
// (stewart/runtime/config.hpp) and the tables of every backend this build
// links ([sim]: sim_hal, [can]: drivers/drives), read from one TOML file in
// one pass. This is the composition root's view: the runtime knows a backend
// only through config::BackendSection, the backends know nothing of the
// runtime, and this library joins them by [backend] type.
//
// Start-up code only: it allocates.
#pragma once

#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "stewart/runtime/config.hpp"
#include "stewart/runtime/config_loader.hpp"
#include "stewart/sim/plant_config.hpp"
#if STEWART_WITH_CAN
#include "stewart/drives/can_config.hpp"
#endif

namespace stewart::daemon {

struct DaemonConfig : runtime::RuntimeConfig {
  sim::PlantConfig sim;   // [sim]: the simulated plant (backend "sim")
#if STEWART_WITH_CAN
  drives::CanConfig can;  // [can]: the CAN servo drives (backend "can")
#endif
};

// The backend registry: one section per backend of this build, each reading
// into its own member of the DaemonConfig it was made for (which must outlive
// it), in the order describe() writes their tables.
class Backends {
 public:
  explicit Backends(DaemonConfig& into);
  runtime::BackendSections sections() const noexcept { return pointers_; }

 private:
  std::vector<std::unique_ptr<config::BackendSection>> owned_;
  std::vector<config::BackendSection*> pointers_;
};

config::LoadResult<DaemonConfig> load_daemon_config(const std::string& path, const runtime::LoadOptions& options = {});
config::LoadResult<DaemonConfig> parse_daemon_config(std::string_view text, std::string source_name,
                                                     std::string base_dir = {},
                                                     const runtime::LoadOptions& options = {});

// The resolved configuration as TOML the loader reads back to the same values.
std::string describe(const DaemonConfig& c);

// `stewartd --check-config FILE`: on success prints describe() to `out` and
// returns 0; otherwise prints every error, one per line, to `err` and returns 2.
int check_config_main(const std::string& path, std::FILE* out, std::FILE* err);

}  // namespace stewart::daemon

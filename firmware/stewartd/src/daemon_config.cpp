#include "stewart/daemon/daemon_config.hpp"

#include <utility>

#include "stewart/sim/config_loader.hpp"

namespace stewart::daemon {

Backends::Backends(DaemonConfig& into) {
  owned_.push_back(sim::config_section(into.sim));
#if STEWART_WITH_CAN
  owned_.push_back(drives::config_section(into.can));
#endif
  for (const auto& s : owned_) pointers_.push_back(s.get());
}

namespace {

template <typename Load>
config::LoadResult<DaemonConfig> load(Load&& load_runtime) {
  DaemonConfig c;
  const Backends backends(c);
  config::LoadResult<runtime::RuntimeConfig> r = load_runtime(backends.sections());
  config::LoadResult<DaemonConfig> out;
  out.errors = std::move(r.errors);
  if (r.value) {
    static_cast<runtime::RuntimeConfig&>(c) = std::move(*r.value);
    out.value = std::move(c);
  }
  return out;
}

}  // namespace

config::LoadResult<DaemonConfig> load_daemon_config(const std::string& path, const runtime::LoadOptions& options) {
  return load([&](runtime::BackendSections s) { return runtime::load_runtime_config(path, s, options); });
}

config::LoadResult<DaemonConfig> parse_daemon_config(std::string_view text, std::string source_name, std::string base_dir,
                                                     const runtime::LoadOptions& options) {
  return load([&](runtime::BackendSections s) {
    return runtime::parse_runtime_config(text, std::move(source_name), s, std::move(base_dir), options);
  });
}

std::string describe(const DaemonConfig& c) {
  // The sections only read their member here (describe() is const).
  const Backends backends(const_cast<DaemonConfig&>(c));
  return runtime::describe(c, backends.sections());
}

int check_config_main(const std::string& path, std::FILE* out, std::FILE* err) {
  const auto r = load_daemon_config(path);
  if (!r.ok()) {
    for (const auto& e : r.errors) std::fprintf(err, "%s\n", e.c_str());
    return 2;
  }
  const std::string text = describe(*r.value);
  std::fputs(text.c_str(), out);
  return 0;
}

}  // namespace stewart::daemon

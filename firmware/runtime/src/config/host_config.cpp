// [host]: the host interface's table (see stewart/runtime/host_config.hpp).
#include "stewart/runtime/config_sections.hpp"

namespace stewart::runtime {

void read_host_config(const config::Document& /*doc*/, RuntimeConfig& /*c*/) {}

std::string describe_host_config(const RuntimeConfig& /*c*/) { return {}; }

}  // namespace stewart::runtime

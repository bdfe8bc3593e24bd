// [can]: the CAN backend's table (see stewart/runtime/can_config.hpp).
#include "stewart/runtime/config_sections.hpp"

namespace stewart::runtime {

void read_can_config(const config::Document& /*doc*/, RuntimeConfig& /*c*/) {}

std::string describe_can_config(const RuntimeConfig& /*c*/) { return {}; }

}  // namespace stewart::runtime

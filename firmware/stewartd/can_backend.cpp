// The CAN backend of stewartd (see can_backend.hpp).
#include "can_backend.hpp"

namespace stewartd {

CanBackendResult make_can_backend(const stewart::runtime::RuntimeConfig& cfg, const std::string& /*speed*/) {
  CanBackendResult r;
  r.exit_code = 2;
  r.error = cfg.source + ": backend.type: \"can\" is not available in this build yet (accepted: \"sim\"); nothing was enabled";
  return r;
}

}  // namespace stewartd

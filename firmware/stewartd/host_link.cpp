// The host link of stewartd (see host_link.hpp).
#include "host_link.hpp"

namespace stewartd {

HostLinkResult make_host_link(const stewart::runtime::RuntimeConfig& /*cfg*/) { return {}; }

}  // namespace stewartd

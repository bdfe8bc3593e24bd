// The host link of stewartd (see host_link.hpp): a thin adapter from
// stewart::host::HostInterface (firmware/host) to stewartd's HostLink.
#include "host_link.hpp"

#include <cstdio>

#include "stewart/host/host_interface.hpp"
#include "stewart/runtime/monotonic.hpp"

namespace stewartd {

namespace {

class UdpHostLink final : public HostLink {
 public:
  explicit UdpHostLink(const stewart::runtime::RuntimeConfig& cfg) : host_(cfg, &stewart::monotonic_ns) {}
  const std::string& error() const noexcept { return host_.error(); }
  std::uint16_t port() const noexcept { return host_.bound_port(); }
  std::string listening() const { return host_.listening(); }

  stewart::runtime::ReferenceSource& source() noexcept override { return host_.source(); }
  void on_cycle(const stewart::runtime::Runtime& rt, const stewart::runtime::LogRecord& rec) noexcept override {
    host_.on_cycle(rt, rec);
  }
  void start(stewart::runtime::Runtime& rt) override { host_.start(rt); }
  void stop() override { host_.stop(); }
  std::string summary() const override { return host_.summary(); }

 private:
  stewart::host::HostInterface host_;
};

}  // namespace

HostLinkResult make_host_link(const stewart::runtime::RuntimeConfig& cfg) {
  HostLinkResult r;
  if (!cfg.host.enable) return r;
  auto link = std::make_unique<UdpHostLink>(cfg);
  if (!link->error().empty()) {
    r.error = link->error();
    r.exit_code = 1;
    return r;
  }
  std::fprintf(stderr, "stewartd: host: listening on %s, auth %s, telemetry %s\n", link->listening().c_str(),
               cfg.host.key.empty() ? "off" : "hmac-sha256",
               cfg.host.telemetry_to.empty() ? (cfg.host.telemetry_reply ? "to the sender" : "off")
                                             : cfg.host.telemetry_to.c_str());
  r.link = std::move(link);
  return r;
}

}  // namespace stewartd

#include "stewart/drives/sdo_client.hpp"

#include <cstdio>

#include "stewart/canopen/canopen.hpp"
#include "stewart/common/clock.hpp"

namespace stewart::drives {

std::int64_t wall_ns() noexcept { return monotonic_ns(); }

std::string object_name(std::uint16_t index, std::uint8_t sub) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%04X sub %u", index, sub);
  return buf;
}

namespace {
std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08X", v);
  return buf;
}
}  // namespace

SdoResult SdoClient::read(std::uint16_t index, std::uint8_t sub) {
  return transfer(canopen::sdo_upload(node_, index, sub), true, index, sub, "SDO read " + object_name(index, sub));
}

SdoResult SdoClient::write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) {
  return transfer(canopen::sdo_download(node_, index, sub, value, size), false, index, sub,
                  "SDO write " + object_name(index, sub) + " = " + hex32(value));
}

SdoResult SdoClient::transfer(const can::Frame& request, bool upload, std::uint16_t index, std::uint8_t sub,
                              const std::string& what) {
  SdoResult r;
  const std::int64_t start = wall_ns();
  const std::int64_t deadline = start + timeout_ns_;
  // A full transmit queue: retry until the deadline, waiting a little each time.
  for (;;) {
    const can::SendStatus s = bus_.send(request);
    if (s == can::SendStatus::kSent) break;
    if (s == can::SendStatus::kFailed || wall_ns() >= deadline) {
      r.error = what + ": cannot send on " + bus_.name() +
                (s == can::SendStatus::kFailed ? " (interface down or gone)" : " (transmit queue full)");
      r.timed_out = s != can::SendStatus::kFailed;
      return r;
    }
    timespec ts{0, 200'000};
    ::nanosleep(&ts, nullptr);
  }
  const std::uint32_t reply_id = canopen::sdo_response_id(node_);
  can::Frame f;
  for (;;) {
    while (bus_.receive(f)) {
      if (f.is_error() || f.id != reply_id) {
        if (other_) other_(f);
        continue;
      }
      const canopen::Sdo sdo = canopen::decode_sdo(f, true);
      if (sdo.kind == canopen::SdoKind::kAbort && sdo.index == index && sdo.sub == sub) {
        r.abort_code = sdo.abort_code;
        r.error = what + ": aborted by the drive, " + hex32(sdo.abort_code) + " (" + canopen::sdo_abort_text(sdo.abort_code) + ")";
        return r;
      }
      if (sdo.index != index || sdo.sub != sub) continue;  // a stale answer to an earlier request
      if (upload && sdo.kind == canopen::SdoKind::kUploadReply) {
        r.ok = true;
        r.value = sdo.value;
        return r;
      }
      if (!upload && sdo.kind == canopen::SdoKind::kDownloadReply) {
        r.ok = true;
        return r;
      }
      if (sdo.kind == canopen::SdoKind::kUnsupported) {
        r.error = what + ": the drive answered with a segmented transfer (only expedited transfers are supported)";
        return r;
      }
      r.error = what + ": unexpected answer (" + canopen::to_string(sdo.kind) + ")";
      return r;
    }
    const std::int64_t now = wall_ns();
    if (now >= deadline) break;
    bus_.wait(deadline - now);
  }
  r.timed_out = true;
  char buf[64];
  std::snprintf(buf, sizeof buf, ": no answer within %.0f ms (timeout)", static_cast<double>(timeout_ns_) * 1e-6);
  r.error = what + buf;
  return r;
}

}  // namespace stewart::drives

#include "stewart/drives/sdo_client.hpp"

#include <cstdio>
#include <ctime>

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

std::uint32_t little_endian(std::span<const std::uint8_t> b) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < b.size() && i < 4; ++i) v |= static_cast<std::uint32_t>(b[i]) << (8 * i);
  return v;
}

}  // namespace

SdoResult SdoClient::read(std::uint16_t index, std::uint8_t sub) { return read_bytes(index, sub); }

SdoResult SdoClient::write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) {
  size = size < 1 ? 1 : (size > 4 ? 4 : size);
  std::uint8_t b[4];
  for (int i = 0; i < 4; ++i) b[i] = static_cast<std::uint8_t>(value >> (8 * i));
  return write_bytes(index, sub, std::span<const std::uint8_t>(b, size));
}

namespace {
// An abort with an SDO protocol code: the drive saw the exchange go wrong
// (a toggle, a command it did not expect, its own timeout), not the object.
bool protocol_abort(std::uint32_t code) {
  const std::uint32_t cls = code & 0xFFFF0000u;
  return cls == 0x05030000u || cls == 0x05040000u;
}
}  // namespace

template <class Once>
SdoResult SdoClient::with_retries(std::uint16_t index, std::uint8_t sub, Once once) {
  SdoResult r;
  for (int attempt = 0;; ++attempt) {
    r = once();
    r.attempts = attempt + 1;
    if (r.ok) return r;
    if (r.timed_out && r.master_abort == 0) abort_transfer(index, sub, canopen::abort::kTimeout, r);
    if (r.abort_code != 0 && protocol_abort(r.abort_code)) r.protocol_error = true;
    if ((!r.timed_out && !r.protocol_error) || attempt == retries_) break;
    ++retried_;
    last_retry_ = r.error;
    discard_waiting();
  }
  if (r.master_abort != 0 && r.abort_code == 0) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "0x%08X", r.master_abort);
    r.error += std::string("; the master aborted the transfer, ") + buf + " (" + canopen::sdo_abort_text(r.master_abort) + ")";
  }
  if (r.attempts > 1) r.error += " (" + std::to_string(r.attempts) + " attempts)";
  return r;
}

SdoResult SdoClient::read_bytes(std::uint16_t index, std::uint8_t sub) {
  const std::string what = "SDO read " + object_name(index, sub);
  return with_retries(index, sub, [&] { return upload_once(index, sub, what); });
}

SdoResult SdoClient::write_bytes(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data) {
  std::string what = "SDO write " + object_name(index, sub);
  if (data.size() <= 4) {
    what += " = " + hex32(little_endian(data));
  } else {
    what += " (" + std::to_string(data.size()) + " bytes)";
  }
  return with_retries(index, sub, [&] { return download_once(index, sub, data, what); });
}

void SdoClient::abort_transfer(std::uint16_t index, std::uint8_t sub, std::uint32_t code, SdoResult& r) {
  (void)bus_.send(canopen::sdo_abort(node_, index, sub, code, false));  // best effort: a full queue cannot wait here
  r.master_abort = code;
}

void SdoClient::discard_waiting() {
  const std::uint32_t reply_id = canopen::sdo_response_id(node_);
  can::Frame f;
  while (bus_.receive(f))
    if ((f.is_error() || f.id != reply_id) && other_) other_(f);
}

bool SdoClient::send(const can::Frame& f, std::int64_t deadline, SdoResult& r, const std::string& what) {
  // A full transmit queue: retry until the deadline, waiting a little each time.
  for (;;) {
    const can::SendStatus s = bus_.send(f);
    if (s == can::SendStatus::kSent) return true;
    if (s == can::SendStatus::kFailed || wall_ns() >= deadline) {
      r.error = what + ": cannot send on " + bus_.name() +
                (s == can::SendStatus::kFailed ? " (interface down or gone)" : " (transmit queue full)");
      r.timed_out = s != can::SendStatus::kFailed;
      return false;
    }
    timespec ts{0, 200'000};
    ::nanosleep(&ts, nullptr);
  }
}

bool SdoClient::answer(canopen::Sdo& out, std::int64_t deadline, SdoResult& r, const std::string& what) {
  const std::uint32_t reply_id = canopen::sdo_response_id(node_);
  can::Frame f;
  for (;;) {
    while (bus_.receive(f)) {
      if (f.is_error() || f.id != reply_id) {
        if (other_) other_(f);
        continue;
      }
      out = canopen::decode_sdo(f, true);
      return true;
    }
    const std::int64_t now = wall_ns();
    if (now >= deadline) break;
    bus_.wait(deadline - now);
  }
  r.timed_out = true;
  char buf[64];
  std::snprintf(buf, sizeof buf, ": no answer within %.0f ms (timeout)", static_cast<double>(timeout_ns_) * 1e-6);
  r.error = what + buf;
  return false;
}

namespace {

void aborted(SdoResult& r, const std::string& what, std::uint32_t code) {
  r.abort_code = code;
  r.error = what + ": aborted by the drive, " + hex32(code) + " (" + canopen::sdo_abort_text(code) + ")";
}

}  // namespace

// Sends the initiate request and takes its answer for this object (a stale
// answer to an earlier request is skipped); false with r set on a timeout
// or the drive's abort.
bool SdoClient::initiate(const can::Frame& request, std::uint16_t index, std::uint8_t sub, canopen::Sdo& s, SdoResult& r,
                         const std::string& what) {
  if (!send(request, wall_ns() + timeout_ns_, r, what)) return false;
  for (;;) {
    if (!answer(s, wall_ns() + timeout_ns_, r, what)) return false;
    if (s.index != index || s.sub != sub) continue;
    if (s.kind != canopen::SdoKind::kAbort) return true;
    aborted(r, what, s.abort_code);
    return false;
  }
}

SdoResult SdoClient::upload_once(std::uint16_t index, std::uint8_t sub, const std::string& what) {
  SdoResult r;
  canopen::Sdo s;
  // The exchange went wrong: the master ends it with `code` (0: nothing to
  // end, the drive has finished) and it may be tried again.
  auto broken = [&](std::uint32_t code, const std::string& why) {
    if (code != 0) abort_transfer(index, sub, code, r);
    r.protocol_error = true;
    r.error = what + ": " + why;
    return r;
  };
  if (!initiate(canopen::sdo_upload(node_, index, sub), index, sub, s, r, what)) return r;
  if (s.kind == canopen::SdoKind::kUploadReply) {
    const std::uint8_t n = s.size == 0 ? 4 : s.size;
    for (std::uint8_t i = 0; i < n; ++i) r.data.push_back(static_cast<std::uint8_t>(s.value >> (8 * i)));
    r.value = s.value;
    r.ok = true;
    return r;
  }
  if (s.kind != canopen::SdoKind::kUploadReplySegmented)
    return broken(canopen::abort::kBadCommand, "unexpected answer (" + std::string(canopen::to_string(s.kind)) + ")");
  if (s.size_known && s.value > kMaxUpload) {  // the drive's object, not the exchange: final
    abort_transfer(index, sub, canopen::abort::kLengthTooHigh, r);
    r.error = what + ": the drive offers " + std::to_string(s.value) + " bytes, more than the " +
              std::to_string(kMaxUpload) + " read at most";
    return r;
  }
  const bool size_known = s.size_known;
  const std::uint32_t length = s.value;
  bool toggle = false;
  for (;;) {
    if (!send(canopen::sdo_upload_segment_request(node_, toggle), wall_ns() + timeout_ns_, r, what)) return r;
    if (!answer(s, wall_ns() + timeout_ns_, r, what)) return r;
    if (s.kind == canopen::SdoKind::kAbort) {
      aborted(r, what, s.abort_code);
      return r;
    }
    if (s.kind != canopen::SdoKind::kUploadSegment)
      return broken(canopen::abort::kBadCommand, "unexpected answer to segment " + std::to_string(r.data.size() / 7) + " (" +
                                                     canopen::to_string(s.kind) + ")");
    if (s.toggle != toggle)
      return broken(canopen::abort::kToggle, "segment toggle bit not alternated (expected " + std::to_string(toggle ? 1 : 0) + ")");
    r.data.insert(r.data.end(), s.segment.begin(), s.segment.begin() + s.segment_len);
    if (size_known && r.data.size() > length)
      return broken(canopen::abort::kLengthTooHigh, "the drive sent more bytes than it announced (" + std::to_string(length) + ")");
    if (r.data.size() > kMaxUpload) {  // no size announced: the drive's object is too long, final
      abort_transfer(index, sub, canopen::abort::kLengthTooHigh, r);
      r.error = what + ": the drive sent more bytes than the " + std::to_string(kMaxUpload) + " read at most";
      return r;
    }
    if (s.last) break;
    toggle = !toggle;
  }
  if (size_known && r.data.size() != length)
    return broken(0, "the drive announced " + std::to_string(length) + " bytes and sent " + std::to_string(r.data.size()));
  r.value = little_endian(r.data);
  r.ok = true;
  return r;
}

SdoResult SdoClient::download_once(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data,
                                   const std::string& what) {
  SdoResult r;
  auto broken = [&](std::uint32_t code, const std::string& why) {
    abort_transfer(index, sub, code, r);
    r.protocol_error = true;
    r.error = what + ": " + why;
    return r;
  };
  const bool expedited = !data.empty() && data.size() <= 4;
  const can::Frame request = expedited ? canopen::sdo_download(node_, index, sub, little_endian(data), static_cast<std::uint8_t>(data.size()))
                                        : canopen::sdo_download_segmented(node_, index, sub, static_cast<std::uint32_t>(data.size()));
  canopen::Sdo s;
  if (!initiate(request, index, sub, s, r, what)) return r;
  if (s.kind != canopen::SdoKind::kDownloadReply)
    return broken(canopen::abort::kBadCommand, "unexpected answer (" + std::string(canopen::to_string(s.kind)) + ")");
  if (expedited) {
    r.ok = true;
    return r;
  }
  bool toggle = false;
  for (std::size_t at = 0; at < data.size(); at += 7) {
    const std::size_t n = data.size() - at < 7 ? data.size() - at : 7;
    const bool last = at + n == data.size();
    if (!send(canopen::sdo_download_segment(node_, toggle, data.subspan(at, n), last), wall_ns() + timeout_ns_, r, what))
      return r;
    if (!answer(s, wall_ns() + timeout_ns_, r, what)) return r;
    if (s.kind == canopen::SdoKind::kAbort) {
      aborted(r, what, s.abort_code);
      return r;
    }
    if (s.kind != canopen::SdoKind::kDownloadSegmentReply)
      return broken(canopen::abort::kBadCommand,
                    "unexpected answer to segment " + std::to_string(at / 7) + " (" + canopen::to_string(s.kind) + ")");
    if (s.toggle != toggle)
      return broken(canopen::abort::kToggle, "segment toggle bit not alternated (expected " + std::to_string(toggle ? 1 : 0) + ")");
    toggle = !toggle;
  }
  r.ok = true;
  return r;
}

}  // namespace stewart::drives

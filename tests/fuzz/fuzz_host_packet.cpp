// libFuzzer target: the host interface's wire format (firmware/host
// packet.hpp), the first stage of stewartd's UDP receive path:
// decode_host_packet (setpoint/command packets from the host) and
// decode_telemetry (status packets, as stewartctl reads them), and the Moog
// 6DOF2000E datagrams (moog.hpp: decode_command, decode_status), on any bytes.
// Beyond "no crash, no sanitizer report": an accepted packet has exactly the
// length its flags call for, and re-encoding what was decoded (tag zeroed)
// decodes to the same fields, doubles compared bit for bit.
//
// Input format: the bytes are one UDP payload. Seeds
// (tests/fuzz/corpus/host_packet/): a command-only packet (64 bytes), a
// pose setpoint (112), a pose + velocity setpoint (160), all version 1,
// magic "STWH", zero tag (structure only: the tag is the filter's job); a
// Moog NEW_POSITION command (32 bytes) and a Moog status datagram (40); a
// status packet (telemetry version 2, 544 bytes). An accepted Moog command
// re-encodes to the same bytes, an accepted status packet to the same bytes
// before its tag.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "stewart/host/moog.hpp"
#include "stewart/host/packet.hpp"

using namespace stewart::host;

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> in(data, size);
  HostPacket p;
  const Reject r = decode_host_packet(in, p);
  require(to_string(r) != nullptr);
  if (r == Reject::kNone) {
    require(host_packet_length(p.flags) == size && size >= kMinHostPacket && size <= kMaxHostPacket);
    require(to_string(p.command) != nullptr);
    std::array<std::uint8_t, kMaxHostPacket> buf{};
    const std::size_t n = encode_host_packet(p, nullptr, buf);
    require(n == size);
    HostPacket q;
    require(decode_host_packet(std::span<const std::uint8_t>(buf.data(), n), q) == Reject::kNone);
    require(q.version == p.version && q.flags == p.flags && q.command == p.command && q.sender == p.sender &&
            q.sequence == p.sequence && q.host_time_ns == p.host_time_ns);
    require(std::memcmp(q.pose.data(), p.pose.data(), sizeof p.pose) == 0);
    require(std::memcmp(q.velocity.data(), p.velocity.data(), sizeof p.velocity) == 0);
  }
  Telemetry t;
  std::array<std::uint8_t, kTagBytes> tag{};
  if (decode_telemetry(in, t, tag)) {
    // Strict decode (reserved bytes zero): re-encoded, the same bytes before the tag.
    require(size == kTelemetryBytes);
    std::array<std::uint8_t, kTelemetryBytes> again{};
    require(encode_telemetry(t, nullptr, again) == size);
    require(std::memcmp(again.data(), data, size - kTagBytes) == 0);
  }
  moog::CommandFrame c;
  const moog::Reject mr = moog::decode_command(in, c);
  require(moog::to_string(mr) != nullptr);
  if (mr == moog::Reject::kNone) {
    require(size == moog::kCommandBytes && moog::known(c.mcw));
    std::array<std::uint8_t, moog::kCommandBytes> again{};
    moog::encode_command(c, again);
    require(std::memcmp(again.data(), data, size) == 0);
  }
  moog::StatusFrame st;
  require(moog::decode_status(in, st) == (size == moog::kStatusBytes));
  return 0;
}

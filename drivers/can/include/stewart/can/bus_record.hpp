// The wire format of the user-space bus (udp:PATH): one frame = one fixed
// 16-byte datagram. Public so tests and tools can build and check datagrams;
// the protocol code never needs it.
//
//   [0]     magic 0x5C
//   [1]     version (high nibble, 1) | kind (low nibble: 0 frame, 1 hello)
//   [2]     len, 0..8
//   [3]     flags (Frame::kRtr | kExtended | kError)
//   [4..7]  id, little-endian (error frames: the CAN_ERR_* class bits)
//   [8..15] data; bytes past len are zero
//
// A hello (sent once to every peer found when a transport opens) carries no
// frame: it only tells the receiver the sender's address. decode() accepts
// only canonical records (every field in range, unused bytes zero), so a
// datagram that is not ours is counted as malformed, never delivered.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "stewart/can/frame.hpp"

namespace stewart::can::bus {

inline constexpr std::size_t kRecordSize = 16;
// Frames a sender keeps for peers whose receive queue is full: one further
// behind loses its oldest (user_space_bus.cpp; tests/can_loop/cia402_peer.py
// keeps as many per peer).
inline constexpr std::size_t kSenderBacklog = 256;
inline constexpr std::uint8_t kMagic = 0x5C;
inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::uint8_t kKindFrame = 0;
inline constexpr std::uint8_t kKindHello = 1;

using Record = std::array<std::uint8_t, kRecordSize>;

enum class Decoded : std::uint8_t { kFrame, kHello, kMalformed };

inline constexpr std::uint32_t kSffMask = 0x7FF;
inline constexpr std::uint32_t kEffMask = 0x1FFFFFFF;  // also CAN_ERR_MASK

// True when f can be carried (len ≤ 8, known flags, id within its range).
inline bool valid(const Frame& f) noexcept {
  if (f.len > 8 || (f.flags & ~(Frame::kRtr | Frame::kExtended | Frame::kError)) != 0) return false;
  const bool wide = (f.flags & (Frame::kExtended | Frame::kError)) != 0;
  return f.id <= (wide ? kEffMask : kSffMask);
}

inline Record encode(const Frame& f) noexcept {
  Record r{};
  r[0] = kMagic;
  r[1] = static_cast<std::uint8_t>((kVersion << 4) | kKindFrame);
  r[2] = f.len > 8 ? std::uint8_t{8} : f.len;
  r[3] = f.flags;
  for (int i = 0; i < 4; ++i) r[static_cast<std::size_t>(4 + i)] = static_cast<std::uint8_t>(f.id >> (8 * i));
  for (std::size_t i = 0; i < r[2]; ++i) r[8 + i] = f.data[i];
  return r;
}

inline Record encode_hello() noexcept {
  Record r{};
  r[0] = kMagic;
  r[1] = static_cast<std::uint8_t>((kVersion << 4) | kKindHello);
  return r;
}

// n: the datagram's real length (a longer datagram is malformed, not cut).
inline Decoded decode(const std::uint8_t* p, std::size_t n, Frame& out) noexcept {
  if (n != kRecordSize || p[0] != kMagic || (p[1] >> 4) != kVersion) return Decoded::kMalformed;
  const std::uint8_t kind = p[1] & 0x0F;
  if (kind == kKindHello) {
    for (std::size_t i = 2; i < kRecordSize; ++i)
      if (p[i] != 0) return Decoded::kMalformed;
    return Decoded::kHello;
  }
  if (kind != kKindFrame) return Decoded::kMalformed;
  Frame f;
  f.len = p[2];
  f.flags = p[3];
  f.id = static_cast<std::uint32_t>(p[4]) | (static_cast<std::uint32_t>(p[5]) << 8) |
         (static_cast<std::uint32_t>(p[6]) << 16) | (static_cast<std::uint32_t>(p[7]) << 24);
  if (!valid(f)) return Decoded::kMalformed;
  for (std::size_t i = 0; i < 8; ++i) {
    if (i < f.len)
      f.data[i] = p[8 + i];
    else if (p[8 + i] != 0)
      return Decoded::kMalformed;
  }
  out = f;
  return Decoded::kFrame;
}

}  // namespace stewart::can::bus

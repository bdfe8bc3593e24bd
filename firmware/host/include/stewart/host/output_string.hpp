// The "output string" of hobby and prosumer motion hosts (SimTools, FlyPT
// Mover, SimHub): one frame per tick, whose layout the user writes in the
// host and here alike, e.g. "<255><255><Axis1a><Axis2a><Axis3a><Axis4a>
// <Axis5a><Axis6a><10><13>": <N> is the byte N (0..255), <AxisKa> axis K
// (1..6), anything else literal characters. Each axis is an unsigned integer
// over `bits` (8, 16, 24): in binary, that many bits big-endian (the hosts'
// "binary" output); in decimal, its digits (the hosts' "decimal" output, e.g.
// "L<Axis1a>,<Axis2a>\n"). Each axis drives one pose DOF about neutral
// (surge, sway, heave, roll, pitch, yaw) or one leg's length, linearly from
// `min` at 0 to `max` at 2^bits - 1.
//
// OutputStringParser takes bytes as they come (a UDP datagram, or a serial
// port's stream), finds frames by their literals and yields each frame's
// six values; a byte that does not fit drops what was collected and counts
// it. Binary frames are positional: after a cut one, the stream is whole
// again within two frames (on UDP, reset() at each datagram makes every
// datagram one frame). Pure, allocation-free, noexcept.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "stewart/runtime/output_format.hpp"

namespace stewart::host {

using runtime::OutputFormat;
using runtime::parse_output_format;

// One frame of `f` carrying `raw` (each clamped to 2^bits - 1) into `out`,
// as a host sends it: the bytes written, 0 when `out` is too small.
std::size_t encode_output_string(const OutputFormat& f, const std::array<std::uint32_t, 6>& raw,
                                 std::span<std::uint8_t> out) noexcept;

class OutputStringParser {
 public:
  explicit OutputStringParser(const OutputFormat& f) noexcept : f_(f) {}
  // One byte; true when it completed a frame, whose raw axis values (0 ..
  // 2^bits - 1; axes the format lacks are 0) are then in `raw`.
  bool feed(std::uint8_t b, std::array<std::uint32_t, 6>& raw) noexcept;
  std::uint64_t frames() const noexcept { return frames_; }
  std::uint64_t dropped() const noexcept { return dropped_; }  // partial frames given up on
  void reset() noexcept { restart(); }

 private:
  void restart() noexcept;
  bool drop() noexcept;
  OutputFormat f_;
  std::size_t at_ = 0;      // the token being matched
  int got_ = 0;             // bytes (binary) or digits (decimal) of the current axis
  std::uint32_t value_ = 0;
  std::array<std::uint32_t, 6> raw_{};
  std::uint64_t frames_ = 0, dropped_ = 0;
};

}  // namespace stewart::host

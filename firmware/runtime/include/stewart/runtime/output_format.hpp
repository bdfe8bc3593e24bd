// The layout of a hobby host's "output string" ([host.string] format): one
// frame per tick, written in the host and here alike, e.g. "<255><255>
// <Axis1a><Axis2a><Axis3a><Axis4a><Axis5a><Axis6a><10><13>": <N> is the byte
// N (0..255), <AxisKa> axis K (1..6), anything else literal characters. Each
// axis is an unsigned integer over `bits` (8, 16, 24): in binary, that many
// bits big-endian (the hosts' "binary" output); in decimal, its digits (the
// hosts' "decimal" output, e.g. "L<Axis1a>,<Axis2a>\n"). The grammar lives
// with the configuration that holds it; the receive path's streaming parser
// is stewart/host/output_string.hpp.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace stewart::runtime {

struct OutputFormat {
  enum class Encoding : std::uint8_t { kBinary, kDecimal };
  Encoding encoding = Encoding::kBinary;
  int bits = 16;  // 8, 16 or 24
  struct Token {
    bool axis = false;
    std::uint8_t byte = 0;   // a literal
    std::uint8_t index = 0;  // an axis 0..5
  };
  static constexpr std::size_t kMaxTokens = 64;
  std::array<Token, kMaxTokens> token{};
  std::size_t tokens = 0;
  std::uint8_t axes = 0;  // bit k: axis k appears
};

// Parses "<255><255><Axis1a>...<10><13>" into `out`; false with `why` (the
// offending part and what is accepted). Start-up code.
bool parse_output_format(std::string_view text, OutputFormat::Encoding encoding, int bits, OutputFormat& out, std::string& why);

}  // namespace stewart::runtime

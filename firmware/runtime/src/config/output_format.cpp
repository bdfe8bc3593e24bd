// The output-string grammar (see stewart/runtime/output_format.hpp).
#include "stewart/runtime/output_format.hpp"

namespace stewart::runtime {

bool parse_output_format(std::string_view text, OutputFormat::Encoding encoding, int bits, OutputFormat& out, std::string& why) {
  OutputFormat f;
  f.encoding = encoding;
  f.bits = bits;
  const bool binary = encoding == OutputFormat::Encoding::kBinary;
  if (binary ? (bits != 8 && bits != 16 && bits != 24) : (bits < 1 || bits > 24)) {
    why = "bits = " + std::to_string(bits) + (binary ? ": accepted 8, 16 or 24 (whole bytes) for binary" : ": accepted 1 .. 24 for decimal");
    return false;
  }
  auto push = [&](OutputFormat::Token t) {
    if (f.tokens == OutputFormat::kMaxTokens) {
      why = "more than " + std::to_string(OutputFormat::kMaxTokens) + " bytes and axes in the frame";
      return false;
    }
    f.token[f.tokens++] = t;
    return true;
  };
  for (std::size_t i = 0; i < text.size();) {
    if (text[i] != '<') {
      if (!push({false, static_cast<std::uint8_t>(text[i]), 0})) return false;
      ++i;
      continue;
    }
    const auto close = text.find('>', i);
    if (close == std::string_view::npos) {
      why = "\"" + std::string(text.substr(i)) + "\": a '<' without its '>'";
      return false;
    }
    const std::string_view in = text.substr(i + 1, close - i - 1);
    const std::string whole(text.substr(i, close - i + 1));
    if (!in.empty() && in.find_first_not_of("0123456789") == std::string_view::npos && in.size() <= 3) {
      const int v = std::stoi(std::string(in));
      if (v > 255) {
        why = "\"" + whole + "\": a byte is <0> .. <255>";
        return false;
      }
      if (!push({false, static_cast<std::uint8_t>(v), 0})) return false;
    } else if (in.size() >= 5 && in.substr(0, 4) == "Axis" && in[4] >= '1' && in[4] <= '6' &&
               (in.size() == 5 || (in.size() == 6 && in[5] == 'a'))) {
      const auto k = static_cast<std::uint8_t>(in[4] - '1');
      if ((f.axes & (1u << k)) != 0) {
        why = "\"" + whole + "\" appears twice";
        return false;
      }
      f.axes = static_cast<std::uint8_t>(f.axes | (1u << k));
      if (!push({true, 0, k})) return false;
    } else {
      why = "\"" + whole + "\": accepted <0> .. <255> (a byte) and <Axis1a> .. <Axis6a>";
      return false;
    }
    i = close + 1;
  }
  if (f.axes == 0) {
    why = "the frame has no <AxisKa>";
    return false;
  }
  bool literal = false;
  for (std::size_t k = 0; k < f.tokens; ++k) {
    literal = literal || !f.token[k].axis;
    // A decimal axis ends at the first byte that is not a digit: a literal
    // that is not a digit must follow it.
    if (encoding == OutputFormat::Encoding::kDecimal && f.token[k].axis) {
      const bool next_ok = k + 1 < f.tokens && !f.token[k + 1].axis && (f.token[k + 1].byte < '0' || f.token[k + 1].byte > '9');
      if (!next_ok) {
        why = "decimal <Axis" + std::to_string(f.token[k].index + 1) + "a> must be followed by a separator that is not a digit";
        return false;
      }
    }
  }
  if (!literal) {
    why = "the frame has no literal byte (a header or a terminator): frames could not be found in a stream";
    return false;
  }
  out = f;
  return true;
}

}  // namespace stewart::runtime

#include "stewart/host/output_string.hpp"

namespace stewart::host {

std::size_t encode_output_string(const OutputFormat& f, const std::array<std::uint32_t, 6>& raw,
                                 std::span<std::uint8_t> out) noexcept {
  const std::uint32_t max = (1u << f.bits) - 1u;
  std::size_t n = 0;
  auto put = [&](std::uint8_t b) {
    if (n < out.size()) out[n] = b;
    ++n;
  };
  for (std::size_t k = 0; k < f.tokens; ++k) {
    const OutputFormat::Token& t = f.token[k];
    if (!t.axis) {
      put(t.byte);
      continue;
    }
    const std::uint32_t v = raw[t.index] > max ? max : raw[t.index];
    if (f.encoding == OutputFormat::Encoding::kBinary) {
      for (int shift = f.bits - 8; shift >= 0; shift -= 8) put(static_cast<std::uint8_t>((v >> shift) & 0xffu));
    } else {
      char digits[10];
      int d = 0;
      std::uint32_t x = v;
      do {
        digits[d++] = static_cast<char>('0' + x % 10u);
        x /= 10u;
      } while (x != 0);
      while (d > 0) put(static_cast<std::uint8_t>(digits[--d]));
    }
  }
  return n <= out.size() ? n : 0;
}

void OutputStringParser::restart() noexcept {
  at_ = 0;
  got_ = 0;
  value_ = 0;
  raw_ = {};
}

bool OutputStringParser::drop() noexcept {
  const bool partial = at_ > 0 || got_ > 0;
  if (partial) ++dropped_;
  restart();
  return partial;
}

bool OutputStringParser::feed(std::uint8_t b, std::array<std::uint32_t, 6>& raw) noexcept {
  const std::uint32_t max = (1u << f_.bits) - 1u;
  // At most twice: a byte that breaks a frame is tried again as the start of the next.
  for (int attempt = 0; attempt < 2; ++attempt) {
    const OutputFormat::Token& t = f_.token[at_];
    bool advanced = false;
    if (!t.axis) {
      if (b != t.byte) {
        if (!drop() && attempt == 0) return false;  // nothing collected: an idle byte between frames
        continue;
      }
      ++at_;
      advanced = true;
    } else if (f_.encoding == OutputFormat::Encoding::kBinary) {
      value_ = (value_ << 8) | b;
      if (++got_ == f_.bits / 8) {
        raw_[t.index] = value_;
        value_ = 0;
        got_ = 0;
        ++at_;
      }
      advanced = true;
    } else if (b >= '0' && b <= '9') {
      value_ = value_ * 10u + static_cast<std::uint32_t>(b - '0');
      ++got_;
      if (value_ > max || got_ > 8) {
        drop();
        return false;
      }
      return false;
    } else {
      if (got_ == 0) {  // no digit where the axis is
        drop();
        continue;
      }
      raw_[t.index] = value_;
      value_ = 0;
      got_ = 0;
      ++at_;
      continue;  // this byte is the separator: match it against the next token
    }
    if (advanced && at_ == f_.tokens) {
      raw = raw_;
      ++frames_;
      restart();
      return true;
    }
    return false;
  }
  return false;
}

}  // namespace stewart::host

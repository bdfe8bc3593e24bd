// Replay protection: a sliding window over 64-bit sequence numbers, a bitmap
// of the last `size` numbers behind the newest one (IPsec's anti-replay
// window, RFC 4303 §3.4.3; the bitmap indexed by sequence modulo its size as
// in RFC 6479, so sliding costs nothing per packet). A number is accepted
// once: newer than the newest, or inside the window and not seen yet.
// check() does not change the window; update() records a number after its
// packet was authenticated, so forged packets cannot move the window.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

namespace stewart::host {

class ReplayWindow {
 public:
  static constexpr std::uint32_t kMaxSize = 1024;

  ReplayWindow() noexcept : ReplayWindow(64) {}
  explicit ReplayWindow(std::uint32_t size) noexcept : size_(std::clamp<std::uint32_t>(size, 1, kMaxSize)) {}

  bool check(std::uint64_t seq) const noexcept {
    if (!any_ || seq > top_) return true;
    if (top_ - seq >= size_) return false;  // too old to tell: refused
    return !bit(seq);
  }

  void update(std::uint64_t seq) noexcept {
    if (!any_) {
      any_ = true;
      top_ = seq;
      bits_.fill(0);
    } else if (seq > top_) {
      const std::uint64_t advance = seq - top_;
      if (advance >= kMaxSize) {
        bits_.fill(0);
      } else {
        for (std::uint64_t s = top_ + 1; s <= seq; ++s) clear(s);
      }
      top_ = seq;
    }
    set(seq);
  }

  std::uint64_t newest() const noexcept { return top_; }
  std::uint32_t size() const noexcept { return size_; }

 private:
  static std::size_t word(std::uint64_t s) noexcept { return static_cast<std::size_t>((s % kMaxSize) / 64); }
  static std::uint64_t mask(std::uint64_t s) noexcept { return std::uint64_t{1} << (s % 64); }
  bool bit(std::uint64_t s) const noexcept { return (bits_[word(s)] & mask(s)) != 0; }
  void set(std::uint64_t s) noexcept { bits_[word(s)] |= mask(s); }
  void clear(std::uint64_t s) noexcept { bits_[word(s)] &= ~mask(s); }

  std::uint32_t size_;
  bool any_ = false;
  std::uint64_t top_ = 0;
  std::array<std::uint64_t, kMaxSize / 64> bits_{};
};

}  // namespace stewart::host

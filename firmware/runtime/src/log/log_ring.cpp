// Consumer side and construction of the log ring (see log_ring.hpp for the
// protocol); the producer's try_push is inline in the header.
#include "stewart/runtime/log_ring.hpp"

#include <algorithm>
#include <bit>

namespace stewart::runtime {

LogRing::LogRing(std::size_t capacity)
    : mask_(std::bit_ceil(std::max<std::size_t>(capacity, 2)) - 1),
      // Value-initialised: every page is touched now, not in the first
      // cycles that write to it.
      slots_(std::make_unique<LogRecord[]>(mask_ + 1)) {}

bool LogRing::pop(LogRecord& out) noexcept { return pop_batch(std::span<LogRecord>(&out, 1)) == 1; }

std::size_t LogRing::pop_batch(std::span<LogRecord> out) noexcept {
  const std::uint64_t t = tail_.load(std::memory_order_relaxed);
  if (cached_head_ - t < out.size()) {
    // Acquire pairs with try_push's release: the slots below head are complete.
    cached_head_ = head_.load(std::memory_order_acquire);
  }
  const std::uint64_t n = std::min<std::uint64_t>(cached_head_ - t, out.size());
  for (std::uint64_t i = 0; i < n; ++i) out[i] = slots_[(t + i) & mask_];
  // Release: the copies are done before the producer may overwrite the slots.
  if (n > 0) tail_.store(t + n, std::memory_order_release);
  return static_cast<std::size_t>(n);
}

std::size_t LogRing::size() const noexcept {
  const std::uint64_t t = tail_.load(std::memory_order_acquire);
  const std::uint64_t h = head_.load(std::memory_order_acquire);
  return h > t ? static_cast<std::size_t>(h - t) : 0;
}

}  // namespace stewart::runtime

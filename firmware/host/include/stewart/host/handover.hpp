// Lock-free hand-over between the host link's non-real-time threads and the
// control loop:
//  - SpscRing: the receiver thread pushes accepted packets, the loop pops
//    them; neither blocks (a full ring refuses the push, which is counted).
//  - Seqlock: the loop publishes a snapshot every cycle, the telemetry thread
//    reads a consistent copy (retrying while a write is in progress). The
//    payload is stored as atomic words (release/acquire), so there is no
//    data race and no stand-alone fence.
// Both are fixed-size and allocation-free after construction.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace stewart::host {

template <typename T, std::size_t N>
class SpscRing {
  static_assert((N & (N - 1)) == 0, "capacity must be a power of two");
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  // Producer thread.
  bool push(const T& v) noexcept {
    const std::size_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) >= N) return false;
    slots_[h & (N - 1)] = v;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }
  // Consumer thread.
  bool pop(T& out) noexcept {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return false;
    out = slots_[t & (N - 1)];
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }
  bool peek(T& out) const noexcept {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return false;
    out = slots_[t & (N - 1)];
    return true;
  }

 private:
  std::array<T, N> slots_{};
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
};

template <typename T>
class Seqlock {
  static_assert(std::is_trivially_copyable_v<T>);
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;

 public:
  // One writer (the loop): never blocks.
  void store(const T& v) noexcept {
    std::uint64_t buf[kWords] = {};
    std::memcpy(buf, &v, sizeof(T));
    const std::uint64_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);
    // Release on each word orders the odd sequence number before it (no
    // stand-alone fence, which ThreadSanitizer cannot follow).
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(buf[i], std::memory_order_release);
    seq_.store(s + 2, std::memory_order_release);
  }
  // Readers: false when nothing was stored yet, or no consistent copy was
  // had in `tries` attempts.
  bool load(T& out, int tries = 1000) const noexcept {
    for (int k = 0; k < tries; ++k) {
      const std::uint64_t s0 = seq_.load(std::memory_order_acquire);
      if (s0 == 0) return false;
      if ((s0 & 1) != 0) continue;
      std::uint64_t buf[kWords];
      // Acquire on each word keeps the second sequence read after them.
      for (std::size_t i = 0; i < kWords; ++i) buf[i] = words_[i].load(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == s0) {
        std::memcpy(&out, buf, sizeof(T));
        return true;
      }
    }
    return false;
  }

 private:
  std::atomic<std::uint64_t> seq_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

}  // namespace stewart::host

// The lock-free single-producer/single-consumer ring between the control loop
// (producer: one try_push per logged cycle) and the log writer thread
// (consumer). Storage is allocated once, in the constructor (configure time);
// try_push never blocks, never allocates and never waits for the consumer:
// when the ring is full the record is dropped and counted.
//
// Sequence numbers: the producer stamps LogRecord::sequence itself, and every
// try_push call takes the next number whether the record is stored or dropped.
// So the stored records carry 0, 1, 2, ... with a gap wherever records were
// dropped, and pushed() + dropped() == the next sequence number. A reader of
// the CSV sees each drop as a missing sequence number, and the footer
// "# records=N dropped=M" says how many.
//
// Threads: exactly one thread calls try_push, exactly one (other or same)
// thread calls pop/pop_batch; capacity(), pushed(), dropped() and size() may be
// called from any thread.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "stewart/runtime/log_record.hpp"

namespace stewart::runtime {

class LogRing {
 public:
  // capacity: records; rounded up to a power of two, at least 2 (the
  // configuration loader already insists on a power of two).
  explicit LogRing(std::size_t capacity);
  LogRing(const LogRing&) = delete;
  LogRing& operator=(const LogRing&) = delete;

  // Producer. Copies rec into the ring with the next sequence number (the
  // caller's rec.sequence is ignored). Returns false, and counts the record in
  // dropped(), when the ring is full.
  bool try_push(const LogRecord& rec) noexcept {
    const std::uint64_t h = head_.load(std::memory_order_relaxed);
    const std::uint64_t seq = next_sequence_++;
    if (h - cached_tail_ > mask_) {
      // Only re-read the consumer's index when the cached one says "full":
      // keeps the consumer's cache line out of the loop's fast path.
      cached_tail_ = tail_.load(std::memory_order_acquire);
      if (h - cached_tail_ > mask_) {
        // Single writer: a plain load+store is enough and cheaper than an RMW.
        dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
        return false;
      }
    }
    LogRecord& slot = slots_[h & mask_];
    slot = rec;
    slot.sequence = seq;
    // Release: the slot's contents are visible before the consumer sees h + 1.
    head_.store(h + 1, std::memory_order_release);
    return true;
  }

  // Consumer. Takes the oldest record; false when the ring is empty.
  bool pop(LogRecord& out) noexcept;
  // Consumer. Takes up to out.size() records, oldest first; returns how many.
  std::size_t pop_batch(std::span<LogRecord> out) noexcept;

  std::size_t capacity() const noexcept { return mask_ + 1; }
  // Records stored so far (they are in the ring or were popped).
  std::uint64_t pushed() const noexcept { return head_.load(std::memory_order_acquire); }
  // Records refused because the ring was full.
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  // Records waiting (a snapshot; exact only when both sides are quiet).
  std::size_t size() const noexcept;

 private:
  // 128: two 64-byte lines, because x86's adjacent-line prefetcher (and some
  // aarch64 cores' 128-byte lines) would otherwise still couple the indices.
  static constexpr std::size_t kLine = 128;

  // Producer-written line.
  alignas(kLine) std::atomic<std::uint64_t> head_{0};
  std::uint64_t cached_tail_ = 0;     // producer's copy of tail_
  std::uint64_t next_sequence_ = 0;   // producer-only
  std::atomic<std::uint64_t> dropped_{0};

  // Consumer-written line.
  alignas(kLine) std::atomic<std::uint64_t> tail_{0};
  std::uint64_t cached_head_ = 0;     // consumer's copy of head_

  // Read-only after construction, shared by both.
  alignas(kLine) std::uint64_t mask_;
  std::unique_ptr<LogRecord[]> slots_;
};

}  // namespace stewart::runtime

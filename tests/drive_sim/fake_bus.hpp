// Test doubles for the drive simulator: a FrameSink that records, and an
// in-memory can::Transport (fixed rings, no allocation after construction,
// so the allocation test can use it) standing in for the user-space bus.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "stewart/can/transport.hpp"
#include "stewart/canopen/canopen.hpp"
#include "stewart/drive_sim/drive.hpp"

namespace stewart::drive_sim::test {

struct RecordingSink final : FrameSink {
  std::vector<can::Frame> frames;
  void send(const can::Frame& f) noexcept override { frames.push_back(f); }
  std::vector<can::Frame> take() {
    std::vector<can::Frame> out;
    out.swap(frames);
    return out;
  }
};

// Frames the test puts in come out of receive(); frames sent are kept in
// a ring the test reads with take(). busy_next makes the next sends kBusy.
class FakeBus final : public can::Transport {
 public:
  static constexpr int kCap = 4096;
  explicit FakeBus(std::string name = "udp:/fake") : name_(std::move(name)) {}
  const std::string& name() const noexcept override { return name_; }
  can::SendStatus send(const can::Frame& f) noexcept override {
    if (busy_next > 0) {
      --busy_next;
      ++counters_.busy;
      return can::SendStatus::kBusy;
    }
    tx_[static_cast<std::size_t>((tx_head_ + tx_count_) % kCap)] = f;
    if (tx_count_ < kCap) ++tx_count_;
    else tx_head_ = (tx_head_ + 1) % kCap;
    ++counters_.sent;
    return can::SendStatus::kSent;
  }
  bool receive(can::Frame& out) noexcept override {
    if (rx_count_ == 0) return false;
    out = rx_[static_cast<std::size_t>(rx_head_)];
    rx_head_ = (rx_head_ + 1) % kCap;
    --rx_count_;
    ++counters_.received;
    return true;
  }
  bool wait(std::int64_t) noexcept override { return rx_count_ > 0; }
  int fd() const noexcept override { return -1; }
  const can::TransportCounters& counters() const noexcept override { return counters_; }

  void inject(const can::Frame& f) noexcept {
    rx_[static_cast<std::size_t>((rx_head_ + rx_count_) % kCap)] = f;
    ++rx_count_;
  }
  std::vector<can::Frame> take() {
    std::vector<can::Frame> out;
    while (tx_count_ > 0) {
      out.push_back(tx_[static_cast<std::size_t>(tx_head_)]);
      tx_head_ = (tx_head_ + 1) % kCap;
      --tx_count_;
    }
    return out;
  }
  void discard() noexcept { tx_count_ = 0; }
  int busy_next = 0;

 private:
  std::string name_;
  can::TransportCounters counters_;
  std::array<can::Frame, kCap> rx_{}, tx_{};
  int rx_head_ = 0, rx_count_ = 0, tx_head_ = 0, tx_count_ = 0;
};

inline std::vector<can::Frame> with_id(const std::vector<can::Frame>& v, std::uint32_t id) {
  std::vector<can::Frame> out;
  for (const auto& f : v)
    if (f.id == id && !f.is_error()) out.push_back(f);
  return out;
}

}  // namespace stewart::drive_sim::test

// The sim backend's safety lines (hal::DigitalIo): every configured line,
// whatever its source kind (a drive's 0x60FD bit, a CiA 401 module, a GPIO
// line), is a simulated register a test or stewartd --inject sets; each
// reads its level as of the plant's time, confirmed every cycle (a simulated
// wire never goes stale unless a test silences it). Outputs are kept for
// tests to read.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "stewart/hal/digital_io.hpp"
#include "stewart/sim/plant.hpp"

namespace stewart::sim {

class SimDigitalIo final : public hal::DigitalIo {
 public:
  static constexpr int kMaxLines = 32;
  explicit SimDigitalIo(const Plant& plant) noexcept : plant_(plant) {}

  hal::Result configure(std::span<const hal::DigitalSource> inputs, std::span<const hal::DigitalSource> outputs) override;
  void read_inputs(std::span<hal::InputLevel> out) noexcept override;
  void write_outputs(std::span<const bool> levels) noexcept override;

  // Test knobs: an input's level, and whether its source answers at all.
  void set_input(int i, bool high) noexcept;
  void silence(int i, bool silent) noexcept;
  bool output(int i) const noexcept { return i >= 0 && i < kMaxLines && out_[static_cast<std::size_t>(i)]; }
  int inputs() const noexcept { return n_in_; }

 private:
  const Plant& plant_;
  int n_in_ = 0, n_out_ = 0;
  std::array<bool, kMaxLines> level_{};
  std::array<bool, kMaxLines> silent_{};
  std::array<bool, kMaxLines> out_{};
};

}  // namespace stewart::sim

// Safety lines from two backends at once, as one hal::DigitalIo in the
// runtime's order: the GPIO lines (DigitalSource::Kind::kGpio) go to one
// backend (stewartd: the controller's GPIO, drivers/gpio), every other line
// to the other (stewartd on CAN: the master's 0x60FD bits and CiA 401
// modules). plan() splits the lines and keeps, for each half, which of the
// runtime's indices its lines are; read_inputs()/write_outputs() gather and
// scatter through buffers sized there (no allocation on the cyclic path).
//
// Two ways to configure: configure() plans and configures both halves with
// their lines (a half with none still gets its empty configure()); or plan()
// alone, when a half is configured elsewhere (the CAN backend configures its
// lines while it boots: stewartd hands it gpio_lines(false)'s complement,
// other_inputs()/other_outputs()).
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "stewart/hal/digital_io.hpp"

namespace stewart::hal {

class RoutedDigitalIo final : public DigitalIo {
 public:
  static bool is_gpio(const DigitalSource& s) noexcept { return s.kind == DigitalSource::Kind::kGpio; }

  // Both must outlive this object. `other` may be given later (set_other):
  // stewartd's CAN backend exists only once it was built with its lines.
  RoutedDigitalIo(DigitalIo& gpio, DigitalIo& other) noexcept : gpio_(&gpio), other_(&other) {}
  explicit RoutedDigitalIo(DigitalIo& gpio) noexcept : gpio_(&gpio) {}
  void set_other(DigitalIo& other) noexcept { other_ = &other; }

  // Splits the lines; configures neither half.
  void plan(std::span<const DigitalSource> inputs, std::span<const DigitalSource> outputs);
  // plan(), then each half's configure() with its lines; a failure names the
  // line by its index in the runtime's order ("input 3 (GPIO ...): ...").
  Result configure(std::span<const DigitalSource> inputs, std::span<const DigitalSource> outputs) override;
  void read_inputs(std::span<InputLevel> out) noexcept override;
  void write_outputs(std::span<const bool> levels) noexcept override;

  // Each half's lines, in the runtime's order among themselves (valid after plan()).
  std::span<const DigitalSource> gpio_inputs() const noexcept { return half_[kGpio].in_src; }
  std::span<const DigitalSource> gpio_outputs() const noexcept { return half_[kGpio].out_src; }
  std::span<const DigitalSource> other_inputs() const noexcept { return half_[kOther].in_src; }
  std::span<const DigitalSource> other_outputs() const noexcept { return half_[kOther].out_src; }
  // A half's message (its lines numbered "input k" / "output k" in its own
  // order) with the first such number in the runtime's order.
  std::string in_runtime_order(bool gpio, std::string message) const;
  // The runtime's index of a half's k-th input/output.
  std::span<const std::size_t> gpio_input_indices() const noexcept { return half_[kGpio].in_index; }
  std::span<const std::size_t> other_input_indices() const noexcept { return half_[kOther].in_index; }
  std::span<const std::size_t> gpio_output_indices() const noexcept { return half_[kGpio].out_index; }
  std::span<const std::size_t> other_output_indices() const noexcept { return half_[kOther].out_index; }

 private:
  enum : std::size_t { kGpio = 0, kOther = 1 };
  struct Half {
    std::vector<DigitalSource> in_src, out_src;
    std::vector<std::size_t> in_index, out_index;  // the runtime's index of each
    std::vector<InputLevel> in_buf;                // the half's readings, kept between cycles
    std::unique_ptr<bool[]> out_buf;               // a span<const bool> needs real bools
  };
  DigitalIo* backend(std::size_t h) noexcept { return h == kGpio ? gpio_ : other_; }

  DigitalIo* gpio_ = nullptr;
  DigitalIo* other_ = nullptr;
  Half half_[2];
};

}  // namespace stewart::hal

// The controller's own GPIO lines as safety lines (hal::DigitalIo): the
// [safety] lines with source = "gpio" (chip, line), through the kernel's GPIO
// character device and Debian's libgpiod (v1 API, libgpiod-dev 1.6).
//
// configure() (off the cyclic path) opens each chip named by a line (a name
// such as "gpiochip0", a path such as "/dev/gpiochip0", a label or a number:
// gpiod_chip_open_lookup) and requests each line for consumer "stewartd": an
// input as input, an output as output at its initial level (set_initial_levels:
// the level of the role being off; low when not given). It fails naming the
// line (hal::describe), the chip and the errno text, and then holds nothing.
// read_inputs() reads each input's value every cycle (known, stamped on the
// loop's clock; a read that fails reads unknown, its last good stamp kept);
// write_outputs() sets each output that changed. Neither allocates, locks,
// logs or throws. The destructor releases the lines and closes the chips.
//
// A build without libgpiod (STEWART_WITH_GPIO=OFF: the aarch64 cross build,
// or no libgpiod-dev) has the same class; its configure() fails for the
// first GPIO line, saying so (an empty configuration is accepted).
#pragma once

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "stewart/hal/actuators.hpp"
#include "stewart/hal/digital_io.hpp"

struct gpiod_chip;
struct gpiod_line;

namespace stewart::gpio {

class GpioLines final : public hal::DigitalIo {
 public:
  static constexpr const char* kConsumer = "stewartd";
  // Whether this build reads GPIO lines at all (STEWART_WITH_GPIO).
  static bool available() noexcept;

  // clock: the loop's (it stamps each reading); nullptr stamps 0.
  explicit GpioLines(hal::Clock* clock = nullptr) noexcept : clock_(clock) {}
  ~GpioLines() override;
  GpioLines(const GpioLines&) = delete;
  GpioLines& operator=(const GpioLines&) = delete;

  void set_clock(hal::Clock* clock) noexcept { clock_ = clock; }
  // Each output's level from configure() until the first write_outputs(), in
  // configure()'s order (missing ones: low). Call before configure().
  void set_initial_levels(std::vector<bool> levels) { initial_ = std::move(levels); }

  // Every line must be a GPIO line (hal::DigitalSource::Kind::kGpio); a line
  // named twice is refused (the kernel would refuse the second request).
  hal::Result configure(std::span<const hal::DigitalSource> inputs, std::span<const hal::DigitalSource> outputs) override;
  void read_inputs(std::span<hal::InputLevel> out) noexcept override;
  void write_outputs(std::span<const bool> levels) noexcept override;

  // The line the last configure() refused, and why (the message is
  // "input|output <index + 1> (<describe>): <why>"); index -1: none refused.
  struct Refusal {
    bool output = false;
    int index = -1;
    std::string why;
  };
  const Refusal& refusal() const noexcept { return refusal_; }

  int inputs() const noexcept { return static_cast<int>(in_.size()); }
  int outputs() const noexcept { return static_cast<int>(out_.size()); }

 private:
  struct Chip {
    std::string name;  // as the configuration gives it
    gpiod_chip* chip = nullptr;
  };
  void release() noexcept;

  hal::Clock* clock_;
  std::vector<bool> initial_;
  Refusal refusal_;
  std::vector<Chip> chips_;
  std::vector<gpiod_line*> in_, out_;
  std::vector<hal::InputLevel> last_;  // per input: the last good reading
  std::vector<int> out_level_;         // per output: the level last set (-1: unknown)
};

}  // namespace stewart::gpio

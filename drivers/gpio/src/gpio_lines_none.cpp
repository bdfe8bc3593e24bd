// The GPIO backend in a build without libgpiod (STEWART_WITH_GPIO=OFF: the
// aarch64 cross build, or no libgpiod-dev): no line can be read, and
// configure() says so for the first GPIO line (see gpio_lines.hpp).
#include "stewart/gpio/gpio_lines.hpp"

namespace stewart::gpio {

bool GpioLines::available() noexcept { return false; }

GpioLines::~GpioLines() = default;

void GpioLines::release() noexcept {}

hal::Result GpioLines::configure(std::span<const hal::DigitalSource> inputs, std::span<const hal::DigitalSource> outputs) {
  // The first line says it: the start stops there.
  refusal_ = Refusal{};
  const bool output = inputs.empty();
  const auto lines = output ? outputs : inputs;
  if (lines.empty()) return hal::Result::success();
  refusal_ = Refusal{output, 0, "this build has no libgpiod (STEWART_WITH_GPIO=OFF): " + hal::describe(lines[0], output) +
                                    " cannot be " + (output ? "driven" : "read")};
  return hal::Result::failure(std::string(output ? "output" : "input") + " 1 (" + hal::describe(lines[0], output) + "): " +
                              refusal_.why);
}

void GpioLines::read_inputs(std::span<hal::InputLevel> out) noexcept {
  for (hal::InputLevel& o : out) o = hal::InputLevel{};
}

void GpioLines::write_outputs(std::span<const bool>) noexcept {}

}  // namespace stewart::gpio

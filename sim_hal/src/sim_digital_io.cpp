// The sim backend's safety lines (see sim_digital_io.hpp).
#include "stewart/sim/sim_digital_io.hpp"

#include <cmath>

namespace stewart::sim {

hal::Result SimDigitalIo::configure(std::span<const hal::DigitalSource> inputs, std::span<const hal::DigitalSource> outputs) {
  if (inputs.size() > kMaxLines || outputs.size() > kMaxLines)
    return hal::Result::failure("the sim backend simulates at most " + std::to_string(kMaxLines) + " input and output lines");
  n_in_ = static_cast<int>(inputs.size());
  n_out_ = static_cast<int>(outputs.size());
  return hal::Result::success();
}

void SimDigitalIo::set_input(int i, bool high) noexcept {
  if (i >= 0 && i < kMaxLines) level_[static_cast<std::size_t>(i)] = high;
}

void SimDigitalIo::silence(int i, bool silent) noexcept {
  if (i >= 0 && i < kMaxLines) silent_[static_cast<std::size_t>(i)] = silent;
}

void SimDigitalIo::read_inputs(std::span<hal::InputLevel> out) noexcept {
  const auto now = static_cast<std::int64_t>(std::llround(plant_.time() * 1e9));
  for (std::size_t i = 0; i < out.size() && i < static_cast<std::size_t>(n_in_); ++i) {
    if (silent_[i]) continue;  // a source gone silent: the last reading stays, its stamp ages
    out[i] = hal::InputLevel{true, level_[i], now};
  }
}

void SimDigitalIo::write_outputs(std::span<const bool> levels) noexcept {
  for (std::size_t i = 0; i < levels.size() && i < static_cast<std::size_t>(n_out_); ++i) out_[i] = levels[i];
}

}  // namespace stewart::sim

// The safety lines of two backends as one (see routed_digital_io.hpp).
#include "stewart/hal/routed_digital_io.hpp"

#include <string>

namespace stewart::hal {

namespace {
// The first "input N" / "output N" of the message (at its start or after a
// space), N counted in the half's order, renumbered in the runtime's.
std::string renumber(std::string message, std::span<const std::size_t> in_index, std::span<const std::size_t> out_index) {
  for (std::size_t p = 0; p < message.size(); ++p) {
    if (p > 0 && message[p - 1] != ' ') continue;
    for (const bool output : {false, true}) {
      const std::string what = output ? "output " : "input ";
      if (message.compare(p, what.size(), what) != 0) continue;
      std::size_t q = p + what.size(), n = 0;
      const std::size_t digits = q;
      while (q < message.size() && message[q] >= '0' && message[q] <= '9') n = n * 10 + static_cast<std::size_t>(message[q++] - '0');
      const auto index = output ? out_index : in_index;
      if (q == digits || n < 1 || n > index.size()) continue;
      return message.substr(0, digits) + std::to_string(index[n - 1] + 1) + message.substr(q);
    }
  }
  return message;
}
}  // namespace

std::string RoutedDigitalIo::in_runtime_order(bool gpio, std::string message) const {
  const Half& h = half_[gpio ? kGpio : kOther];
  return renumber(std::move(message), h.in_index, h.out_index);
}

void RoutedDigitalIo::plan(std::span<const DigitalSource> inputs, std::span<const DigitalSource> outputs) {
  for (Half& h : half_) h = Half{};
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    Half& h = half_[is_gpio(inputs[i]) ? kGpio : kOther];
    h.in_src.push_back(inputs[i]);
    h.in_index.push_back(i);
  }
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    Half& h = half_[is_gpio(outputs[i]) ? kGpio : kOther];
    h.out_src.push_back(outputs[i]);
    h.out_index.push_back(i);
  }
  for (Half& h : half_) {
    h.in_buf.assign(h.in_src.size(), InputLevel{});
    h.out_buf = std::make_unique<bool[]>(h.out_src.size());  // value-initialised: low
  }
}

Result RoutedDigitalIo::configure(std::span<const DigitalSource> inputs, std::span<const DigitalSource> outputs) {
  plan(inputs, outputs);
  for (std::size_t b = 0; b < 2; ++b) {
    const Half& h = half_[b];
    DigitalIo* io = backend(b);
    if (io == nullptr) {
      if (h.in_src.empty() && h.out_src.empty()) continue;
      return Result::failure(std::string(h.in_src.empty() ? "output " : "input ") +
                             std::to_string((h.in_src.empty() ? h.out_index[0] : h.in_index[0]) + 1) + " (" +
                             describe(h.in_src.empty() ? h.out_src[0] : h.in_src[0], h.in_src.empty()) +
                             "): no backend serves this kind of line here");
    }
    Result r = io->configure(h.in_src, h.out_src);
    if (r.ok) continue;
    r.message = in_runtime_order(b == kGpio, std::move(r.message));
    return r;
  }
  return Result::success();
}

void RoutedDigitalIo::read_inputs(std::span<InputLevel> out) noexcept {
  for (std::size_t b = 0; b < 2; ++b) {
    Half& h = half_[b];
    DigitalIo* io = backend(b);
    if (h.in_buf.empty() || io == nullptr) continue;
    io->read_inputs(h.in_buf);
    for (std::size_t k = 0; k < h.in_buf.size(); ++k)
      if (h.in_index[k] < out.size()) out[h.in_index[k]] = h.in_buf[k];
  }
}

void RoutedDigitalIo::write_outputs(std::span<const bool> levels) noexcept {
  for (std::size_t b = 0; b < 2; ++b) {
    Half& h = half_[b];
    const std::size_t n = h.out_src.size();
    DigitalIo* io = backend(b);
    if (n == 0 || io == nullptr) continue;
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = h.out_index[k];
      h.out_buf[k] = i < levels.size() && levels[i];
    }
    io->write_outputs(std::span<const bool>(h.out_buf.get(), n));
  }
}

}  // namespace stewart::hal

// The GPIO backend's safety lines through libgpiod's v1 API (see
// gpio_lines.hpp); built when STEWART_WITH_GPIO is ON.
#include "stewart/gpio/gpio_lines.hpp"

#include <gpiod.h>

#include <cerrno>
#include <cstring>

namespace stewart::gpio {

namespace {
std::string line_name(const hal::DigitalSource& s, bool output, std::size_t i) {
  return std::string(output ? "output " : "input ") + std::to_string(i + 1) + " (" + hal::describe(s, output) + ")";
}

std::string errno_text(int e) { return std::string(std::strerror(e)) + " (errno " + std::to_string(e) + ")"; }

// Why a chip did not open, in words a commissioning engineer can act on.
std::string open_failure(const std::string& chip, int e) {
  std::string why = "cannot open GPIO chip \"" + chip + "\": " + errno_text(e);
  if (e == ENOENT)
    why += "; no such chip (the chips this kernel offers are /dev/gpiochip*, which gpiodetect of the Debian package gpiod lists)";
  else if (e == ENOTTY || e == ENODEV)
    why += "; it is not a GPIO chip's character device";
  else if (e == EACCES || e == EPERM)
    why += "; stewartd's user may not open it (a udev rule or the gpio group gives access)";
  return why;
}
}  // namespace

bool GpioLines::available() noexcept { return true; }

GpioLines::~GpioLines() { release(); }

void GpioLines::release() noexcept {
  for (gpiod_line* l : in_)
    if (l != nullptr) gpiod_line_release(l);
  for (gpiod_line* l : out_)
    if (l != nullptr) gpiod_line_release(l);
  for (Chip& c : chips_)
    if (c.chip != nullptr) gpiod_chip_close(c.chip);
  in_.clear();
  out_.clear();
  chips_.clear();
  last_.clear();
  out_level_.clear();
}

hal::Result GpioLines::configure(std::span<const hal::DigitalSource> inputs, std::span<const hal::DigitalSource> outputs) {
  release();
  refusal_ = Refusal{};
  in_.reserve(inputs.size());
  out_.reserve(outputs.size());
  bool output = false;
  std::size_t i = 0;
  auto fail = [&](std::string why) {
    release();  // a refused configuration holds no line and no chip
    const auto lines = output ? outputs : inputs;
    refusal_ = Refusal{output, static_cast<int>(i), why};
    return hal::Result::failure(line_name(lines[i], output, i) + ": " + std::move(why));
  };
  // The lines themselves first: a configuration error is said before a chip is tried.
  for (int pass = 0; pass < 2; ++pass) {
    output = pass == 1;
    const auto lines = output ? outputs : inputs;
    for (i = 0; i < lines.size(); ++i) {
      const hal::DigitalSource& s = lines[i];
      if (s.kind != hal::DigitalSource::Kind::kGpio)
        return fail("not a GPIO line (the GPIO backend serves the lines with source = \"gpio\")");
      if (s.chip.empty()) return fail("no chip named");
      if (s.line < 0) return fail("line " + std::to_string(s.line) + " is not a line offset (0, 1, ...)");
      // The same line twice: the kernel would refuse the second request
      // (busy); say which two lines they are instead.
      for (int p = 0; p <= pass; ++p) {
        const auto earlier = p == 1 ? outputs : inputs;
        const std::size_t n = p == pass ? i : earlier.size();
        for (std::size_t k = 0; k < n; ++k)
          if (earlier[k].kind == s.kind && earlier[k].chip == s.chip && earlier[k].line == s.line)
            return fail(std::string("the same line as ") + (p == 1 ? "output " : "input ") + std::to_string(k + 1));
      }
    }
  }
  for (int pass = 0; pass < 2; ++pass) {
    output = pass == 1;
    const auto lines = output ? outputs : inputs;
    for (i = 0; i < lines.size(); ++i) {
      const hal::DigitalSource& s = lines[i];
      Chip* chip = nullptr;
      for (Chip& c : chips_)
        if (c.name == s.chip) chip = &c;
      if (chip == nullptr) {
        errno = 0;
        gpiod_chip* opened = gpiod_chip_open_lookup(s.chip.c_str());
        if (opened == nullptr) return fail(open_failure(s.chip, errno != 0 ? errno : ENOENT));
        chips_.push_back(Chip{s.chip, opened});
        chip = &chips_.back();
      }
      const auto offset = static_cast<unsigned>(s.line);
      const unsigned count = gpiod_chip_num_lines(chip->chip);
      if (offset >= count)
        return fail("GPIO chip \"" + s.chip + "\" (" + gpiod_chip_name(chip->chip) + ", \"" + gpiod_chip_label(chip->chip) +
                    "\") has lines 0.." + std::to_string(count == 0 ? 0 : count - 1));
      errno = 0;
      gpiod_line* line = gpiod_chip_get_line(chip->chip, offset);
      if (line == nullptr)
        return fail("cannot get line " + std::to_string(offset) + " of GPIO chip \"" + s.chip + "\": " + errno_text(errno));
      // Who holds it, read before our request (the kernel says it only of a used line).
      const char* holder = gpiod_line_is_used(line) ? gpiod_line_consumer(line) : nullptr;
      const std::string held_by = holder != nullptr ? std::string(holder) : std::string();
      errno = 0;
      int rc = 0;
      if (output) {
        const int level = i < initial_.size() && initial_[i] ? 1 : 0;
        rc = gpiod_line_request_output(line, kConsumer, level);
        if (rc == 0) {
          out_.push_back(line);
          out_level_.push_back(level);
        }
      } else {
        rc = gpiod_line_request_input(line, kConsumer);
        if (rc == 0) {
          in_.push_back(line);
          last_.push_back(hal::InputLevel{});
        }
      }
      if (rc != 0) {
        const int e = errno;
        std::string why = "cannot request line " + std::to_string(offset) + " of GPIO chip \"" + s.chip + "\" as " +
                          (output ? "output" : "input") + ": " + errno_text(e);
        if (e == EBUSY) why += held_by.empty() ? "; the line is in use" : "; the line is in use by \"" + held_by + "\"";
        return fail(why);
      }
    }
  }
  return hal::Result::success();
}

void GpioLines::read_inputs(std::span<hal::InputLevel> out) noexcept {
  const std::int64_t now = clock_ != nullptr ? clock_->now_ns() : 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (i >= in_.size()) {
      out[i] = hal::InputLevel{};
      continue;
    }
    const int v = gpiod_line_get_value(in_[i]);
    hal::InputLevel& last = last_[i];
    if (v < 0) {
      last.known = false;  // the line is gone (chip removed, error): open, its stamp ages
    } else {
      last = hal::InputLevel{true, v != 0, now};
    }
    out[i] = last;
  }
}

void GpioLines::write_outputs(std::span<const bool> levels) noexcept {
  const std::size_t n = levels.size() < out_.size() ? levels.size() : out_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const int level = levels[i] ? 1 : 0;
    if (level == out_level_[i]) continue;  // one ioctl per change, not per cycle
    out_level_[i] = gpiod_line_set_value(out_[i], level) == 0 ? level : -1;  // -1: try again next cycle
  }
}

}  // namespace stewart::gpio

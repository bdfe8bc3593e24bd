// A clock that can stall once: the machine hangs for a while and the plant
// goes on. Fault injection for stewartd's --inject stall and the soak run.
#pragma once

#include <cstdint>

#include "stewart/hal/actuators.hpp"

namespace stewart::runtime {

class StallableClock final : public hal::Clock {
 public:
  explicit StallableClock(hal::Clock& inner) noexcept : inner_(inner) {}
  std::int64_t now_ns() noexcept override {
    if (pending_ > 0) {
      inner_.sleep_until(inner_.now_ns() + pending_);
      pending_ = 0;
    }
    return inner_.now_ns();
  }
  void sleep_until(std::int64_t d) noexcept override { inner_.sleep_until(d); }
  void stall(std::int64_t ns) noexcept { pending_ = ns; }

 private:
  hal::Clock& inner_;
  std::int64_t pending_ = 0;
};

}  // namespace stewart::runtime

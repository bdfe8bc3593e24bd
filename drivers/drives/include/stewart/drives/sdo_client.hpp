// A blocking SDO client (expedited transfers) for the boot sequence: one
// request outstanding, a timeout per request on CLOCK_MONOTONIC, and errors
// that say what was asked and why it failed (the CiA 301 abort text). Never
// used on the cyclic path. Frames that arrive meanwhile and are not the
// answer go to `other` (boot-up messages, heartbeats, EMCYs).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "stewart/can/transport.hpp"

namespace stewart::drives {

struct SdoResult {
  bool ok = false;
  std::uint32_t value = 0;       // upload: the data, zero-extended
  std::uint32_t abort_code = 0;  // when the server aborted
  bool timed_out = false;
  std::string error;             // "SDO read 0x6502 sub 0: abort 0x06020000 (object does not exist ...)"
};

// CLOCK_MONOTONIC [ns].
std::int64_t wall_ns() noexcept;

class SdoClient {
 public:
  SdoClient(can::Transport& bus, std::uint8_t node, std::int64_t timeout_ns,
            std::function<void(const can::Frame&)> other = {})
      : bus_(bus), node_(node), timeout_ns_(timeout_ns), other_(std::move(other)) {}

  SdoResult read(std::uint16_t index, std::uint8_t sub);
  SdoResult write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size);

 private:
  SdoResult transfer(const can::Frame& request, bool upload, std::uint16_t index, std::uint8_t sub,
                     const std::string& what);
  can::Transport& bus_;
  std::uint8_t node_;
  std::int64_t timeout_ns_;
  std::function<void(const can::Frame&)> other_;
};

// "0x6502 sub 0"
std::string object_name(std::uint16_t index, std::uint8_t sub);

}  // namespace stewart::drives

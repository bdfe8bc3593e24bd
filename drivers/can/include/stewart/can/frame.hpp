// A classic CAN frame as the whole CAN backend sees it, independent of the
// transport (SocketCAN or the user-space bus). 11-bit identifiers unless
// kExtended; error frames (kError) carry the SocketCAN error class bits
// (linux/can/error.h CAN_ERR_*) in `id` and the details in `data`.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <initializer_list>

namespace stewart::can {

struct Frame {
  static constexpr std::uint8_t kRtr = 0x1;       // remote transmission request
  static constexpr std::uint8_t kExtended = 0x2;  // 29-bit identifier
  static constexpr std::uint8_t kError = 0x4;     // error frame (received; sent only on the user-space bus, to emulate faults)

  std::uint32_t id = 0;
  std::uint8_t len = 0;  // data length, 0..8
  std::uint8_t flags = 0;
  std::array<std::uint8_t, 8> data{};

  bool is_error() const noexcept { return (flags & kError) != 0; }
  bool is_rtr() const noexcept { return (flags & kRtr) != 0; }

  static Frame make(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) noexcept {
    Frame f;
    f.id = id;
    for (std::uint8_t b : bytes) {
      if (f.len == 8) break;
      f.data[f.len++] = b;
    }
    return f;
  }
};

inline bool operator==(const Frame& a, const Frame& b) noexcept {
  return a.id == b.id && a.len == b.len && a.flags == b.flags && std::memcmp(a.data.data(), b.data.data(), a.len) == 0;
}

// Error-frame classes (the values of linux/can/error.h, so SocketCAN error
// frames pass through unchanged and the user-space bus can emulate them).
namespace err {
inline constexpr std::uint32_t kTxTimeout = 0x001;
inline constexpr std::uint32_t kLostArbitration = 0x002;
inline constexpr std::uint32_t kController = 0x004;  // data[1]: CAN_ERR_CRTL_* (error passive, warning, overflow)
inline constexpr std::uint32_t kProtocol = 0x008;
inline constexpr std::uint32_t kTransceiver = 0x010;
inline constexpr std::uint32_t kNoAck = 0x020;
inline constexpr std::uint32_t kBusOff = 0x040;
inline constexpr std::uint32_t kBusError = 0x080;
inline constexpr std::uint32_t kRestarted = 0x100;
// data[1] bits for kController
inline constexpr std::uint8_t kCtrlRxOverflow = 0x01;
inline constexpr std::uint8_t kCtrlTxOverflow = 0x02;
inline constexpr std::uint8_t kCtrlRxWarning = 0x04;
inline constexpr std::uint8_t kCtrlTxWarning = 0x08;
inline constexpr std::uint8_t kCtrlRxPassive = 0x10;
inline constexpr std::uint8_t kCtrlTxPassive = 0x20;
inline constexpr std::uint8_t kCtrlActive = 0x40;
}  // namespace err

}  // namespace stewart::can

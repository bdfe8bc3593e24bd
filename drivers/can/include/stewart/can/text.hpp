// Frames as text, in can-utils' syntax: cansend's "123#DEADBEEF" and
// candump -L's "(1436509052.249713) vcan0 123#DEADBEEF". For tools, tests and
// logs off the cyclic path (these allocate).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "stewart/can/frame.hpp"

namespace stewart::can {

// cansend syntax: ID#DATA with ID 3 hex digits (11-bit) or 8 (29-bit), DATA
// 0..8 bytes as hex pairs, optionally separated by '.'; ID#R or ID#Rn (n =
// 0..8) for a remote request. false with a message naming what is wrong.
bool parse_frame(std::string_view text, Frame& out, std::string& error);

// The same syntax back; error frames as candump prints them: 8 digits with
// CAN_ERR_FLAG (0x20000000) set, e.g. "20000040#0000000000000000".
std::string format_frame(const Frame& f);

// One candump -L line (no newline): "(SECONDS.MICROS) IFNAME FRAME".
std::string format_candump(const Frame& f, std::string_view ifname, std::int64_t unix_time_ns);

// The interface name stewart-can prints for a bus spec: IFNAME for
// "socketcan:IFNAME" or "IFNAME", the directory's last component for
// "udp:PATH" (udp:/tmp/bus0 → bus0).
std::string bus_label(std::string_view spec);

}  // namespace stewart::can

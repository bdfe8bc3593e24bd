// Frames as text in can-utils' syntax (cansend, candump -L).
#include "stewart/can/text.hpp"

#include <cinttypes>
#include <cstdio>

namespace stewart::can {
namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

constexpr char kHex[] = "0123456789ABCDEF";

}  // namespace

bool parse_frame(std::string_view text, Frame& out, std::string& error) {
  const std::string quoted = "'" + std::string(text) + "'";
  const auto hash = text.find('#');
  if (hash == std::string_view::npos) {
    error = quoted + ": no '#' (expected ID#DATA, e.g. 123#DEADBEEF, 12345678#00, 123#R)";
    return false;
  }
  const std::string_view id_text = text.substr(0, hash);
  std::string_view data = text.substr(hash + 1);
  if (id_text.size() != 3 && id_text.size() != 8) {
    error = quoted + ": the id must be 3 hex digits (11-bit) or 8 (29-bit), not " + std::to_string(id_text.size());
    return false;
  }
  Frame f;
  for (char c : id_text) {
    const int v = hex_value(c);
    if (v < 0) {
      error = quoted + ": '" + std::string(1, c) + "' in the id is not a hex digit";
      return false;
    }
    f.id = (f.id << 4) | static_cast<std::uint32_t>(v);
  }
  if (id_text.size() == 3) {
    if (f.id > 0x7FF) {
      error = quoted + ": an 11-bit id is at most 7FF";
      return false;
    }
  } else {
    if (f.id > 0x1FFFFFFF) {
      error = quoted + ": a 29-bit id is at most 1FFFFFFF (error frames: stewart-can error)";
      return false;
    }
    f.flags |= Frame::kExtended;
  }
  if (!data.empty() && data[0] == '#') {
    error = quoted + ": CAN FD frames (ID##...) are not supported, only classic CAN";
    return false;
  }
  if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) {
    f.flags |= Frame::kRtr;
    data.remove_prefix(1);
    if (data.size() > 1 || (data.size() == 1 && (data[0] < '0' || data[0] > '8'))) {
      error = quoted + ": after R only a length digit 0..8 may follow";
      return false;
    }
    if (data.size() == 1) f.len = static_cast<std::uint8_t>(data[0] - '0');
    out = f;
    return true;
  }
  std::size_t i = 0;
  while (i < data.size()) {
    if (data[i] == '.') {
      ++i;
      continue;
    }
    if (i + 1 >= data.size() || hex_value(data[i]) < 0 || hex_value(data[i + 1]) < 0) {
      error = quoted + ": the data must be whole bytes as hex pairs (e.g. DEADBEEF or DE.AD.BE.EF)";
      return false;
    }
    if (f.len == 8) {
      error = quoted + ": more than 8 data bytes";
      return false;
    }
    f.data[f.len++] = static_cast<std::uint8_t>(hex_value(data[i]) * 16 + hex_value(data[i + 1]));
    i += 2;
  }
  out = f;
  return true;
}

std::string format_frame(const Frame& f) {
  char id[16];
  if (f.is_error())
    std::snprintf(id, sizeof id, "%08" PRIX32, (f.id & 0x1FFFFFFFU) | 0x20000000U);
  else if (f.flags & Frame::kExtended)
    std::snprintf(id, sizeof id, "%08" PRIX32, f.id & 0x1FFFFFFFU);
  else
    std::snprintf(id, sizeof id, "%03" PRIX32, f.id & 0x7FFU);
  std::string s = id;
  s += '#';
  if (f.is_rtr()) {
    s += 'R';
    if (f.len > 0) s += static_cast<char>('0' + (f.len > 8 ? 8 : f.len));
    return s;
  }
  for (std::size_t i = 0; i < f.len && i < 8; ++i) {
    s += kHex[f.data[i] >> 4];
    s += kHex[f.data[i] & 0xF];
  }
  return s;
}

std::string format_candump(const Frame& f, std::string_view ifname, std::int64_t unix_time_ns) {
  char ts[48];
  std::snprintf(ts, sizeof ts, "(%010" PRId64 ".%06" PRId64 ") ", unix_time_ns / 1'000'000'000,
                (unix_time_ns % 1'000'000'000) / 1000);
  std::string s = ts;
  s += ifname;
  s += ' ';
  s += format_frame(f);
  return s;
}

std::string bus_label(std::string_view spec) {
  if (spec.starts_with("socketcan:")) return std::string(spec.substr(10));
  if (spec.starts_with("udp:")) {
    std::string_view p = spec.substr(4);
    while (p.size() > 1 && p.back() == '/') p.remove_suffix(1);
    const auto slash = p.rfind('/');
    if (slash != std::string_view::npos && slash + 1 < p.size()) p = p.substr(slash + 1);
    return std::string(p);
  }
  return std::string(spec);
}

}  // namespace stewart::can

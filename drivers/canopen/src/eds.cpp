#include "stewart/canopen/eds.hpp"

#include <ini.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

namespace stewart::canopen {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::string hex(unsigned v, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", digits, v);
  return buf;
}

// An unsigned number as CiA 306 writes them: decimal or 0x hex.
std::optional<std::uint64_t> parse_unsigned(std::string_view s) {
  s = trim(s);
  int base = 10;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    s.remove_prefix(2);
    base = 16;
  }
  if (s.empty()) return std::nullopt;
  std::uint64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v, base);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<std::int64_t> parse_signed(std::string_view s) {
  s = trim(s);
  bool neg = false;
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) {
    neg = s[0] == '-';
    s.remove_prefix(1);
  }
  const auto u = parse_unsigned(s);
  if (!u || *u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) return std::nullopt;
  return neg ? -static_cast<std::int64_t>(*u) : static_cast<std::int64_t>(*u);
}

// "1018" -> index, "1018sub1" -> index and sub (both hex); other sections: false.
bool object_section(std::string_view name, std::uint16_t& index, std::uint8_t& sub, bool& has_sub) {
  const std::string s = lower(name);
  const auto p = s.find("sub");
  const std::string idx = s.substr(0, p);
  if (idx.empty() || idx.size() > 4) return false;
  unsigned i = 0;
  auto r = std::from_chars(idx.data(), idx.data() + idx.size(), i, 16);
  if (r.ec != std::errc() || r.ptr != idx.data() + idx.size()) return false;
  index = static_cast<std::uint16_t>(i);
  has_sub = p != std::string::npos;
  sub = 0;
  if (has_sub) {
    const std::string sd = s.substr(p + 3);
    unsigned v = 0;
    r = std::from_chars(sd.data(), sd.data() + sd.size(), v, 16);
    if (sd.empty() || r.ec != std::errc() || r.ptr != sd.data() + sd.size() || v > 0xFF) return false;
    sub = static_cast<std::uint8_t>(v);
  }
  return true;
}

struct Parser {
  std::string_view text;
  std::size_t pos = 0;
  int line = 0;
  std::string source;
  std::vector<std::string> errors;
  EdsFile file;
  // The section being read: its name as the header wrote it, its line, its entry.
  std::string header;
  int header_line = 0;
  std::string section;  // the section the handler last saw
  int entry = -1;       // index into file.entries, -1: not an object section

  void error(int at, const std::string& message) { errors.push_back(source + ":" + std::to_string(at) + ": " + message); }
};

// inih's reader: one line per call, counted; a section header's line kept.
char* read_line(char* str, int num, void* stream) {
  auto& p = *static_cast<Parser*>(stream);
  if (p.pos >= p.text.size()) return nullptr;
  const auto nl = p.text.find('\n', p.pos);
  std::string_view l = p.text.substr(p.pos, nl == std::string_view::npos ? std::string_view::npos : nl - p.pos);
  p.pos = nl == std::string_view::npos ? p.text.size() : nl + 1;
  ++p.line;
  const auto cap = static_cast<std::size_t>(num) - 2;  // room for '\n' and the terminator
  if (l.size() > cap) {
    p.error(p.line, "line longer than " + std::to_string(cap) + " characters; ignored");
    l = std::string_view();
  }
  const std::string_view t = trim(l);
  if (!t.empty() && t.front() == '[') {
    p.header = std::string(t.substr(1, t.find(']') == std::string_view::npos ? std::string_view::npos : t.find(']') - 1));
    p.header_line = p.line;
  }
  if (!l.empty()) std::memcpy(str, l.data(), l.size());
  str[l.size()] = '\n';
  str[l.size() + 1] = '\0';
  return str;
}

int on_key(void* user, const char* section, const char* name, const char* value) {
  auto& p = *static_cast<Parser*>(user);
  if (p.section != section || p.entry < 0) {
    if (p.section != section) {
      p.section = section;
      p.entry = -1;
      std::uint16_t index = 0;
      std::uint8_t sub = 0;
      bool has_sub = false;
      if (object_section(section, index, sub, has_sub)) {
        if (const EdsEntry* dup = p.file.find(index, sub); dup != nullptr && has_sub) {
          p.error(p.header_line, "[" + std::string(section) + "] repeats the object of line " + std::to_string(dup->line));
        }
        EdsEntry e;
        e.index = index;
        e.sub = sub;
        e.line = p.header_line;
        e.object_type = has_sub ? 7 : 0;  // a header's type comes with its ObjectType key (VAR when absent)
        p.file.entries.push_back(std::move(e));
        p.entry = static_cast<int>(p.file.entries.size()) - 1;
      }
    }
    if (p.entry < 0) return 1;  // [FileInfo], [DeviceInfo], [MandatoryObjects], ...: nothing the master needs
  }
  EdsEntry& e = p.file.entries[static_cast<std::size_t>(p.entry)];
  const std::string key = lower(name);
  const std::string_view v = trim(value);
  const auto number = [&](std::uint64_t max) -> std::optional<std::uint64_t> {
    const auto n = parse_unsigned(v);
    if (!n || *n > max) {
      p.error(p.line, "[" + std::string(section) + "] " + name + " = \"" + std::string(v) + "\": expected a number in [0, " +
                          hex(static_cast<unsigned>(max), 2) + "] (decimal or 0x hex)");
      return std::nullopt;
    }
    return n;
  };
  if (key == "parametername") {
    e.name = std::string(v);
  } else if (key == "objecttype") {
    if (const auto n = number(0xFF)) {
      if (*n != 7 && *n != 8 && *n != 9 && *n != 2 && *n != 5)
        p.error(p.line, "[" + std::string(section) + "] ObjectType = " + std::string(v) +
                            ": expected 0x7 (VAR), 0x8 (ARRAY), 0x9 (RECORD), 0x2 (DOMAIN) or 0x5 (DEFTYPE)");
      e.object_type = static_cast<std::uint8_t>(*n);
    }
  } else if (key == "datatype") {
    if (const auto n = number(0xFFFF)) e.data_type = static_cast<std::uint16_t>(*n);
  } else if (key == "accesstype") {
    const std::string a = lower(v);
    if (a != "ro" && a != "wo" && a != "rw" && a != "rwr" && a != "rww" && a != "const")
      p.error(p.line, "[" + std::string(section) + "] AccessType = \"" + std::string(v) +
                          "\": expected one of ro, wo, rw, rwr, rww, const");
    e.access = a;
  } else if (key == "pdomapping") {
    if (const auto n = number(1)) e.pdo_mapping = *n == 1;
  } else if (key == "defaultvalue") {
    e.default_value = std::string(v);
  } else if (key == "parametervalue") {
    e.parameter_value = std::string(v);
    e.parameter_value_line = p.line;
  }
  return 1;
}


}  // namespace

std::string data_type_name(std::uint16_t t) {
  switch (t) {
    case dtype::kBoolean: return "BOOLEAN";
    case dtype::kInt8: return "INTEGER8";
    case dtype::kInt16: return "INTEGER16";
    case dtype::kInt32: return "INTEGER32";
    case dtype::kUint8: return "UNSIGNED8";
    case dtype::kUint16: return "UNSIGNED16";
    case dtype::kUint32: return "UNSIGNED32";
    case dtype::kReal32: return "REAL32";
    case dtype::kVisibleString: return "VISIBLE_STRING";
    case dtype::kOctetString: return "OCTET_STRING";
    case dtype::kDomain: return "DOMAIN";
    case dtype::kInt64: return "INTEGER64";
    case dtype::kUint64: return "UNSIGNED64";
    default: return hex(t, 4);
  }
}

const EdsEntry* EdsFile::find(std::uint16_t index, std::uint8_t sub) const noexcept {
  for (const EdsEntry& e : entries)
    if (e.index == index && e.sub == sub && e.object_type != 8 && e.object_type != 9) return &e;
  return nullptr;
}

EdsLoad parse_eds(std::string_view text, std::string source_name) {
  Parser p;
  p.text = text;
  p.source = std::move(source_name);
  p.file.path = p.source;
  const int bad = ini_parse_stream(&read_line, &p, &on_key, &p);
  if (bad > 0) p.error(bad, "not an INI line (expected [SECTION], KEY=VALUE, a ; comment or nothing)");
  EdsLoad r;
  for (EdsEntry& e : p.file.entries) {
    if (e.object_type == 0) e.object_type = 7;
    if ((e.object_type == 7) && e.data_type == 0)
      p.error(e.line, "object " + hex(e.index, 4) + " sub " + std::to_string(e.sub) + " has no DataType");
  }
  std::stable_sort(p.errors.begin(), p.errors.end(), [&](const std::string& a, const std::string& b) {
    return std::atoi(a.c_str() + p.source.size() + 1) < std::atoi(b.c_str() + p.source.size() + 1);
  });
  r.errors = std::move(p.errors);
  if (r.errors.empty()) r.file = std::move(p.file);
  return r;
}

EdsLoad load_eds(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    EdsLoad r;
    r.errors.push_back(path + ": cannot open the file: " + std::strerror(errno));
    return r;
  }
  std::ostringstream s;
  s << in.rdbuf();
  return parse_eds(s.str(), path);
}

std::optional<std::vector<std::uint8_t>> encode_value(std::uint16_t data_type, std::string_view text, std::uint8_t node,
                                                      std::string& why) {
  const std::string_view t = trim(text);
  std::vector<std::uint8_t> out;
  const auto le = [&](std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  };
  int size = 0;
  bool is_signed = false;
  switch (data_type) {
    case dtype::kBoolean: size = 1; break;
    case dtype::kInt8: size = 1; is_signed = true; break;
    case dtype::kInt16: size = 2; is_signed = true; break;
    case dtype::kInt32: size = 4; is_signed = true; break;
    case dtype::kInt64: size = 8; is_signed = true; break;
    case dtype::kUint8: size = 1; break;
    case dtype::kUint16: size = 2; break;
    case dtype::kUint32: size = 4; break;
    case dtype::kUint64: size = 8; break;
    case dtype::kReal32: {
      char buf[64] = {};
      const std::size_t n = std::min(t.size(), sizeof buf - 1);
      std::memcpy(buf, t.data(), n);
      char* end = nullptr;
      const double d = std::strtod(buf, &end);
      if (n == 0 || end != buf + n) {
        why = "\"" + std::string(t) + "\" is not a number (REAL32)";
        return std::nullopt;
      }
      const auto f = static_cast<float>(d);
      std::uint32_t bits = 0;
      std::memcpy(&bits, &f, sizeof bits);
      le(bits, 4);
      return out;
    }
    case dtype::kVisibleString:
      for (const char c : t) {
        if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7E) {
          why = "a VISIBLE_STRING holds printable ASCII only";
          return std::nullopt;
        }
        out.push_back(static_cast<std::uint8_t>(c));
      }
      return out;
    default:
      why = "data type " + data_type_name(data_type) +
            " is not written by stewartd (BOOLEAN, INTEGER8..64, UNSIGNED8..64, REAL32 and VISIBLE_STRING are)";
      return std::nullopt;
  }
  // An integer, perhaps relative to the node id.
  std::string s(t);
  std::int64_t add = 0;
  const std::string l = lower(s);
  if (const auto k = l.find("$nodeid"); k != std::string::npos) {
    add = node;
    std::string rest = s.substr(0, k) + s.substr(k + 7);
    std::string_view r = trim(rest);
    if (!r.empty() && r.front() == '+') r.remove_prefix(1);
    else if (!r.empty() && r.back() == '+') r.remove_suffix(1);
    s = std::string(trim(r));
    if (s.empty()) s = "0";
  }
  const auto v = is_signed ? parse_signed(s) : std::optional<std::int64_t>();
  const auto u = is_signed ? std::optional<std::uint64_t>() : parse_unsigned(s);
  if ((is_signed && !v) || (!is_signed && !u)) {
    why = "\"" + std::string(t) + "\" is not an integer (decimal, 0x hex, or $NODEID+N)";
    return std::nullopt;
  }
  const int bits = 8 * size;
  if (is_signed) {
    const std::int64_t x = *v + add;
    const std::int64_t lo = bits == 64 ? std::numeric_limits<std::int64_t>::min() : -(std::int64_t{1} << (bits - 1));
    const std::int64_t hi = bits == 64 ? std::numeric_limits<std::int64_t>::max() : (std::int64_t{1} << (bits - 1)) - 1;
    if (x < lo || x > hi) {
      why = std::to_string(x) + " does not fit " + data_type_name(data_type) + " [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
      return std::nullopt;
    }
    le(static_cast<std::uint64_t>(x), size);
  } else {
    const std::uint64_t x = *u + static_cast<std::uint64_t>(add);
    const std::uint64_t hi = data_type == dtype::kBoolean ? 1 : (bits == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1);
    if (x > hi || x < *u) {
      why = std::to_string(x) + " does not fit " + data_type_name(data_type) + " [0, " + std::to_string(hi) + "]";
      return std::nullopt;
    }
    le(x, size);
  }
  return out;
}

std::vector<BootWrite> boot_writes(const EdsFile& f, int& pdo_skipped, std::vector<std::string>& errors) {
  std::vector<BootWrite> out;
  pdo_skipped = 0;
  for (const EdsEntry& e : f.entries) {
    if (!e.parameter_value) continue;
    const std::string where = f.path + ":" + std::to_string(e.parameter_value_line);
    const std::string what = "object " + hex(e.index, 4) + " sub " + std::to_string(e.sub);
    if (e.index >= 0x1400 && e.index <= 0x1BFF) {
      ++pdo_skipped;
      continue;
    }
    if (!e.writable()) {
      errors.push_back(where + ": " + what + " has a ParameterValue but AccessType " +
                       (e.access.empty() ? std::string("(none)") : e.access) + ": it cannot be written");
      continue;
    }
    std::string why;
    if (!encode_value(e.data_type, *e.parameter_value, 1, why)) {
      errors.push_back(where + ": " + what + " ParameterValue: " + why);
      continue;
    }
    out.push_back(BootWrite{e.index, e.sub, e.data_type, *e.parameter_value, where});
  }
  return out;
}

std::vector<std::string> check_for_master(const EdsFile& f, bool heartbeat_consumer, bool node_guarding) {
  enum class Use { kRead, kWrite, kRpdo, kTpdo };
  struct Need {
    std::uint16_t index;
    std::uint8_t sub;
    Use use;
    const char* what;
  };
  static constexpr Need kNeeds[] = {
      {0x1000, 0, Use::kRead, "device type, read at boot"},
      {0x1017, 0, Use::kWrite, "producer heartbeat time, written at boot"},
      {0x1018, 1, Use::kRead, "vendor id, read at boot"},
      {0x1400, 1, Use::kWrite, "RPDO1 COB-ID, written at boot"},
      {0x1400, 2, Use::kWrite, "RPDO1 transmission type, written at boot"},
      {0x1600, 0, Use::kWrite, "RPDO1 mapping count, written at boot"},
      {0x1600, 1, Use::kWrite, "RPDO1 mapping entry 1, written at boot"},
      {0x1600, 2, Use::kWrite, "RPDO1 mapping entry 2, written at boot"},
      {0x1800, 1, Use::kWrite, "TPDO1 COB-ID, written at boot"},
      {0x1800, 2, Use::kWrite, "TPDO1 transmission type, written at boot"},
      {0x1A00, 0, Use::kWrite, "TPDO1 mapping count, written at boot"},
      {0x1A00, 1, Use::kWrite, "TPDO1 mapping entry 1, written at boot"},
      {0x1A00, 2, Use::kWrite, "TPDO1 mapping entry 2, written at boot"},
      {0x1A00, 3, Use::kWrite, "TPDO1 mapping entry 3, written at boot"},
      {0x6040, 0, Use::kRpdo, "controlword, in RPDO1"},
      {0x6041, 0, Use::kTpdo, "statusword, in TPDO1"},
      {0x6060, 0, Use::kWrite, "modes of operation, written at boot (10)"},
      {0x6061, 0, Use::kRead, "modes of operation display, read at boot"},
      {0x6064, 0, Use::kTpdo, "position actual value, in TPDO1"},
      {0x6071, 0, Use::kRpdo, "target torque, in RPDO1"},
      {0x6072, 0, Use::kWrite, "max torque, written at boot"},
      {0x6076, 0, Use::kRead, "motor rated torque, read at boot"},
      {0x6077, 0, Use::kTpdo, "torque actual value, in TPDO1"},
      {0x6502, 0, Use::kRead, "supported drive modes, read at boot"},
  };
  std::vector<std::string> out;
  const auto check = [&](const Need& n) {
    const std::string obj = "object " + hex(n.index, 4) + " sub " + std::to_string(n.sub) + " (" + n.what + ")";
    const EdsEntry* e = f.find(n.index, n.sub);
    if (e == nullptr) {
      out.push_back(f.path + ": " + obj + " is missing");
      return;
    }
    const std::string at = f.path + ":" + std::to_string(e->line) + ": " + obj;
    const bool needs_read = n.use == Use::kRead || n.use == Use::kTpdo;
    if (needs_read && !e->readable()) out.push_back(at + " is not readable (AccessType " + e->access + ")");
    if (!needs_read && !e->writable()) out.push_back(at + " is not writable (AccessType " + e->access + ")");
    if ((n.use == Use::kRpdo || n.use == Use::kTpdo) && !e->pdo_mapping) out.push_back(at + " cannot be mapped into a PDO (PDOMapping 0)");
  };
  for (const Need& n : kNeeds) check(n);
  if (heartbeat_consumer) check(Need{0x1016, 1, Use::kWrite, "consumer heartbeat time, written at boot for drive_watches_master = \"heartbeat\""});
  if (node_guarding) {
    check(Need{0x100C, 0, Use::kWrite, "guard time, written at boot for drive_watches_master = \"node-guarding\""});
    check(Need{0x100D, 0, Use::kWrite, "life time factor, written at boot for drive_watches_master = \"node-guarding\""});
  }
  return out;
}

}  // namespace stewart::canopen

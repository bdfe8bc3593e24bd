#include "stewart/common/injection.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <vector>

namespace stewart::injection {

namespace {

bool parse_number(const std::string& s, double& out) {
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, out);
  return r.ec == std::errc() && r.ptr == end && std::isfinite(out);
}

bool parse_whole(const std::string& s, unsigned long& out) {
  if (s.empty() || s[0] == '-' || s[0] == '+') return false;
  char* end = nullptr;
  out = std::strtoul(s.c_str(), &end, 0);  // 0x2310 or 8976
  return end == s.c_str() + s.size();
}

bool read_arg(const ArgSpec& a, const std::string& text, double& out) {
  double v = 0.0;
  if (a.type == ArgSpec::Type::kWhole) {
    unsigned long n = 0;
    if (!parse_whole(text, n)) return false;
    v = static_cast<double>(n);
  } else if (!parse_number(text, v)) {
    return false;
  }
  if (a.lo_open ? !(v > a.lo) : !(v >= a.lo)) return false;
  if (!(v <= a.hi) || (a.nonzero && v == 0.0)) return false;
  out = v;
  return true;
}

}  // namespace

std::string kind_names(std::span<const KindSpec> kinds) {
  std::string s;
  for (const KindSpec& k : kinds) s += (s.empty() ? "" : ", ") + std::string(k.name);
  return s;
}

std::string usage(const KindSpec& k) {
  std::string s = std::string(k.name) + "@SECONDS";
  if (k.legs != KindSpec::Legs::kNone) s += "[:LEG]";
  if (k.arg.type != ArgSpec::Type::kNone) s += std::string("[:") + k.arg.name + "]";
  if (k.flag != nullptr) s += std::string("[:") + k.flag + "]";
  if (k.legs == KindSpec::Legs::kNone) s += k.arg.type == ArgSpec::Type::kNone ? ", no leg or argument" : ", no leg";
  else if (k.arg.type == ArgSpec::Type::kNone) s += ", no argument";
  return s;
}

bool parse(std::string_view text, std::span<const KindSpec> kinds, Parsed& out, std::string& why) {
  const auto at = text.find('@');
  if (at == std::string_view::npos) {
    why = "expected KIND@SECONDS[:LEG][:ARG]";
    return false;
  }
  const std::string_view name = text.substr(0, at);
  const KindSpec* kind = nullptr;
  for (const KindSpec& k : kinds)
    if (name == k.name) kind = &k;
  if (kind == nullptr) {
    why = "unknown kind '" + std::string(name) + "' (accepted: " + kind_names(kinds) + ")";
    return false;
  }
  std::vector<std::string> parts;
  const std::string_view rest = text.substr(at + 1);
  for (std::size_t pos = 0;;) {
    const auto colon = rest.find(':', pos);
    parts.emplace_back(rest.substr(pos, colon == std::string_view::npos ? std::string_view::npos : colon - pos));
    if (colon == std::string_view::npos) break;
    pos = colon + 1;
  }
  Parsed p;
  p.id = kind->id;
  if (!parse_number(parts[0], p.at) || p.at < 0.0) {
    why = "time '" + parts[0] + "' is not a number of seconds >= 0";
    return false;
  }
  const bool has_leg = kind->legs != KindSpec::Legs::kNone;
  const bool has_arg = kind->arg.type != ArgSpec::Type::kNone;
  const std::size_t max_parts = 1 + (has_leg ? 1 : 0) + (has_arg ? 1 : 0) + (kind->flag != nullptr ? 1 : 0);
  if (parts.size() > max_parts) {
    why = "too many fields for " + std::string(kind->name) + " (" + usage(*kind) + ")";
    return false;
  }
  const bool all = kind->legs == KindSpec::Legs::kOneOrAll;
  p.leg = all ? -1 : 0;
  std::size_t next = 1;
  if (has_leg && parts.size() > next) {
    const std::string& leg = parts[next++];
    unsigned long n = 0;
    if (!(all && leg == "all")) {
      if (!parse_whole(leg, n) || n < 1 || n > 6) {
        why = "leg '" + leg + (all ? "' must be 1..6 or all" : "' must be 1..6");
        return false;
      }
      p.leg = static_cast<int>(n) - 1;
    }
  }
  p.arg = kind->arg.fallback;
  if (has_arg && parts.size() > next) {
    const std::string& arg = parts[next++];
    if (!read_arg(kind->arg, arg, p.arg)) {
      why = std::string(kind->arg.what) + " '" + arg + "' " + kind->arg.accepted;
      return false;
    }
  }
  if (kind->flag != nullptr && parts.size() > next) {
    const std::string& flag = parts[next];
    if (flag != kind->flag) {
      why = "'" + flag + "': the only flag after the " + std::string(kind->arg.what) + " is '" + kind->flag + "'";
      return false;
    }
    p.flag = true;
  }
  out = p;
  return true;
}

}  // namespace stewart::injection

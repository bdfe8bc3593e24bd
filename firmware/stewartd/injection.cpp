// stewartd --inject (see injection.hpp).
#include "injection.hpp"

#include <signal.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdlib>

namespace stewartd {

namespace {

struct KindName {
  const char* name;
  Injection::Kind kind;
};
constexpr KindName kKinds[] = {
    {"drive-fault", Injection::Kind::kDriveFault}, {"disable", Injection::Kind::kDisable}, {"freeze", Injection::Kind::kFreeze},
    {"delay", Injection::Kind::kDelay},            {"nan", Injection::Kind::kNan},         {"glitch", Injection::Kind::kGlitch},
    {"seize", Injection::Kind::kSeize},            {"gain", Injection::Kind::kGain},
    {"stall", Injection::Kind::kStall},            {"overruns", Injection::Kind::kOverruns}, {"stop", Injection::Kind::kStop},
    {"sigterm", Injection::Kind::kSigterm}};

bool parse_number(const std::string& s, double& out) {
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, out);
  return r.ec == std::errc() && r.ptr == end && std::isfinite(out);
}

bool parse_unsigned(const std::string& s, unsigned long& out) {
  if (s.empty() || s[0] == '-' || s[0] == '+') return false;
  char* end = nullptr;
  out = std::strtoul(s.c_str(), &end, 0);  // 0x2310 or 8976
  return end == s.c_str() + s.size();
}

std::string accepted_kinds() {
  std::string s;
  for (const KindName& k : kKinds) {
    if (!s.empty()) s += ", ";
    s += k.name;
  }
  return s;
}

}  // namespace

bool is_leg_kind(Injection::Kind k) noexcept {
  switch (k) {
    case Injection::Kind::kStall:
    case Injection::Kind::kOverruns:
    case Injection::Kind::kStop:
    case Injection::Kind::kSigterm:
      return false;
    default:
      return true;
  }
}

const char* to_string(Injection::Kind k) noexcept {
  for (const KindName& n : kKinds)
    if (n.kind == k) return n.name;
  return "?";
}

bool parse_injection(const std::string& text, Injection& out, std::string& why) {
  const auto at = text.find('@');
  if (at == std::string::npos) {
    why = "expected KIND@SECONDS[:LEG[:ARG]] (leg kinds) or KIND@SECONDS[:ARG]";
    return false;
  }
  const std::string kind = text.substr(0, at);
  bool known = false;
  for (const KindName& k : kKinds)
    if (kind == k.name) {
      out.kind = k.kind;
      known = true;
    }
  if (!known) {
    why = "unknown kind '" + kind + "' (accepted: " + accepted_kinds() + ")";
    return false;
  }
  std::vector<std::string> parts;
  const std::string rest = text.substr(at + 1);
  for (std::size_t pos = 0;;) {
    const auto colon = rest.find(':', pos);
    parts.push_back(rest.substr(pos, colon == std::string::npos ? std::string::npos : colon - pos));
    if (colon == std::string::npos) break;
    pos = colon + 1;
  }
  if (!parse_number(parts[0], out.at) || out.at < 0.0) {
    why = "time '" + parts[0] + "' is not a number of seconds >= 0";
    return false;
  }
  const bool leg_kind = is_leg_kind(out.kind);
  const std::size_t max_parts = leg_kind ? 3 : 2;
  const bool takes_arg = out.kind != Injection::Kind::kDisable && out.kind != Injection::Kind::kNan &&
                         out.kind != Injection::Kind::kSeize && out.kind != Injection::Kind::kStop &&
                         out.kind != Injection::Kind::kSigterm;
  if (parts.size() > (takes_arg ? max_parts : max_parts - 1)) {
    why = std::string("too many fields for ") + to_string(out.kind) +
          (leg_kind ? (takes_arg ? " (KIND@SECONDS[:LEG[:ARG]])" : " (KIND@SECONDS[:LEG])")
                    : (takes_arg ? " (KIND@SECONDS[:ARG], no leg)" : " (KIND@SECONDS, no leg or argument)"));
    return false;
  }
  // gain acts on every leg unless one is named; the other leg kinds on leg 1.
  const bool all_legs = out.kind == Injection::Kind::kGain;
  out.leg = all_legs ? -1 : 0;
  if (leg_kind && parts.size() >= 2 && !(all_legs && parts[1] == "all")) {
    unsigned long leg = 0;
    if (!parse_unsigned(parts[1], leg) || leg < 1 || leg > 6) {
      why = "leg '" + parts[1] + (all_legs ? "' must be 1..6 or all" : "' must be 1..6");
      return false;
    }
    out.leg = static_cast<int>(leg) - 1;
  }
  const std::size_t arg_at = leg_kind ? 2 : 1;
  const bool has_arg = parts.size() > arg_at;
  const std::string arg = has_arg ? parts[arg_at] : std::string();
  switch (out.kind) {
    case Injection::Kind::kDriveFault: {
      out.arg = 0x2310;
      unsigned long code = 0;
      if (has_arg) {
        if (!parse_unsigned(arg, code) || code < 1 || code > 0xFFFF) {
          why = "error code '" + arg + "' must be 0x0001..0xFFFF";
          return false;
        }
        out.arg = static_cast<double>(code);
      }
      break;
    }
    case Injection::Kind::kFreeze:
      out.arg = 0.0;
      if (has_arg && (!parse_number(arg, out.arg) || out.arg <= 0.0)) {
        why = "freeze duration '" + arg + "' must be seconds > 0 (leave it out: frozen for good)";
        return false;
      }
      break;
    case Injection::Kind::kDelay: {
      out.arg = 2;
      unsigned long n = 0;
      if (has_arg) {
        if (!parse_unsigned(arg, n) || n < 1 || n > static_cast<unsigned long>(stewart::sim::SensorConfig::kMaxLatency)) {
          why = "delay '" + arg + "' must be a whole number of control cycles in 1.." + std::to_string(stewart::sim::SensorConfig::kMaxLatency);
          return false;
        }
        out.arg = static_cast<double>(n);
      }
      break;
    }
    case Injection::Kind::kGlitch:
      out.arg = 0.02;
      if (has_arg && (!parse_number(arg, out.arg) || out.arg == 0.0 || std::abs(out.arg) > 10.0)) {
        why = "glitch '" + arg + "' must be metres, non-zero, |x| <= 10";
        return false;
      }
      break;
    case Injection::Kind::kGain:
      out.arg = Injection::kDefaultGain;
      if (has_arg && (!parse_number(arg, out.arg) || out.arg <= 0.0 || out.arg > Injection::kMaxGain)) {
        why = "gain factor '" + arg + "' must be a number in (0, 100] (the drive applies it to the commanded force; default 8)";
        return false;
      }
      break;
    case Injection::Kind::kStall:
      out.arg = 0.05;
      if (has_arg && (!parse_number(arg, out.arg) || out.arg <= 0.0 || out.arg > 60.0)) {
        why = "stall '" + arg + "' must be seconds in (0, 60]";
        return false;
      }
      break;
    case Injection::Kind::kOverruns: {
      out.arg = 5;
      unsigned long n = 0;
      if (has_arg) {
        if (!parse_unsigned(arg, n) || n < 1 || n > 100000) {
          why = "overruns '" + arg + "' must be a whole number of cycles in 1..100000";
          return false;
        }
        out.arg = static_cast<double>(n);
      }
      break;
    }
    default:
      out.arg = 0.0;
      break;
  }
  out.phase = 0;
  out.remaining = 0;
  return true;
}

void Injector::on_cycle(double t, stewart::sim::SimActuators* drives, stewart::runtime::StallableClock& clock, stewart::runtime::Runtime& rt) noexcept {
  for (Injection& inj : injections_) {
    if (inj.phase == 2 || t < inj.at) continue;
    if (is_leg_kind(inj.kind) && drives == nullptr) {
      inj.phase = 2;  // refused at start for the CAN backend; never reached
      continue;
    }
    const bool first = inj.phase == 0;
    inj.phase = 2;
    switch (inj.kind) {
      case Injection::Kind::kDriveFault: drives->inject_drive_fault(inj.leg, static_cast<std::uint16_t>(inj.arg)); break;
      case Injection::Kind::kDisable: drives->drop_enable(inj.leg); break;
      case Injection::Kind::kFreeze:
        if (first) drives->freeze_feedback(inj.leg, true);
        if (inj.arg > 0.0 && t < inj.at + inj.arg) {
          inj.phase = 1;
        } else if (inj.arg > 0.0) {
          drives->freeze_feedback(inj.leg, false);
        }
        break;
      case Injection::Kind::kDelay: drives->delay_feedback(inj.leg, static_cast<int>(inj.arg)); break;
      case Injection::Kind::kNan: drives->report_nan(inj.leg, true); break;
      case Injection::Kind::kGlitch: drives->glitch_position(inj.leg, inj.arg); break;
      case Injection::Kind::kSeize: drives->seize(inj.leg); break;
      case Injection::Kind::kGain: drives->scale_force(inj.leg, inj.arg); break;
      case Injection::Kind::kStall: clock.stall(static_cast<std::int64_t>(std::llround(inj.arg * 1e9))); break;
      case Injection::Kind::kOverruns:
        if (first) inj.remaining = static_cast<int>(inj.arg);
        clock.stall(static_cast<std::int64_t>(std::llround(1.5 * period_ * 1e9)));
        if (--inj.remaining > 0) inj.phase = 1;
        break;
      case Injection::Kind::kStop: rt.post(stewart::runtime::OperatorCommand::kStop); break;
      case Injection::Kind::kSigterm: ::kill(::getpid(), SIGTERM); break;
    }
  }
}

}  // namespace stewartd

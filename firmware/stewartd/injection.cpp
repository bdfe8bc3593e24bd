// stewartd --inject (see injection.hpp).
#include "injection.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "stewart/common/injection.hpp"

namespace stewartd {

namespace {

using stewart::injection::ArgSpec;
using stewart::injection::KindSpec;
using K = Injection::Kind;
constexpr ArgSpec kNoArg{};
constexpr int id(K k) { return static_cast<int>(k); }

// The kinds of --inject in the common grammar (stewart/common/injection.hpp).
const KindSpec kKinds[] = {
    {"drive-fault", id(K::kDriveFault), KindSpec::Legs::kOne,
     {ArgSpec::Type::kWhole, "CODE", 0x2310, 1, 0xFFFF, false, false, "error code", "must be 0x0001..0xFFFF"}},
    {"disable", id(K::kDisable), KindSpec::Legs::kOne, kNoArg},
    {"freeze", id(K::kFreeze), KindSpec::Legs::kOne,
     {ArgSpec::Type::kNumber, "SECONDS", 0.0, 0.0, 1e300, true, false, "freeze duration",
      "must be seconds > 0 (leave it out: frozen for good)"}},
    {"delay", id(K::kDelay), KindSpec::Legs::kOne,
     {ArgSpec::Type::kWhole, "CYCLES", 2, 1, stewart::sim::SensorConfig::kMaxLatency, false, false, "delay",
      "must be a whole number of control cycles in 1..16"}},
    {"nan", id(K::kNan), KindSpec::Legs::kOne, kNoArg},
    {"glitch", id(K::kGlitch), KindSpec::Legs::kOne,
     {ArgSpec::Type::kNumber, "METRES", 0.02, -10.0, 10.0, false, true, "glitch", "must be metres, non-zero, |x| <= 10"}},
    {"seize", id(K::kSeize), KindSpec::Legs::kOne, kNoArg},
    {"brake-slip", id(K::kBrakeSlip), KindSpec::Legs::kOne,
     {ArgSpec::Type::kNumber, "FACTOR", 0.05, 0.0, 1.0, false, false, "brake factor", "must be a number in [0, 1] (of the brake's capacity)"}},
    {"drift", id(K::kDrift), KindSpec::Legs::kOne,
     {ArgSpec::Type::kNumber, "METRES_PER_SECOND", 0.2, -10.0, 10.0, false, true, "drift rate",
      "must be m/s, non-zero, |x| <= 10"}},
    {"gain", id(K::kGain), KindSpec::Legs::kOneOrAll,
     {ArgSpec::Type::kNumber, "FACTOR", Injection::kDefaultGain, 0.0, Injection::kMaxGain, true, false, "gain factor",
      "must be a number in (0, 100] (the drive applies it to the commanded force; default 8)"}},
    {"stall", id(K::kStall), KindSpec::Legs::kNone,
     {ArgSpec::Type::kNumber, "SECONDS", 0.05, 0.0, 60.0, true, false, "stall", "must be seconds in (0, 60]"}},
    {"overruns", id(K::kOverruns), KindSpec::Legs::kNone,
     {ArgSpec::Type::kWhole, "COUNT", 5, 1, 100000, false, false, "overruns", "must be a whole number of cycles in 1..100000"}},
    {"stop", id(K::kStop), KindSpec::Legs::kNone, kNoArg},
    {"input-open", id(K::kInputOpen), KindSpec::Legs::kNone,
     {ArgSpec::Type::kWhole, "INPUT", 1, 1, 32, false, false, "input", "must be a [safety] input's number, 1..32"}},
    {"input-close", id(K::kInputClose), KindSpec::Legs::kNone,
     {ArgSpec::Type::kWhole, "INPUT", 1, 1, 32, false, false, "input", "must be a [safety] input's number, 1..32"}},
    {"input-silent", id(K::kInputSilent), KindSpec::Legs::kNone,
     {ArgSpec::Type::kWhole, "INPUT", 1, 1, 32, false, false, "input", "must be a [safety] input's number, 1..32"}},
    {"sigterm", id(K::kSigterm), KindSpec::Legs::kNone, kNoArg},
    {"undervoltage", id(K::kUndervoltage), KindSpec::Legs::kOneOrAll, kNoArg},
};
static_assert(stewart::sim::SensorConfig::kMaxLatency == 16, "the delay message names 1..16");

}  // namespace

bool is_leg_kind(Injection::Kind k) noexcept {
  for (const KindSpec& s : kKinds)
    if (s.id == id(k)) return s.legs != KindSpec::Legs::kNone;
  return false;
}

const char* to_string(Injection::Kind k) noexcept {
  for (const KindSpec& s : kKinds)
    if (s.id == id(k)) return s.name;
  return "?";
}

bool parse_injection(const std::string& text, Injection& out, std::string& why) {
  stewart::injection::Parsed p;
  if (!stewart::injection::parse(text, kKinds, p, why)) return false;
  out.kind = static_cast<Injection::Kind>(p.id);
  out.at = p.at;
  out.leg = p.leg;
  out.arg = p.arg;
  out.phase = 0;
  out.remaining = 0;
  return true;
}

int Injector::max_input() const noexcept {
  int n = 0;
  for (const Injection& inj : injections_)
    if (inj.kind == Injection::Kind::kInputOpen || inj.kind == Injection::Kind::kInputClose || inj.kind == Injection::Kind::kInputSilent)
      n = std::max(n, static_cast<int>(inj.arg));
  return n;
}

void Injector::apply_initial(stewart::sim::SimActuators& drives) noexcept {
  for (Injection& inj : injections_) {
    if (inj.at > 0.0 || !is_leg_kind(inj.kind)) continue;
    if (inj.kind == Injection::Kind::kBrakeSlip) {
      drives.weaken_brake(inj.leg, inj.arg);
      inj.phase = 2;
    }
  }
}

void Injector::apply_initial() noexcept {
  for (Injection& inj : injections_) {
    const bool input = inj.kind == Injection::Kind::kInputOpen || inj.kind == Injection::Kind::kInputClose ||
                       inj.kind == Injection::Kind::kInputSilent;
    const int i = static_cast<int>(inj.arg) - 1;
    if (!input || inj.at > 0.0 || io_ == nullptr || i < 0 || i >= static_cast<int>(healthy_.size())) continue;
    inj.phase = 2;
    if (inj.kind == Injection::Kind::kInputSilent)
      io_->silence(i, true);
    else
      io_->set_input(i, inj.kind == Injection::Kind::kInputClose ? healthy_[static_cast<std::size_t>(i)]
                                                                  : !healthy_[static_cast<std::size_t>(i)]);
  }
}

bool Injector::needs_clock() const noexcept {
  for (const Injection& inj : injections_)
    if (inj.kind == Injection::Kind::kStall || inj.kind == Injection::Kind::kOverruns) return true;
  return false;
}

void Injector::on_cycle(double t, stewart::sim::SimActuators* drives, stewart::runtime::StallableClock* clock, stewart::runtime::Runtime& rt) noexcept {
  for (Injection& inj : injections_) {
    if (inj.phase == 2 || t < inj.at) continue;
    if ((inj.kind == Injection::Kind::kStall || inj.kind == Injection::Kind::kOverruns) && clock == nullptr) {
      inj.phase = 2;  // needs_clock() was not asked; never reached from stewartd
      continue;
    }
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
      case Injection::Kind::kDrift: drives->drift_position(inj.leg, inj.arg); break;
      case Injection::Kind::kBrakeSlip: drives->weaken_brake(inj.leg, inj.arg); break;
      case Injection::Kind::kSeize: drives->seize(inj.leg); break;
      case Injection::Kind::kGain: drives->scale_force(inj.leg, inj.arg); break;
      case Injection::Kind::kUndervoltage: drives->warn_undervoltage(inj.leg); break;
      case Injection::Kind::kStall: clock->stall(static_cast<std::int64_t>(std::llround(inj.arg * 1e9))); break;
      case Injection::Kind::kOverruns:
        if (first) inj.remaining = static_cast<int>(inj.arg);
        clock->stall(static_cast<std::int64_t>(std::llround(1.5 * period_ * 1e9)));
        if (--inj.remaining > 0) inj.phase = 1;
        break;
      case Injection::Kind::kStop: rt.post(stewart::runtime::OperatorCommand::kStop); break;
      case Injection::Kind::kInputOpen:
      case Injection::Kind::kInputClose:
      case Injection::Kind::kInputSilent: {
        const int i = static_cast<int>(inj.arg) - 1;
        if (io_ == nullptr || i < 0 || i >= static_cast<int>(healthy_.size())) break;
        if (inj.kind == Injection::Kind::kInputSilent) {
          io_->silence(i, true);
        } else {
          const bool healthy = healthy_[static_cast<std::size_t>(i)];
          io_->silence(i, false);
          io_->set_input(i, inj.kind == Injection::Kind::kInputClose ? healthy : !healthy);
        }
        break;
      }
      case Injection::Kind::kSigterm: ::kill(::getpid(), SIGTERM); break;
    }
  }
}

}  // namespace stewartd

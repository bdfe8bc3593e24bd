// stewartd --inject: every kind parses with its defaults and arguments, and
// every malformed text is refused with the field and what is accepted.
#include "injection.hpp"

#include <gtest/gtest.h>

namespace stewartd {
namespace {

using Kind = Injection::Kind;

Injection parsed(const std::string& text) {
  Injection inj;
  std::string why;
  EXPECT_TRUE(parse_injection(text, inj, why)) << text << ": " << why;
  return inj;
}

std::string refused(const std::string& text) {
  Injection inj;
  std::string why;
  EXPECT_FALSE(parse_injection(text, inj, why)) << text;
  return why;
}

TEST(Injection, EveryKindWithItsDefaultsAndArguments) {
  Injection i = parsed("drive-fault@2.5:3");
  EXPECT_EQ(i.kind, Kind::kDriveFault);
  EXPECT_DOUBLE_EQ(i.at, 2.5);
  EXPECT_EQ(i.leg, 2);
  EXPECT_DOUBLE_EQ(i.arg, 0x2310);
  EXPECT_DOUBLE_EQ(parsed("drive-fault@1:1:0x7121").arg, 0x7121);
  EXPECT_EQ(parsed("disable@1").leg, 0);
  EXPECT_DOUBLE_EQ(parsed("freeze@1:2").arg, 0.0);  // for good
  EXPECT_DOUBLE_EQ(parsed("freeze@1:2:0.003").arg, 0.003);
  EXPECT_DOUBLE_EQ(parsed("delay@1:6").arg, 2);
  EXPECT_DOUBLE_EQ(parsed("delay@1:6:16").arg, 16);
  EXPECT_EQ(parsed("nan@12:4").kind, Kind::kNan);
  EXPECT_DOUBLE_EQ(parsed("glitch@1:5").arg, 0.02);
  EXPECT_DOUBLE_EQ(parsed("glitch@1:5:-0.1").arg, -0.1);
  EXPECT_DOUBLE_EQ(parsed("stall@3").arg, 0.05);
  EXPECT_DOUBLE_EQ(parsed("stall@3:0.2").arg, 0.2);
  EXPECT_DOUBLE_EQ(parsed("overruns@3").arg, 5);
  EXPECT_DOUBLE_EQ(parsed("overruns@3:2").arg, 2);
  EXPECT_EQ(parsed("stop@1").kind, Kind::kStop);
  EXPECT_EQ(parsed("sigterm@0").kind, Kind::kSigterm);
  Injection seize = parsed("seize@3:4");
  EXPECT_EQ(seize.kind, Kind::kSeize);
  EXPECT_EQ(seize.leg, 3);
  EXPECT_EQ(parsed("seize@3").leg, 0);
  Injection gain = parsed("gain@2");
  EXPECT_EQ(gain.kind, Kind::kGain);
  EXPECT_EQ(gain.leg, -1);  // every leg
  EXPECT_DOUBLE_EQ(gain.arg, 8.0);
  EXPECT_EQ(parsed("gain@2:3").leg, 2);
  EXPECT_DOUBLE_EQ(parsed("gain@2:3").arg, 8.0);
  EXPECT_EQ(parsed("gain@2:all:4.5").leg, -1);
  EXPECT_DOUBLE_EQ(parsed("gain@2:all:4.5").arg, 4.5);
  EXPECT_DOUBLE_EQ(parsed("gain@2:6:0.5").arg, 0.5);
  EXPECT_TRUE(is_leg_kind(Kind::kSeize));
  EXPECT_TRUE(is_leg_kind(Kind::kGain));
  EXPECT_TRUE(is_leg_kind(Kind::kGlitch));
  EXPECT_FALSE(is_leg_kind(Kind::kOverruns));
}

TEST(Injection, MalformedTextIsRefusedPrecisely) {
  EXPECT_EQ(refused("stall"), "expected KIND@SECONDS[:LEG][:ARG]");
  EXPECT_EQ(refused("melt@1"),
            "unknown kind 'melt' (accepted: drive-fault, disable, freeze, delay, nan, glitch, seize, brake-slip, drift, gain, stall, "
            "overruns, stop, input-open, input-close, input-silent, sigterm, undervoltage)");
  EXPECT_EQ(refused("stop@1x"), "time '1x' is not a number of seconds >= 0");
  EXPECT_EQ(refused("stop@-1"), "time '-1' is not a number of seconds >= 0");
  EXPECT_EQ(refused("nan@1:7"), "leg '7' must be 1..6");
  EXPECT_EQ(refused("nan@1:1:2"), "too many fields for nan (nan@SECONDS[:LEG], no argument)");
  EXPECT_EQ(refused("stall@1:2:3"), "too many fields for stall (stall@SECONDS[:SECONDS], no leg)");
  EXPECT_EQ(refused("sigterm@1:2"), "too many fields for sigterm (sigterm@SECONDS, no leg or argument)");
  EXPECT_EQ(refused("drive-fault@1:1:0"), "error code '0' must be 0x0001..0xFFFF");
  EXPECT_EQ(refused("delay@1:1:17"), "delay '17' must be a whole number of control cycles in 1..16");
  EXPECT_EQ(refused("freeze@1:1:0"), "freeze duration '0' must be seconds > 0 (leave it out: frozen for good)");
  EXPECT_EQ(refused("glitch@1:1:0"), "glitch '0' must be metres, non-zero, |x| <= 10");
  EXPECT_EQ(refused("stall@1:nan"), "stall 'nan' must be seconds in (0, 60]");
  EXPECT_EQ(refused("overruns@1:0"), "overruns '0' must be a whole number of cycles in 1..100000");
  EXPECT_EQ(refused("seize@1:1:2"), "too many fields for seize (seize@SECONDS[:LEG], no argument)");
  EXPECT_EQ(refused("seize@1:all"), "leg 'all' must be 1..6");
  EXPECT_EQ(refused("gain@1:7"), "leg '7' must be 1..6 or all");
  EXPECT_EQ(refused("gain@1:2:3:4"), "too many fields for gain (gain@SECONDS[:LEG][:FACTOR])");
  const std::string factor = "must be a number in (0, 100] (the drive applies it to the commanded force; default 8)";
  EXPECT_EQ(refused("gain@1:all:0"), "gain factor '0' " + factor);
  EXPECT_EQ(refused("gain@1:2:101"), "gain factor '101' " + factor);
  EXPECT_EQ(refused("gain@1:2:x"), "gain factor 'x' " + factor);
  EXPECT_EQ(refused("gain@1:2:"), "gain factor '' " + factor);
}

}  // namespace
}  // namespace stewartd

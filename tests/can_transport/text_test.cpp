// Frames as text: cansend syntax in and out, candump -L lines, bus labels.
#include <gtest/gtest.h>

#include "stewart/can/text.hpp"

namespace stewart::can {
namespace {

Frame parse(const std::string& s) {
  Frame f;
  std::string error;
  EXPECT_TRUE(parse_frame(s, f, error)) << s << ": " << error;
  return f;
}

std::string parse_error(const std::string& s) {
  Frame f;
  std::string error;
  EXPECT_FALSE(parse_frame(s, f, error)) << s;
  return error;
}

TEST(CanText, ParsesCansendSyntax) {
  EXPECT_EQ(parse("123#DEADBEEF"), Frame::make(0x123, {0xDE, 0xAD, 0xBE, 0xEF}));
  EXPECT_EQ(parse("7ff#"), Frame::make(0x7FF, {}));
  EXPECT_EQ(parse("001#de.ad.be.ef.00.11.22.33"), Frame::make(0x001, {0xDE, 0xAD, 0xBE, 0xEF, 0, 0x11, 0x22, 0x33}));
  Frame ext = parse("1ABCDEF0#01");
  EXPECT_EQ(ext.id, 0x1ABCDEF0u);
  EXPECT_EQ(ext.flags, Frame::kExtended);
  Frame rtr = parse("123#R");
  EXPECT_TRUE(rtr.is_rtr());
  EXPECT_EQ(rtr.len, 0);
  EXPECT_EQ(parse("123#R4").len, 4);
}

TEST(CanText, RefusesWithAPreciseMessage) {
  EXPECT_NE(parse_error("123DEAD").find("no '#'"), std::string::npos);
  EXPECT_NE(parse_error("12#00").find("3 hex digits (11-bit) or 8 (29-bit)"), std::string::npos);
  EXPECT_NE(parse_error("800#00").find("at most 7FF"), std::string::npos);
  EXPECT_NE(parse_error("12G#00").find("'G' in the id"), std::string::npos);
  EXPECT_NE(parse_error("20000040#00").find("stewart-can error"), std::string::npos);
  EXPECT_NE(parse_error("123#ABC").find("whole bytes"), std::string::npos);
  EXPECT_NE(parse_error("123#000102030405060708").find("more than 8"), std::string::npos);
  EXPECT_NE(parse_error("123##1").find("CAN FD"), std::string::npos);
  EXPECT_NE(parse_error("123#R9").find("0..8"), std::string::npos);
}

TEST(CanText, FormatsAsCandumpDoes) {
  EXPECT_EQ(format_frame(Frame::make(0x123, {0xDE, 0xAD, 0xBE, 0xEF})), "123#DEADBEEF");
  EXPECT_EQ(format_frame(Frame::make(0x5, {})), "005#");
  Frame ext = Frame::make(0x1ABCDEF0, {0x01});
  ext.flags = Frame::kExtended;
  EXPECT_EQ(format_frame(ext), "1ABCDEF0#01");
  Frame rtr;
  rtr.id = 0x123;
  rtr.flags = Frame::kRtr;
  EXPECT_EQ(format_frame(rtr), "123#R");
  rtr.len = 3;
  EXPECT_EQ(format_frame(rtr), "123#R3");
  Frame bus_off;
  bus_off.id = err::kBusOff;
  bus_off.len = 8;
  bus_off.flags = Frame::kError;
  EXPECT_EQ(format_frame(bus_off), "20000040#0000000000000000");
  EXPECT_EQ(format_candump(Frame::make(0x123, {0xDE, 0xAD, 0xBE, 0xEF}), "vcan0", 1436509052'249713'000),
            "(1436509052.249713) vcan0 123#DEADBEEF");
  EXPECT_EQ(format_candump(Frame::make(0x1, {}), "bus0", 5'000'001'000), "(0000000005.000001) bus0 001#");
  for (const char* s : {"123#DEADBEEF", "1ABCDEF0#0102", "7FF#R8", "000#"}) EXPECT_EQ(format_frame(parse(s)), s);
}

TEST(CanText, BusLabels) {
  EXPECT_EQ(bus_label("socketcan:vcan0"), "vcan0");
  EXPECT_EQ(bus_label("can1"), "can1");
  EXPECT_EQ(bus_label("udp:/run/stewart/bus0"), "bus0");
  EXPECT_EQ(bus_label("udp:/tmp/x/bus1/"), "bus1");
  EXPECT_EQ(bus_label("udp:bus2"), "bus2");
}

}  // namespace
}  // namespace stewart::can

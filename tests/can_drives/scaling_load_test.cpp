// Force <-> torque and counts <-> metres; the bus-load figures and refusals.
#include <gtest/gtest.h>

#include <cmath>

#include "stewart/canopen/canopen.hpp"
#include "stewart/canopen/scaling.hpp"
#include "stewart/drives/bus_load.hpp"
#include "stewart/drives/can_actuators.hpp"

namespace stewart::drives {
namespace {

TEST(Scaling, ForceRoundTripsWithinOneLsb) {
  canopen::DriveScaling s;  // 10 mm lead, 0.9, 10 N m: 5.655 N per 0.1 %
  EXPECT_NEAR(s.newtons_per_permille(), 2 * M_PI * 0.9 / 0.01 * 0.01, 1e-12);
  for (double f = -16000; f <= 16000; f += 137.3) {
    const std::int16_t p = s.force_to_permille(f);
    EXPECT_LE(std::abs(s.permille_to_force(p) - f), 0.5 * s.newtons_per_permille() + 1e-9) << f;
  }
  EXPECT_EQ(s.force_to_permille(1e9), 3000);
  EXPECT_EQ(s.force_to_permille(-1e9), -3000);
  EXPECT_EQ(s.force_to_permille(NAN), 0);
  EXPECT_EQ(s.force_to_permille(INFINITY), 0);
}

TEST(Scaling, CountsToMetresBothWays) {
  canopen::DriveScaling s;
  s.zero_offset = 3.1;
  EXPECT_DOUBLE_EQ(s.counts_to_metres(0), 3.1);
  EXPECT_DOUBLE_EQ(s.counts_to_metres(13107200), 4.1);
  EXPECT_DOUBLE_EQ(s.counts_to_metres(-131072), 3.09);
  EXPECT_EQ(s.metres_to_counts(3.6), 6553600);
  for (double m = 3.0; m < 4.7; m += 0.0123) EXPECT_NEAR(s.counts_to_metres(s.metres_to_counts(m)), m, 0.5 / 13107200 + 1e-12);
  EXPECT_DOUBLE_EQ(s.count_rate_to_mps(13107200.0), 1.0);
}

BusTraffic six(int drives) {
  BusTraffic t;
  t.drives = drives;
  return t;  // RPDO 4 bytes, one 8-byte TPDO, heartbeats 20 ms
}

TEST(BusLoad, SixDrivesOnOneBusAt1kHzAreRefusedWithTheFigures) {
  const BusLoad l = bus_load(six(6), 1000, 1e6);
  // SYNC 55 + 6 x 95 + 6 x 135 = 1435 bits worst, + heartbeats (6/20 + 1/20 per ms) x 65.
  EXPECT_NEAR(l.bits_worst, 1435 + 0.35 * 65, 1e-9);
  EXPECT_NEAR(l.load_worst, 1.458, 0.001);
  EXPECT_NEAR(l.bits_nominal, 47 + 6 * 79 + 6 * 111 + 0.35 * 55, 1e-9);
  const std::string why = check_bus_load("can0", six(6), 1000, 1e6, 0.8, 6);
  EXPECT_EQ(why,
            "bus can0: 6 drives at 1000 Hz need 1.46 ms of 1.00 ms per cycle worst case (146 %, limit 80 %): use 2 ms, "
            "or split the legs over two buses");
}

TEST(BusLoad, TwoMillisecondsOrTwoBusesFit) {
  const BusLoad at500 = bus_load(six(6), 500, 1e6);
  EXPECT_NEAR(at500.load_worst, (1435 + 0.7 * 65) / 2000.0, 1e-9);  // 74 %
  EXPECT_EQ(check_bus_load("can0", six(6), 500, 1e6, 0.8, 6), "");
  const BusLoad split = bus_load(six(3), 1000, 1e6);
  EXPECT_NEAR(split.load_worst, 0.745 + 0.2 * 0.065, 0.002);  // ~76 %
  EXPECT_EQ(check_bus_load("vcan0", six(3), 1000, 1e6, 0.8, 6), "");
}

TEST(BusLoad, VelocityPdoCostsAFramePerDrive) {
  BusTraffic t = six(3);
  t.tpdo_bytes = {8, 4};
  const std::string why = check_bus_load("vcan0", t, 1000, 1e6, 0.8, 6);
  EXPECT_NE(why.find("3 drives at 1000 Hz need 1.04 ms of 1.00 ms per cycle worst case (104 %"), std::string::npos) << why;
  EXPECT_NE(why.find("use 1.5 ms, or split the legs over three buses"), std::string::npos) << why;
}

TEST(BusLoad, Describe) {
  EXPECT_EQ(describe_bus_load("vcan0", six(3), 1000, 1e6), "vcan0: 3 drives, 0.76 ms per cycle worst case (76 % at 1000 Hz, nominal 63 %)");
}

// The safety lines: TPDO3 (4 bytes) per drive and a module's TPDO1 at the
// event timer (100 ms), the module's RPDO1 every cycle and its heartbeat;
// the figures say that input changes come on top.
TEST(BusLoad, SafetyLinesAreCountedAtTheirEventTimer) {
  BusTraffic t = six(3);
  t.input_pdo = true;
  t.modules = {ModuleTraffic{2, 1}};
  const BusLoad l = bus_load(t, 1000, 1e6);
  // 758 bits as above, + 3 x 0.01 x 95 (TPDO3) + 0.01 x 75 (TPDO1, 2 bytes) + 65 (RPDO1, 1 byte) + 0.05 x 65 (heartbeat).
  EXPECT_NEAR(l.bits_worst, 758 + 2.85 + 0.75 + 65 + 3.25, 1e-9);
  EXPECT_NEAR(l.frames, 1 + 3 * 2 + 0.2 + 0.03 + 0.01 + 1 + 0.05, 1e-9);
  EXPECT_EQ(check_bus_load("vcan0", t, 1000, 1e6, 0.8, 6),
            "bus vcan0: 3 drives (TPDO3 0x60FD every 100 ms) and 1 I/O module (TPDO1 every 100 ms, RPDO1 every cycle) at "
            "1000 Hz need 0.83 ms of 1.00 ms per cycle worst case (83 %, limit 80 %; each input change adds one frame): use "
            "1.5 ms, or split the legs over three buses");
  t.modules = {};
  EXPECT_EQ(describe_bus_load("vcan0", t, 1000, 1e6),
            "vcan0: 3 drives (TPDO3 0x60FD every 100 ms), 0.76 ms per cycle worst case (76 % at 1000 Hz, nominal 63 %; each "
            "input change adds one frame)");
  t.modules = {ModuleTraffic{0, 1}};
  t.input_pdo = false;
  EXPECT_EQ(describe_bus_load("vcan0", t, 1000, 1e6),
            "vcan0: 3 drives and 1 I/O module (RPDO1 every cycle), 0.83 ms per cycle worst case (83 % at 1000 Hz, nominal 69 %)");
}

// [can.drive] dc_link_min: TPDO4 (0x6079, 4 bytes) on every drive every
// dc_link_every() SYNCs, counted as such and named.
TEST(BusLoad, TheDcLinkVoltageCountsOneFramePerDriveEveryNSyncs) {
  BusTraffic t = six(6);
  const BusLoad before = bus_load(t, 1000, 1e6);
  t.dc_link_every = drives::dc_link_every(1000);
  const BusLoad l = bus_load(t, 1000, 1e6);
  // 6 x 0.01 frames of 4 bytes, 95 bits each worst case.
  EXPECT_NEAR(l.bits_worst - before.bits_worst, 6 * 0.01 * 95, 1e-9);
  EXPECT_NEAR(l.frames - before.frames, 0.06, 1e-12);
  EXPECT_NEAR(l.load_worst - before.load_worst, 0.0057, 1e-9) << "+0.57 % at 1 Mbit/s";
  EXPECT_NE(describe_bus_load("can0", t, 1000, 1e6).find("6 drives (TPDO4 0x6079 every 100 SYNCs)"), std::string::npos)
      << describe_bus_load("can0", t, 1000, 1e6);
  // And its receive filter, only when asked.
  std::array<DriveSpec, hal::kLegs> d{};
  for (int i = 0; i < hal::kLegs; ++i) d[static_cast<std::size_t>(i)].node = static_cast<std::uint8_t>(i + 1);
  EXPECT_EQ(receive_filters(d, LinePlan{}, 0, true).size(), receive_filters(d, LinePlan{}, 0).size() + 6);
}

// From the lines to the bus: the modules each bus carries, and what the
// master lets through its receive filters there.
TEST(SafetyLines, ThePlanSaysWhatEachBusCarriesAndReceives) {
  std::array<DriveSpec, hal::kLegs> drives{};
  for (int i = 0; i < hal::kLegs; ++i) {
    drives[static_cast<std::size_t>(i)].bus = i / 3;
    drives[static_cast<std::size_t>(i)].node = static_cast<std::uint8_t>(i + 1);
  }
  hal::DigitalSource leg, a, b, c;
  leg.kind = hal::DigitalSource::Kind::kDrive;
  leg.leg = 4;
  leg.bit = 31;
  a.kind = b.kind = c.kind = hal::DigitalSource::Kind::kIoModule;
  a.bus = 1, a.node = 20, a.group = 2, a.bit = 1;
  b.bus = 1, b.node = 20, b.group = 1, b.bit = 0;
  c.bus = 1, c.node = 20, c.group = 3, c.bit = 7;
  const std::array in{leg, a, b};
  const std::array out{c};
  LinePlan plan;
  ASSERT_TRUE(plan_lines(in, out, drives, 2, 127, plan).ok);
  EXPECT_TRUE(plan.drive_inputs);
  ASSERT_EQ(plan.modules.size(), 1u);
  EXPECT_EQ(plan.modules[0].groups_in, 2) << "the highest input group a line uses";
  EXPECT_EQ(plan.modules[0].groups_out, 3);
  BusTraffic t0 = six(3), t1 = six(3);
  add_line_traffic(plan, 0, t0);
  add_line_traffic(plan, 1, t1);
  EXPECT_TRUE(t0.input_pdo && t1.input_pdo) << "TPDO3 on every drive";
  EXPECT_TRUE(t0.modules.empty());
  ASSERT_EQ(t1.modules.size(), 1u);
  EXPECT_EQ(t1.modules[0].in_bytes, 2);
  EXPECT_EQ(t1.modules[0].out_bytes, 3);

  std::vector<std::uint32_t> ids;
  for (const can::Filter& f : receive_filters(drives, plan, 1)) {
    EXPECT_EQ(f.mask, 0x7FFu);
    ids.push_back(f.id);
  }
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x184, 0x284, 0x084, 0x584, 0x704, 0x384,  // leg 4
                                             0x185, 0x285, 0x085, 0x585, 0x705, 0x385,  // leg 5
                                             0x186, 0x286, 0x086, 0x586, 0x706, 0x386,  // leg 6
                                             0x194, 0x094, 0x594, 0x714}));              // the module: TPDO1, EMCY, SDO, heartbeat
  // Without lines: the drives' identifiers as before.
  EXPECT_EQ(receive_filters(drives, LinePlan{}, 0).size(), 15u);
}

}  // namespace
}  // namespace stewart::drives

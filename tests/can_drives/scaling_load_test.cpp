// Force <-> torque and counts <-> metres; the bus-load figures and refusals.
#include <gtest/gtest.h>

#include <cmath>

#include "stewart/drives/bus_load.hpp"
#include "stewart/canopen/scaling.hpp"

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

}  // namespace
}  // namespace stewart::drives

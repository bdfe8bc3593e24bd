// stewartd --calibrate-zero's arithmetic and refusals (zero_calibration.cpp,
// compiled in); the whole procedure against stewart-drive-sim is
// tests/can_loop/zero_calibration_test.py.
#include "zero_calibration.hpp"

#include <gtest/gtest.h>

namespace stewartd {
namespace {

using stewart::hal::DriveState;
using stewart::hal::Feedback;

std::vector<Feedback> window(const std::array<double, 6>& position, int n = 50) {
  std::vector<Feedback> w(static_cast<std::size_t>(n));
  for (Feedback& f : w)
    for (int i = 0; i < 6; ++i) {
      f.leg[static_cast<std::size_t>(i)].position = position[static_cast<std::size_t>(i)];
      f.leg[static_cast<std::size_t>(i)].state = DriveState::kDisabled;
    }
  return w;
}

ZeroCalibrationInput input(bool given) {
  ZeroCalibrationInput in;
  in.reference.fill(2.5);
  in.reference_text = "a test fixture";
  in.configured.fill(2.4);
  in.configured_given = given;
  return in;
}

TEST(ZeroCalibration, TheOffsetMovesByWhatTheReportedLengthMisses) {
  // Reported 2.501 where the leg is 2.5: the offset is 1 mm too large.
  const ZeroCalibrationResult r = calibrate_zero(window({2.501, 2.5, 2.4995, 2.5, 2.5, 2.5}), input(true));
  ASSERT_TRUE(r.ok) << r.refusals[0];
  EXPECT_NEAR(r.offset[0], 2.399, 1e-12);
  EXPECT_NEAR(r.offset[2], 2.4005, 1e-12);
  EXPECT_NEAR(r.change[1], 0.0, 1e-12);
  EXPECT_NE(r.toml.find("[can.drive]\nzero_offset = [2.3990000, 2.4000000, 2.4005000, 2.4000000, 2.4000000, 2.4000000]"), std::string::npos)
      << r.toml;
  EXPECT_NE(r.toml.find("a test fixture, 50 samples per leg"), std::string::npos) << r.toml;
}

TEST(ZeroCalibration, ALargeChangeIsRefusedOnlyAgainstAConfiguredOffset) {
  const std::array<double, 6> far{2.51, 2.5, 2.5, 2.5, 2.5, 2.5};
  EXPECT_TRUE(calibrate_zero(window(far), input(false)).ok) << "a first calibration: nothing to compare with";
  const ZeroCalibrationResult r = calibrate_zero(window(far), input(true));
  ASSERT_FALSE(r.ok);
  ASSERT_EQ(r.refusals.size(), 1u);
  EXPECT_NE(r.refusals[0].find("leg 1: the offset moves -10.000 mm"), std::string::npos) << r.refusals[0];
}

TEST(ZeroCalibration, AMovingLegOrADriveInFaultIsRefused) {
  auto w = window({2.5, 2.5, 2.5, 2.5, 2.5, 2.5});
  w[10].leg[3].position += 2e-4;
  w[20].leg[5].state = DriveState::kFault;
  const ZeroCalibrationResult r = calibrate_zero(w, input(true));
  ASSERT_FALSE(r.ok);
  ASSERT_EQ(r.refusals.size(), 2u);
  EXPECT_NE(r.refusals[0].find("leg 4 is not at rest: its position spans 0.200 mm"), std::string::npos) << r.refusals[0];
  EXPECT_NE(r.refusals[1].find("leg 6: its drive is offline, in fault or cut off"), std::string::npos) << r.refusals[1];
  EXPECT_FALSE(calibrate_zero({}, input(true)).ok);
}

}  // namespace
}  // namespace stewartd

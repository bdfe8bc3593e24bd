// CSV trajectory files: writer -> loader round trip, the shipped example,
// and one malformed fixture per check with the line and column it must name.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "stewart/model/platform.hpp"
#include "stewart/trajectory/csv.hpp"
#include "stewart/trajectory/paper.hpp"
#include "stewart/trajectory/sinusoid.hpp"

namespace st = stewart::trajectory;
using stewart::Vec6;

namespace {

const stewart::PlatformDescription& plat() {
  static const auto p = stewart::reference_platform();
  return p;
}

std::string fixture(const char* name) { return std::string(STEWART_TRAJ_FIXTURES) + "/" + name; }

st::CsvLoadResult load_fixture(const char* name) {
  return st::load_csv_trajectory(fixture(name), plat());
}

bool has_error(const st::CsvLoadResult& r, int line, const std::string& column,
               const std::string& words = "") {
  for (const auto& e : r.errors)
    if (e.line == line && e.column == column && e.message.find(words) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(CsvTrajectory, RoundTripReproducesSamples) {
  const st::PaperTrajectory paper({st::CornerBlend::kC2, 0.2, 10.0});
  const st::DemoSinusoid sine({0.8, 3.0, 4.0});
  for (const st::Trajectory* traj : {static_cast<const st::Trajectory*>(&paper),
                                     static_cast<const st::Trajectory*>(&sine)}) {
    std::stringstream ss;
    st::CsvWriteOptions w;
    w.rate_hz = 100.0;
    w.comment = "round trip\nsecond comment line";
    ASSERT_FALSE(st::write_csv_trajectory(ss, *traj, w));
    const auto r = st::parse_csv_trajectory(ss.str(), "roundtrip.csv", plat().geometry, plat().limits);
    ASSERT_TRUE(r.ok()) << r.error_text();
    const auto& s = *r.trajectory;
    EXPECT_EQ(s.size(), static_cast<std::size_t>(std::lround(traj->duration() * 100.0)) + 1);
    EXPECT_DOUBLE_EQ(s.duration(), traj->duration());
    for (std::size_t k = 0; k < s.size(); ++k) {
      const double t = s.times()[k];
      ASSERT_LT((s.sample(t).pose.as_vec() - traj->sample(t).pose.as_vec()).cwiseAbs().maxCoeff(), 1e-12)
          << "t = " << t;
    }
  }
}

TEST(CsvTrajectory, RoundTripThroughFile) {
  const st::DemoSinusoid sine({0.5, 3.0, 2.0});
  const std::string path = ::testing::TempDir() + "/stewart_traj_roundtrip.csv";
  st::CsvWriteOptions w;
  w.rate_hz = 30.0;  // 1/30 is not a binary fraction: times must still survive exactly
  w.t_end = 1.95;    // not on the grid: the last row is t_end itself
  ASSERT_FALSE(st::write_csv_trajectory(path, sine, w));
  const auto r = st::load_csv_trajectory(path, plat());
  ASSERT_TRUE(r.ok()) << r.error_text();
  EXPECT_DOUBLE_EQ(r.trajectory->duration(), 1.95);
  for (double t : r.trajectory->times())
    ASSERT_LT((r.trajectory->sample(t).pose.as_vec() - sine.sample(t).pose.as_vec()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(CsvTrajectory, WriterRejectsBadOptions) {
  const st::PaperTrajectory p;
  std::stringstream ss;
  st::CsvWriteOptions w;
  w.rate_hz = 0.0;
  EXPECT_TRUE(st::write_csv_trajectory(ss, p, w));
  w.rate_hz = 10.0;
  w.t_end = -1.0;
  EXPECT_TRUE(st::write_csv_trajectory(ss, p, w));
  EXPECT_TRUE(st::write_csv_trajectory("/nonexistent-dir/x.csv", p, {}));
}

TEST(CsvTrajectory, ShippedExampleLoadsWithinLimits) {
  const auto r = st::load_csv_trajectory(std::string(STEWART_TRAJ_EXAMPLES) + "/heave_pitch.csv", plat());
  ASSERT_TRUE(r.ok()) << r.error_text();
  const auto reach = st::check_reach(*r.trajectory, plat().geometry, plat().limits, 0.0,
                                     r.trajectory->duration(), 1e-3);
  EXPECT_TRUE(reach.within_limits);
  // It starts and ends at the neutral pose.
  EXPECT_LT((r.trajectory->sample(0.0).pose.as_vec() - plat().neutral.as_vec()).norm(), 1e-9);
  EXPECT_LT((r.trajectory->sample(r.trajectory->duration()).pose.as_vec() - plat().neutral.as_vec()).norm(), 1e-9);
}

TEST(CsvTrajectory, NonMonotonicTime) {
  const auto r = load_fixture("non_monotonic.csv");
  EXPECT_FALSE(r.ok());
  ASSERT_EQ(r.errors.size(), 1u) << r.error_text();
  EXPECT_TRUE(has_error(r, 5, "t", "line 4")) << r.error_text();
  EXPECT_EQ(r.errors[0].to_string().rfind(fixture("non_monotonic.csv") + ":5: t: ", 0), 0u)
      << r.errors[0].to_string();
}

TEST(CsvTrajectory, NotFinite) {
  const auto r = load_fixture("nan.csv");
  ASSERT_EQ(r.errors.size(), 1u) << r.error_text();
  EXPECT_TRUE(has_error(r, 4, "Y", "not finite")) << r.error_text();
}

TEST(CsvTrajectory, MissingColumn) {
  const auto r = load_fixture("missing_column.csv");
  ASSERT_EQ(r.errors.size(), 1u) << r.error_text();
  EXPECT_TRUE(has_error(r, 3, "row", "found 6")) << r.error_text();
}

TEST(CsvTrajectory, BadNumber) {
  const auto r = load_fixture("bad_number.csv");
  ASSERT_EQ(r.errors.size(), 1u) << r.error_text();
  EXPECT_TRUE(has_error(r, 3, "Z", "`2.0x` is not a number")) << r.error_text();
}

TEST(CsvTrajectory, UnreachablePoseNamesLegLengthAndLimit) {
  const auto r = load_fixture("unreachable.csv");
  EXPECT_FALSE(r.ok());
  // Z = 4 m: all six legs are too long, each reported with its length.
  ASSERT_EQ(r.errors.size(), 6u) << r.error_text();
  const stewart::LegVec l = stewart::leg_lengths(plat().geometry, stewart::Pose{{0, 0, 4.0}, {0, 0, 0}});
  for (int i = 0; i < 6; ++i) {
    char len[32];
    std::snprintf(len, sizeof len, "%.4f", l[i]);
    EXPECT_TRUE(has_error(r, 4, "pose", "leg " + std::to_string(i + 1) + " length " + len +
                                            " m is above the soft limit 4.6 m"))
        << r.error_text();
  }
}

TEST(CsvTrajectory, TooFewRows) {
  const auto r = load_fixture("too_few_rows.csv");
  ASSERT_EQ(r.errors.size(), 1u) << r.error_text();
  EXPECT_TRUE(has_error(r, 3, "file", "1 data row")) << r.error_text();
}

TEST(CsvTrajectory, MissingHeader) {
  const auto r = load_fixture("missing_header.csv");
  ASSERT_EQ(r.errors.size(), 1u) << r.error_text();
  EXPECT_TRUE(has_error(r, 2, "row", "missing header")) << r.error_text();
}

TEST(CsvTrajectory, WrongHeader) {
  const auto r = load_fixture("wrong_header.csv");
  ASSERT_EQ(r.errors.size(), 1u) << r.error_text();
  EXPECT_TRUE(has_error(r, 1, "row", "expected `t,X,Y,Z,alpha,beta,gamma`")) << r.error_text();
}

TEST(CsvTrajectory, CollectsAllErrorsWithCrlf) {
  const auto r = load_fixture("multiple_errors.csv");
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(has_error(r, 3, "X", "`abc`")) << r.error_text();
  EXPECT_TRUE(has_error(r, 3, "gamma", "not finite")) << r.error_text();
  EXPECT_TRUE(has_error(r, 5, "row", "found 6")) << r.error_text();
  for (int leg = 1; leg <= 6; ++leg)
    EXPECT_TRUE(has_error(r, 6, "pose", "leg " + std::to_string(leg) + " ")) << r.error_text();
  EXPECT_EQ(r.errors.size(), 9u) << r.error_text();
}

TEST(CsvTrajectory, MissingFileAndEmptyInput) {
  const auto r = st::load_csv_trajectory(fixture("does_not_exist.csv"), plat());
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].column, "file");
  const auto e = st::parse_csv_trajectory("# only a comment\n\n", "empty.csv", plat().geometry, plat().limits);
  ASSERT_EQ(e.errors.size(), 1u) << e.error_text();
  EXPECT_TRUE(has_error(e, 2, "file", "no header")) << e.error_text();
}

TEST(CsvTrajectory, InterpolatedOvershootIsCaught) {
  // Every row is inside the limits, but the spline rings above the plateau.
  const std::string text =
      "t,X,Y,Z,alpha,beta,gamma\n"
      "0,0,0,2.0,0,0,0\n"
      "1,0,0,2.0,0,0,0\n"
      "2,0,0,3.89,0,0,0\n"
      "3,0,0,3.89,0,0,0\n"
      "4,0,0,2.0,0,0,0\n"
      "5,0,0,2.0,0,0,0\n";
  const auto r = st::parse_csv_trajectory(text, "overshoot.csv", plat().geometry, plat().limits);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(has_error(r, 4, "pose", "interpolated path between lines 4 and 5")) << r.error_text();
  for (const auto& e : r.errors) EXPECT_NE(e.message.find("interpolated"), std::string::npos) << e.to_string();
}

TEST(CsvTrajectory, EmptyLimitsAreReported) {
  const std::string text = "t,X,Y,Z,alpha,beta,gamma\n0,0,0,2,0,0,0\n1,0,0,2,0,0,0\n";
  const auto r = st::parse_csv_trajectory(text, "x.csv", plat().geometry, stewart::LegLimits{});
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(has_error(r, 0, "file", "soft leg limits")) << r.error_text();
}

TEST(CsvTrajectory, EndConditionOptionIsUsed) {
  const std::string text = "t,X,Y,Z,alpha,beta,gamma\n0,0,0,2,0,0,0\n1,0,0,2.1,0,0,0\n2,0,0,2.15,0,0,0\n3,0,0,2.1,0,0,0\n";
  st::CsvLoadOptions o;
  o.end = st::SplineEnd::kClampedRest;
  const auto r = st::parse_csv_trajectory(text, "x.csv", plat().geometry, plat().limits, o);
  ASSERT_TRUE(r.ok()) << r.error_text();
  EXPECT_EQ(r.trajectory->end_condition(), st::SplineEnd::kClampedRest);
  EXPECT_LT(r.trajectory->sample(1e-9).rate.norm(), 1e-7);
}

// With a pose box (stewartd passes its [limits] pose box), a row outside it
// is refused naming the axis, the value, the bound and the box; the same
// file without a box still loads (it is inside the soft leg limits).
TEST(CsvTrajectory, PoseBoxRefusesRowsOutsideItWithTheAxisAndBound) {
  const std::string text = "t,X,Y,Z,alpha,beta,gamma\n0,0,0,2.2,0,0,0\n1,0,0,3.4,0,0,0\n2,0,0,2.2,0,0,0.2\n";
  st::CsvLoadOptions opt;
  Vec6 lo, hi;
  lo << -0.5, -0.5, 1.6, -0.35, -0.35, -0.1;
  hi << 0.5, 0.5, 3.3, 0.35, 0.35, 0.1;
  opt.box = st::PoseBox{lo, hi, "the box"};
  const auto r = st::parse_csv_trajectory(text, "box.csv", plat().geometry, plat().limits, opt);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(has_error(r, 3, "Z", "Z = 3.4 m is above the box's max 3.3 m (allowed: 1.6 .. 3.3 m)")) << r.error_text();
  EXPECT_TRUE(has_error(r, 4, "gamma", "gamma = 0.2 rad is above the box's max 0.1 rad")) << r.error_text();
  EXPECT_TRUE(st::parse_csv_trajectory(text, "box.csv", plat().geometry, plat().limits).ok());
}

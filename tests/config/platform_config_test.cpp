// The [platform] loader: the shipped reference file against the built-in
// reference platform, and each kind of malformed input against the exact
// `file:line: key:` prefix it must produce. Malformed inputs are made by
// editing one line of the reference file, so the expected line number is the
// edited line's.
#include "stewart/config/platform_config.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "config_test_util.hpp"
#include "stewart/model/kinematics.hpp"

namespace stewart::config {
namespace {

using test::find_error;
using test::insert_after;
using test::line_of;
using test::reference_text;
using test::replace_line;

constexpr const char* kSrc = "ref.toml";

LoadResult<PlatformDescription> parse(const std::string& text) { return parse_platform(text, kSrc); }

void expect_same_platform(const PlatformDescription& a, const PlatformDescription& b) {
  EXPECT_EQ(a.name, b.name);
  for (std::size_t i = 0; i < static_cast<std::size_t>(kLegs); ++i) {
    EXPECT_LT((a.geometry.base_joints[i] - b.geometry.base_joints[i]).norm(), 1e-12) << "base joint " << i + 1;
    EXPECT_LT((a.geometry.top_joints[i] - b.geometry.top_joints[i]).norm(), 1e-12) << "top joint " << i + 1;
  }
  EXPECT_EQ(a.mass.gravity, b.mass.gravity);
  EXPECT_EQ(a.mass.platform.mass, b.mass.platform.mass);
  EXPECT_EQ(a.mass.platform.inertia, b.mass.platform.inertia);
  const auto leg = [](const LegBodyProps& x, const LegBodyProps& y) {
    EXPECT_EQ(x.mass, y.mass);
    EXPECT_EQ(x.inertia_transverse, y.inertia_transverse);
    EXPECT_EQ(x.inertia_axial, y.inertia_axial);
    EXPECT_EQ(x.com_from_joint, y.com_from_joint);
  };
  leg(a.mass.upper, b.mass.upper);
  leg(a.mass.lower, b.mass.lower);
  EXPECT_EQ(a.limits.hard_min, b.limits.hard_min);
  EXPECT_EQ(a.limits.soft_min, b.limits.soft_min);
  EXPECT_EQ(a.limits.soft_max, b.limits.soft_max);
  EXPECT_EQ(a.limits.hard_max, b.limits.hard_max);
  EXPECT_EQ(a.actuator.screw_lead, b.actuator.screw_lead);
  EXPECT_EQ(a.actuator.efficiency, b.actuator.efficiency);
  EXPECT_EQ(a.actuator.rated_torque, b.actuator.rated_torque);
  EXPECT_EQ(a.actuator.peak_torque_ratio, b.actuator.peak_torque_ratio);
  EXPECT_EQ(a.actuator.counts_per_metre, b.actuator.counts_per_metre);
  EXPECT_EQ(a.neutral.as_vec(), b.neutral.as_vec());
  EXPECT_EQ(a.park.as_vec(), b.park.as_vec());
}

TEST(PlatformConfig, ReferenceFileMatchesBuiltInReferencePlatform) {
  const auto r = load_platform(STEWART_REFERENCE_CONFIG);
  ASSERT_TRUE(r.ok()) << test::all(r.errors);
  EXPECT_TRUE(r.errors.empty());
  expect_same_platform(*r.value, reference_platform());
}

TEST(PlatformConfig, BuiltInReferencePassesTheSameChecks) {
  const auto issues = check_platform(reference_platform());
  EXPECT_TRUE(issues.empty()) << test::all(issues);
}

TEST(PlatformConfig, CheckPlatformFindsProblemsInDescriptionsBuiltInCode) {
  PlatformDescription d = reference_platform();
  d.mass.platform.mass = -1.0;
  d.limits.soft_max = 5.0;  // above hard_max
  d.geometry.top_joints[4] = d.geometry.top_joints[1];
  const auto issues = check_platform(d);
  ASSERT_EQ(issues.size(), 3u) << test::all(issues);
  EXPECT_EQ(issues[0], "platform.bodies.platform.mass: must be a finite number > 0, got -1");
  EXPECT_EQ(issues[1], "platform.geometry.top_joints: top joints of legs 2 and 5 coincide (0 m apart; must be >= 1e-06 m)");
  EXPECT_EQ(issues[2], "platform.legs.hard_max: must be > soft_max = 5, got 4.7");
}

TEST(PlatformConfig, ExplicitJointFormGivesTheSamePlatform) {
  const PlatformDescription ref = reference_platform();
  std::string points_b = "base_joints = [", points_t = "top_joints = [";
  for (std::size_t i = 0; i < static_cast<std::size_t>(kLegs); ++i) {
    const Vec3& b = ref.geometry.base_joints[i];
    const Vec3& t = ref.geometry.top_joints[i];
    points_b += "[" + format_number(b.x()) + ", " + format_number(b.y()) + ", " + format_number(b.z()) + "],";
    points_t += "[" + format_number(t.x()) + ", " + format_number(t.y()) + ", " + format_number(t.z()) + "],";
  }
  std::string text = reference_text();
  replace_line(text, "base_radius", points_b + "]");
  replace_line(text, "top_radius", points_t + "]");
  replace_line(text, "base_angles_deg", "");
  replace_line(text, "top_angles_deg", "");
  const auto r = parse(text);
  ASSERT_TRUE(r.ok()) << test::all(r.errors);
  expect_same_platform(*r.value, ref);
}

// describe_platform() writes every key of the lists; what it writes loads
// back to the same description, bit for bit (shortest round-trip numbers).
TEST(PlatformConfig, TheDescriptionLoadsBackToTheSamePlatform) {
  const PlatformDescription ref = reference_platform();
  const std::string text = describe_platform(ref);
  const auto r = parse(text);
  ASSERT_TRUE(r.ok()) << test::all(r.errors) << "\n" << text;
  expect_same_platform(*r.value, ref);
  for (const KeyDoc& k : documented_platform_keys()) {
    EXPECT_NE(text.find("\n" + std::string(k.name) + " = "), std::string::npos) << k.table << "." << k.name;
  }
}

TEST(PlatformConfig, CheckPlatformNamesTheEntryOfAnArray) {
  PlatformDescription d = reference_platform();
  d.mass.platform.inertia.y() = std::nan("");
  d.actuator.efficiency = 1.5;
  const auto issues = check_platform(d);
  ASSERT_EQ(issues.size(), 2u) << test::all(issues);
  EXPECT_EQ(issues[0], "platform.bodies.platform.inertia[1]: must be a finite number > 0, got nan");
  EXPECT_EQ(issues[1], "platform.actuator.efficiency: must be a finite number in (0, 1], got 1.5");
}

// One edit of the reference file, one error, at the edited line.
struct OneLineCase {
  const char* name;
  const char* line_prefix;  // the reference line to replace
  const char* replacement;
  const char* key;          // expected key in the error
  const char* message;      // expected message after `file:line: key: `
};

class OneLineError : public ::testing::TestWithParam<OneLineCase> {};

TEST_P(OneLineError, IsReportedAtTheEditedLineWithKeyAndMessage) {
  const OneLineCase& c = GetParam();
  std::string text = reference_text();
  int line = replace_line(text, c.line_prefix, c.replacement);
  // A two-line replacement keeps the original line and adds the faulty one.
  if (std::string_view(c.replacement).find('\n') != std::string_view::npos) ++line;
  const auto r = parse(text);
  EXPECT_FALSE(r.ok());
  ASSERT_EQ(r.errors.size(), 1u) << test::all(r.errors);
  EXPECT_EQ(r.errors[0], std::string(kSrc) + ":" + std::to_string(line) + ": " + c.key + ": " + c.message);
}

INSTANTIATE_TEST_SUITE_P(
    PlatformConfig, OneLineError,
    ::testing::Values(
        OneLineCase{"NegativeMass", "mass = 1216.9", "mass = -3", "platform.bodies.platform.mass", "must be > 0, got -3"},
        OneLineCase{"ZeroLegMass", "mass = 51.81", "mass = 0", "platform.bodies.upper_leg.mass", "must be > 0, got 0"},
        OneLineCase{"NegativeLegInertia", "inertia_axial = 0.156", "inertia_axial = -0.1",
                    "platform.bodies.lower_leg.inertia_axial", "must be >= 0, got -0.1"},
        OneLineCase{"NanGravity", "gravity = 9.81", "gravity = nan", "platform.gravity",
                    "must be a finite number >= 0, got nan"},
        OneLineCase{"InfTorque", "rated_torque = 10.0", "rated_torque = inf", "platform.actuator.rated_torque",
                    "must be a finite number > 0, got inf"},
        OneLineCase{"NegInfLead", "screw_lead = 0.010", "screw_lead = -inf", "platform.actuator.screw_lead",
                    "must be a finite number > 0, got -inf"},
        OneLineCase{"WrongTypeString", "efficiency = 0.9", "efficiency = \"high\"", "platform.actuator.efficiency",
                    "expected a finite number in (0, 1], got string \"high\""},
        OneLineCase{"WrongTypeBool", "counts_per_metre", "counts_per_metre = true",
                    "platform.actuator.counts_per_metre", "expected a finite number > 0, got boolean true"},
        OneLineCase{"EfficiencyAboveOne", "efficiency = 0.9", "efficiency = 1.5", "platform.actuator.efficiency",
                    "must be in (0, 1], got 1.5"},
        OneLineCase{"NameNotString", "name = ", "name = 3", "platform.name", "expected a string, got integer 3"},
        OneLineCase{"InertiaTooShort", "inertia = [304.48", "inertia = [304.48, 608.46]",
                    "platform.bodies.platform.inertia",
                    "expected an array of 3 numbers > 0, got an array of 2 elements"},
        OneLineCase{"InertiaZero", "inertia = [304.48", "inertia = [304.48, 0, 608.46]",
                    "platform.bodies.platform.inertia[1]", "must be > 0, got 0"},
        OneLineCase{"AngleNan", "top_angles_deg", "top_angles_deg = [-50.0, 50.0, nan, 170.0, -170.0, -70.0]",
                    "platform.geometry.top_angles_deg[2]", "must be a finite number, got nan"},
        OneLineCase{"SixAnglesNeeded", "base_angles_deg", "base_angles_deg = [-2.5, 2.5, 117.5]",
                    "platform.geometry.base_angles_deg",
                    "expected an array of 6 numbers, got an array of 3 elements"},
        OneLineCase{"PoseNotArray", "park = ", "park = 1.8", "platform.poses.park",
                    "expected an array of 6 numbers, got 1.8"},
        OneLineCase{"CoincidentBaseJoints", "base_angles_deg",
                    "base_angles_deg = [-2.5, 2.5, 117.5, 122.5, -122.5, 2.5]", "platform.geometry.base_angles_deg",
                    "base joints of legs 2 and 6 coincide (0 m apart; must be >= 1e-06 m)"},
        OneLineCase{"UnorderedSoftMin", "soft_min", "soft_min = 2.3", "platform.legs.soft_min",
                    "must be > hard_min = 2.4, got 2.3"},
        OneLineCase{"UnorderedSoftMax", "soft_max", "soft_max = 2.45", "platform.legs.soft_max",
                    "must be > soft_min = 2.5, got 2.45"},
        OneLineCase{"UnknownKey", "inertia_axial = 0.023", "inertia_axial = 0.023\ninertia_axiall = 0.023",
                    "platform.bodies.upper_leg.inertia_axiall",
                    "unknown key in [platform.bodies.upper_leg]; accepted: com_from_joint, inertia_axial, "
                    "inertia_transverse, mass"}),
    [](const auto& test_info) { return std::string(test_info.param.name); });

TEST(PlatformConfig, LegBodyComBeyondTheShortestLegIsReported) {
  std::string text = reference_text();
  const int line = test::replace_line_after(text, "[platform.bodies.lower_leg]", "com_from_joint", "com_from_joint = 2.5");
  const auto r = parse(text);
  ASSERT_EQ(r.errors.size(), 1u) << test::all(r.errors);
  EXPECT_EQ(r.errors[0], std::string(kSrc) + ":" + std::to_string(line) +
                             ": platform.bodies.lower_leg.com_from_joint: must be < legs.hard_min = 2.4 (the "
                             "shortest leg), got 2.5");
}

TEST(PlatformConfig, MissingKeyIsReportedAtItsTableHeader) {
  std::string text = reference_text();
  replace_line(text, "mass = 1216.9", "");
  const int header = line_of(text, "[platform.bodies.platform]");
  const auto r = parse(text);
  ASSERT_EQ(r.errors.size(), 1u) << test::all(r.errors);
  EXPECT_EQ(r.errors[0], std::string(kSrc) + ":" + std::to_string(header) +
                             ": platform.bodies.platform.mass: missing; expected a finite number > 0");
}

TEST(PlatformConfig, MissingTableIsReportedAtItsParentAndTheMisspeltOneAsUnknown) {
  std::string text = reference_text();
  const int typo = replace_line(text, "[platform.legs]", "[platform.legz]");
  const int parent = line_of(text, "[platform]");
  const auto r = parse(text);
  EXPECT_FALSE(r.ok());
  const std::string missing = find_error(r.errors, kSrc, parent, "platform.legs");
  EXPECT_NE(missing.find("missing table [platform.legs]"), std::string::npos) << missing;
  const std::string unknown = find_error(r.errors, kSrc, typo, "platform.legz");
  EXPECT_NE(unknown.find("unknown key in [platform]"), std::string::npos) << unknown;
  EXPECT_EQ(r.errors.size(), 2u) << test::all(r.errors);
}

TEST(PlatformConfig, NeutralPoseOutsideSoftLimitsNamesEachLegAndLength) {
  std::string text = reference_text();
  const int line = replace_line(text, "neutral = ", "neutral = [0.0, 0.0, 4.0, 0.0, 0.0, 0.1]");
  const auto r = parse(text);
  ASSERT_EQ(r.errors.size(), 1u) << test::all(r.errors);
  const std::string e = find_error(r.errors, kSrc, line, "platform.poses.neutral");
  EXPECT_NE(e.find("outside the soft limits [2.5, 4.6] m"), std::string::npos) << e;
  // The lengths the message names are those of the kinematics.
  const LegVec l = leg_lengths(reference_platform().geometry, Pose{Vec3(0, 0, 4.0), Vec3(0, 0, 0.1)});
  int outside = 0;
  for (int i = 0; i < kLegs; ++i) {
    const std::string item = "leg " + std::to_string(i + 1) + " = " + format_number(l(i)) + " m";
    const bool out = l(i) > 4.6 || l(i) < 2.5;
    outside += out ? 1 : 0;
    EXPECT_EQ(e.find(item) != std::string::npos, out) << item << " in " << e;
  }
  EXPECT_GT(outside, 0);
}

TEST(PlatformConfig, ParkPoseBelowSoftMinIsReported) {
  std::string text = reference_text();
  const int line = replace_line(text, "park = ", "park = [0.0, 0.0, 0.5, 0.0, 0.0, 0.0]");
  const auto r = parse(text);
  ASSERT_EQ(r.errors.size(), 1u) << test::all(r.errors);
  find_error(r.errors, kSrc, line, "platform.poses.park");
}

TEST(PlatformConfig, BothGeometryFormsIsAnErrorAtTheGeometryHeader) {
  std::string text = reference_text();
  insert_after(text, "top_angles_deg", "base_joints = [[0,0,0],[1,0,0],[0,1,0],[1,1,0],[2,0,0],[0,2,0]]");
  const int header = line_of(text, "[platform.geometry]");
  const auto r = parse(text);
  ASSERT_EQ(r.errors.size(), 1u) << test::all(r.errors);
  const std::string e = find_error(r.errors, kSrc, header, "platform.geometry");
  EXPECT_NE(e.find("both geometry forms"), std::string::npos) << e;
}

TEST(PlatformConfig, NeitherGeometryFormIsAnErrorAtTheGeometryHeader) {
  std::string text = reference_text();
  for (const char* k : {"base_radius", "base_angles_deg", "top_radius", "top_angles_deg"}) replace_line(text, k, "");
  const int header = line_of(text, "[platform.geometry]");
  const auto r = parse(text);
  ASSERT_EQ(r.errors.size(), 1u) << test::all(r.errors);
  const std::string e = find_error(r.errors, kSrc, header, "platform.geometry");
  EXPECT_NE(e.find("gives no geometry"), std::string::npos) << e;
}

TEST(PlatformConfig, IncompleteCircularFormNamesTheMissingKey) {
  std::string text = reference_text();
  replace_line(text, "top_radius", "");
  const int header = line_of(text, "[platform.geometry]");
  const auto r = parse(text);
  ASSERT_EQ(r.errors.size(), 1u) << test::all(r.errors);
  find_error(r.errors, kSrc, header, "platform.geometry.top_radius");
}

TEST(PlatformConfig, CoincidentAndCollinearExplicitJoints) {
  std::string text = reference_text();
  const int base = replace_line(text, "base_radius",
                                "base_joints = [[0,0,0],[1,0,0],[2,0,0],[3,0,0],[4,0,0],[5,0,0]]");
  const int top = replace_line(text, "top_radius",
                               "top_joints = [[1,0,0],[0,1,0],[-1,0,0],[0,-1,0],[0.5,0.5,0],[0.5,0.5,0]]");
  replace_line(text, "base_angles_deg", "");
  replace_line(text, "top_angles_deg", "");
  const auto r = parse(text);
  ASSERT_EQ(r.errors.size(), 2u) << test::all(r.errors);
  EXPECT_NE(find_error(r.errors, kSrc, base, "platform.geometry.base_joints").find("all six base joints lie on one line"),
            std::string::npos);
  EXPECT_NE(find_error(r.errors, kSrc, top, "platform.geometry.top_joints").find("legs 5 and 6 coincide"),
            std::string::npos);
}

TEST(PlatformConfig, JointPointElementErrorsNameRowAndColumn) {
  std::string text = reference_text();
  const int line = replace_line(text, "base_radius",
                                "base_joints = [[0,0,0],[1,0,0],[2,1,0],[3,0,\"z\"],[4,3,0],[5,0,1]]");
  replace_line(text, "top_radius", "top_joints = [[1,0,0],[0,1,0],[-1,0,0],[0,-1,0],[0.5,0.5,0],[0.5,-0.5,0]]");
  replace_line(text, "base_angles_deg", "");
  replace_line(text, "top_angles_deg", "");
  const auto r = parse(text);
  ASSERT_EQ(r.errors.size(), 1u) << test::all(r.errors);
  EXPECT_EQ(r.errors[0], std::string(kSrc) + ":" + std::to_string(line) +
                             ": platform.geometry.base_joints[3][2]: expected a finite number, got string \"z\"");
}

TEST(PlatformConfig, SyntaxErrorGivesFileAndLine) {
  std::string text = reference_text();
  const int line = replace_line(text, "mass = 51.81", "mass = ");
  const auto r = parse(text);
  ASSERT_EQ(r.errors.size(), 1u) << test::all(r.errors);
  EXPECT_TRUE(r.errors[0].starts_with(std::string(kSrc) + ":" + std::to_string(line) + ": syntax error: "))
      << r.errors[0];
}

TEST(PlatformConfig, MisspeltKeyIsBothUnknownAndMissing) {
  std::string text = reference_text();
  const int line = replace_line(text, "inertia_axial = 0.023", "inertia_axiall = 0.023");
  const int header = line_of(text, "[platform.bodies.upper_leg]");
  const auto r = parse(text);
  ASSERT_EQ(r.errors.size(), 2u) << test::all(r.errors);
  find_error(r.errors, kSrc, header, "platform.bodies.upper_leg.inertia_axial");
  find_error(r.errors, kSrc, line, "platform.bodies.upper_leg.inertia_axiall");
}

TEST(PlatformConfig, EveryErrorOfAFileIsReported) {
  std::string text = reference_text();
  const int l1 = replace_line(text, "mass = 1216.9", "mass = -3");
  const int l2 = replace_line(text, "gravity = 9.81", "gravity = nan");
  const int l3 = replace_line(text, "efficiency = 0.9", "efficiency = \"high\"");
  const int l4 = replace_line(text, "soft_min", "soft_min = 2.3");
  const int l5 = replace_line(text, "inertia_axial = 0.023", "inertia_axiall = 0.023");
  replace_line(text, "park = ", "");
  const int poses = line_of(text, "[platform.poses]");
  const auto r = parse(text);
  EXPECT_FALSE(r.ok());
  find_error(r.errors, kSrc, l1, "platform.bodies.platform.mass");
  find_error(r.errors, kSrc, l2, "platform.gravity");
  find_error(r.errors, kSrc, l3, "platform.actuator.efficiency");
  find_error(r.errors, kSrc, l4, "platform.legs.soft_min");
  find_error(r.errors, kSrc, l5, "platform.bodies.upper_leg.inertia_axiall");
  find_error(r.errors, kSrc, poses, "platform.poses.park");
  find_error(r.errors, kSrc, line_of(text, "[platform.bodies.upper_leg]"), "platform.bodies.upper_leg.inertia_axial");
  EXPECT_EQ(r.errors.size(), 7u) << test::all(r.errors);
}

// A fixture file marks each line that must produce an error with a trailing
// `# error: <key>` comment; the loader must report exactly those.
TEST(PlatformConfig, FixtureWithManyErrorsReportsEachMarkedLine) {
  const std::string path = std::string(STEWART_CONFIG_TEST_DATA) + "/many_errors.toml";
  const std::string text = test::read_text(path);
  const auto lines = test::split_lines(text);
  const auto r = load_platform(path);
  EXPECT_FALSE(r.ok());
  std::size_t expected = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto at = lines[i].find("# error: ");
    if (at == std::string::npos) continue;
    ++expected;
    find_error(r.errors, path, static_cast<int>(i + 1), lines[i].substr(at + 9));
  }
  EXPECT_GE(expected, 5u);
  EXPECT_EQ(r.errors.size(), expected) << test::all(r.errors);
}

TEST(PlatformConfig, MissingFileIsReported) {
  const auto r = load_platform("/nonexistent/platform.toml");
  EXPECT_FALSE(r.ok());
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0], "/nonexistent/platform.toml: cannot open the file: No such file or directory");
}

TEST(PlatformConfig, MissingPlatformTableIsReportedAtLineOne) {
  const auto r = parse("[sim]\nrate_hz = 1000.0\n");
  ASSERT_EQ(r.errors.size(), 1u) << test::all(r.errors);
  EXPECT_EQ(r.errors[0], std::string(kSrc) + ":1: platform: missing table [platform]");
}

TEST(PlatformConfig, OtherTopLevelTablesAreLeftToTheirLoaders) {
  std::string text = reference_text();
  text += "\n[controller]\nkp = 1.0\n";
  const auto r = parse(text);
  EXPECT_TRUE(r.ok()) << test::all(r.errors);
}

}  // namespace
}  // namespace stewart::config

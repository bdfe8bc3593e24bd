// CiA 306 EDS/DCF reading (stewart/canopen/eds.hpp): the shipped profile of
// the simulated drive, `file:line` errors, value encoding, the check of what
// the master needs.
#include "stewart/canopen/eds.hpp"

#include <gtest/gtest.h>

#include <string>

namespace stewart::canopen {
namespace {


const std::string kShipped = std::string(STEWART_CONFIG_DIR) + "/drives/stewart-drive-sim.dcf";

std::string all(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& l : v) s += l + "\n";
  return s;
}

TEST(Eds, TheShippedProfileHasEverythingTheMasterNeeds) {
  const EdsLoad r = load_eds(kShipped);
  ASSERT_TRUE(r.ok()) << all(r.errors);
  const EdsFile& f = *r.file;
  EXPECT_EQ(check_for_master(f, true, true), std::vector<std::string>{});
  const EdsEntry* tt = f.find(0x6071, 0);
  ASSERT_NE(tt, nullptr);
  EXPECT_EQ(tt->data_type, dtype::kInt16);
  EXPECT_TRUE(tt->writable());
  EXPECT_TRUE(tt->pdo_mapping);
  EXPECT_EQ(tt->name, "Target torque");
  EXPECT_EQ(f.find(0x1018, 0x4)->default_value, "$NODEID");
  ASSERT_NE(f.find(0x1016, 1), nullptr);
  EXPECT_EQ(f.find(0x1016, 1)->access, "rw");
  int pdo = -1;
  std::vector<std::string> errors;
  const auto w = boot_writes(f, pdo, errors);
  EXPECT_TRUE(errors.empty()) << all(errors);
  EXPECT_EQ(pdo, 0);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0].index, 0x2000);
  EXPECT_EQ(w[0].sub, 1);
  EXPECT_EQ(w[0].text, "$NODEID+0x53540000");
  EXPECT_NE(w[0].origin.find("stewart-drive-sim.dcf:"), std::string::npos) << w[0].origin;
}

TEST(Eds, ErrorsNameTheFileAndLine) {
  const std::string text =
      "; comment\n"                  // 1
      "[6071]\n"                     // 2
      "ParameterName=Target torque\n"  // 3
      "DataType=0x0003\n"            // 4
      "AccessType=rx\n"              // 5
      "PDOMapping=2\n"               // 6
      "[6072]\n"                     // 7
      "ParameterName=Max torque\n"   // 8
      "AccessType=rw\n"              // 9
      "this line is not INI\n";      // 10
  const EdsLoad r = parse_eds(text, "bad.dcf");
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.errors.size(), 4u) << all(r.errors);
  EXPECT_EQ(r.errors[0], "bad.dcf:5: [6071] AccessType = \"rx\": expected one of ro, wo, rw, rwr, rww, const");
  EXPECT_EQ(r.errors[1].rfind("bad.dcf:6: [6071] PDOMapping = \"2\": expected a number in [0, 0x01]", 0), 0u) << r.errors[1];
  EXPECT_EQ(r.errors[2], "bad.dcf:7: object 0x6072 sub 0 has no DataType");
  EXPECT_EQ(r.errors[3].rfind("bad.dcf:10: not an INI line", 0), 0u) << r.errors[3];
}

TEST(Eds, AParameterValueMustFitItsObject) {
  const std::string text =
      "[2000sub1]\nParameterName=a\nDataType=0x0005\nAccessType=rw\nParameterValue=300\n"   // 1-5
      "[2000sub2]\nParameterName=b\nDataType=0x0007\nAccessType=ro\nParameterValue=1\n"     // 6-10
      "[1800sub1]\nParameterName=c\nDataType=0x0007\nAccessType=rw\nParameterValue=0x181\n"  // 11-15
      "[2001]\nParameterName=d\nDataType=0x0009\nAccessType=rw\nParameterValue=leg one\n";   // 16-20
  const EdsLoad r = parse_eds(text, "x.dcf");
  ASSERT_TRUE(r.ok()) << all(r.errors);
  int pdo = 0;
  std::vector<std::string> errors;
  const auto w = boot_writes(*r.file, pdo, errors);
  ASSERT_EQ(errors.size(), 2u) << all(errors);
  EXPECT_EQ(errors[0], "x.dcf:5: object 0x2000 sub 1 ParameterValue: 300 does not fit UNSIGNED8 [0, 255]");
  EXPECT_EQ(errors[1], "x.dcf:10: object 0x2000 sub 2 has a ParameterValue but AccessType ro: it cannot be written");
  EXPECT_EQ(pdo, 1) << "the PDO entry is left out";
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].data_type, dtype::kVisibleString);
}

TEST(Eds, TheMasterCheckNamesWhatIsMissingOrWrong) {
  std::string text;
  const EdsLoad ok = load_eds(kShipped);
  ASSERT_TRUE(ok.ok());
  // The shipped profile with 0x6071 read-only and without 0x1016.
  for (const EdsEntry& e : ok.file->entries) {
    if (e.index == 0x1016 || e.object_type == 8 || e.object_type == 9) continue;  // (headers: no entry of their own)
    char sec[24];
    std::snprintf(sec, sizeof sec, "[%04Xsub%X]\n", e.index, e.sub);
    text += sec;
    text += "DataType=" + std::to_string(e.data_type) + "\n";
    text += "AccessType=" + std::string(e.index == 0x6071 ? "ro" : e.access) + "\n";
    text += std::string("PDOMapping=") + (e.pdo_mapping ? "1" : "0") + "\n";
  }
  const EdsLoad r = parse_eds(text, "drive.eds");
  ASSERT_TRUE(r.ok()) << all(r.errors);
  const auto problems = check_for_master(*r.file, true);
  ASSERT_EQ(problems.size(), 2u) << all(problems);
  EXPECT_NE(problems[0].find(": object 0x6071 sub 0 (target torque, in RPDO1) is not writable (AccessType ro)"), std::string::npos)
      << problems[0];
  EXPECT_EQ(problems[1], "drive.eds: object 0x1016 sub 1 (consumer heartbeat time, written at boot for drive_watches_master = "
                         "\"heartbeat\") is missing");
  EXPECT_EQ(check_for_master(*r.file, false).size(), 1u) << "without the heartbeat watch 0x1016 is not needed";
}


TEST(Eds, ValuesAreEncodedLittleEndianWithTheNodeIdAdded) {
  std::string why;
  EXPECT_EQ(encode_value(dtype::kUint32, "$NODEID+0x180", 5, why), (std::vector<std::uint8_t>{0x85, 0x01, 0, 0}));
  EXPECT_EQ(encode_value(dtype::kUint32, "0x200 + $NODEID", 0x7F, why), (std::vector<std::uint8_t>{0x7F, 0x02, 0, 0}));
  EXPECT_EQ(encode_value(dtype::kInt16, "-2", 1, why), (std::vector<std::uint8_t>{0xFE, 0xFF}));
  EXPECT_EQ(encode_value(dtype::kUint8, "255", 1, why), (std::vector<std::uint8_t>{0xFF}));
  EXPECT_EQ(encode_value(dtype::kVisibleString, "leg", 1, why), (std::vector<std::uint8_t>{'l', 'e', 'g'}));
  EXPECT_EQ(encode_value(dtype::kReal32, "1.5", 1, why), (std::vector<std::uint8_t>{0x00, 0x00, 0xC0, 0x3F}));
  EXPECT_EQ(encode_value(dtype::kUint64, "0x0102030405060708", 1, why),
            (std::vector<std::uint8_t>{8, 7, 6, 5, 4, 3, 2, 1}));
  EXPECT_FALSE(encode_value(dtype::kUint8, "$NODEID+250", 6, why));
  EXPECT_EQ(why, "256 does not fit UNSIGNED8 [0, 255]");
  EXPECT_FALSE(encode_value(dtype::kInt8, "-129", 1, why));
  EXPECT_EQ(why, "-129 does not fit INTEGER8 [-128, 127]");
  EXPECT_FALSE(encode_value(dtype::kUint16, "12abc", 1, why));
  EXPECT_EQ(why, "\"12abc\" is not an integer (decimal, 0x hex, or $NODEID+N)");
  EXPECT_FALSE(encode_value(dtype::kDomain, "x", 1, why));
  EXPECT_NE(why.find("DOMAIN is not written by stewartd"), std::string::npos) << why;
  EXPECT_FALSE(encode_value(dtype::kBoolean, "2", 1, why));
}

}  // namespace
}  // namespace stewart::canopen

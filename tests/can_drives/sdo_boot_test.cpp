// The SDO client (timeout, abort texts) and the boot sequence: the exact
// frames, and the drives that must be refused, named, with nothing enabled.
#include <gtest/gtest.h>

#include "rig.hpp"
#include "stewart/drives/sdo_client.hpp"

namespace stewart::test {
namespace {

using canopen::classify;
using canopen::CobKind;

TEST(SdoClient, TimesOutNamingTheObject) {
  FakeTransport t("fake0");  // nobody answers
  drives::SdoClient c(t, 5, 3'000'000);
  const std::int64_t t0 = drives::wall_ns();
  const drives::SdoResult r = c.read(0x1000, 0);
  const std::int64_t took = drives::wall_ns() - t0;
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.timed_out);
  EXPECT_GE(took, 3'000'000);
  EXPECT_NE(r.error.find("SDO read 0x1000 sub 0"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("no answer within 3 ms"), std::string::npos) << r.error;
  ASSERT_EQ(t.log.size(), 1u);
  EXPECT_EQ(t.log[0], canopen::sdo_upload(5, 0x1000, 0));
}

TEST(SdoClient, DecodesAbortCodes) {
  FakeTransport t("fake0");
  const std::int64_t clock = 0;
  SimDrives d(t, clock);
  d.add(5).refuse_object(0x6060, 0, canopen::abort::kValueRange);
  drives::SdoClient c(t, 5, 50'000'000);
  drives::SdoResult r = c.read(0x2000, 3);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.abort_code, canopen::abort::kNoObject);
  EXPECT_NE(r.error.find("0x06020000"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find(canopen::sdo_abort_text(canopen::abort::kNoObject)), std::string::npos) << r.error;
  r = c.write(0x6060, 0, 10, 1);
  EXPECT_EQ(r.abort_code, canopen::abort::kValueRange);
  EXPECT_NE(r.error.find("SDO write 0x6060 sub 0"), std::string::npos) << r.error;
  r = c.read(0x1000, 0);
  EXPECT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.value, 0x00020192u);
}

// The frames the master sent to one node, in order, as readable strings.
std::vector<std::string> frames_for(const FakeTransport& t, std::uint8_t node) {
  std::vector<std::string> out;
  for (const Frame& f : t.log) {
    char buf[64];
    if (f.id == canopen::kNmtId && f.len == 2 && (f.data[1] == node || f.data[1] == 0)) {
      std::snprintf(buf, sizeof buf, "NMT %02X", f.data[0]);
    } else if (f.id == canopen::sdo_request_id(node)) {
      const canopen::Sdo s = canopen::decode_sdo(f, false);
      if (s.kind == canopen::SdoKind::kUploadRequest)
        std::snprintf(buf, sizeof buf, "R %04X:%u", s.index, s.sub);
      else
        std::snprintf(buf, sizeof buf, "W %04X:%u=%X", s.index, s.sub, s.value);
    } else if (f.id == canopen::rpdo_id(1, node)) {
      std::snprintf(buf, sizeof buf, "RPDO1 cw=%04X", canopen::get_le(f.data.data(), 2));
    } else if (canopen::is_sync(f)) {
      std::snprintf(buf, sizeof buf, "SYNC");
    } else {
      continue;
    }
    out.emplace_back(buf);
  }
  return out;
}

TEST(Boot, SendsTheDocumentedSequence) {
  Rig rig;
  const hal::Result r = rig.act->boot();
  ASSERT_TRUE(r.ok) << r.message;
  const std::vector<std::string> want = {
      "NMT 82",           "R 1000:0",          "R 6502:0",          "R 6076:0",         "W 1017:0=14",
      "W 1016:1=7F003C",  "W 1400:1=80000202", "W 1600:0=0",        "W 1600:1=60400010", "W 1600:2=60710010",
      "W 1600:0=2",       "W 1400:2=1",        "W 1400:1=202",      "W 1401:1=80000302", "W 1402:1=80000402",
      "W 1403:1=80000502", "W 1800:1=80000182", "W 1A00:0=0",       "W 1A00:1=60410010", "W 1A00:2=60640020",
      "W 1A00:3=60770010", "W 1A00:0=3",        "W 1800:2=1",       "W 1800:1=182",      "W 1801:1=80000282",
      "W 1802:1=80000382", "W 1803:1=80000482", "W 6072:0=BB8",     "W 6060:0=A",        "R 6061:0",
      "NMT 01",           "RPDO1 cw=0000",     "SYNC"};
  EXPECT_EQ(frames_for(*rig.bus[0], 2), want);
  // Every drive answered the priming SYNC: the first read has feedback.
  rig.act->read(rig.fb);
  for (const auto& l : rig.fb.leg) {
    EXPECT_EQ(l.state, hal::DriveState::kDisabled);
    EXPECT_EQ(l.link, hal::LinkFault::kNone);
    EXPECT_EQ(l.stamp_ns, rig.clock.now);
  }
  EXPECT_NEAR(rig.fb.leg[0].position, 3.0 + 1000 / 13107200.0, 1e-12);
}

TEST(Boot, NamesADriveThatNeverAnswersAndEnablesNothing) {
  Rig rig(2, Rig::default_options(), [](Rig& r) { r.drive(4).go_silent(); });
  const hal::Result r = rig.act->boot();
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.message.find("leg 5 (node 5 on bus fake1)"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("no boot-up message"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("not powered, wrong node id or bus"), std::string::npos) << r.message;
  for (const FakeTransport* t : rig.bus)
    for (const Frame& f : t->log) {
      const auto ci = classify(f.id);
      EXPECT_FALSE(ci.kind == CobKind::kRpdo) << "an RPDO was sent before every drive booted";
      if (f.id == canopen::kNmtId) {
        EXPECT_NE(f.data[0], 0x01) << "NMT start sent";
      }
    }
  EXPECT_FALSE(rig.act->request_enable().ok());
}

TEST(Boot, AnAbortNamesTheObjectAndItsText) {
  Rig rig;
  rig.drive(0).refuse_object(0x1017, 0, canopen::abort::kReadOnly);
  const hal::Result r = rig.act->boot();
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.message.find("leg 1 (node 1 on bus fake0)"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("SDO write 0x1017 sub 0"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find(canopen::sdo_abort_text(canopen::abort::kReadOnly)), std::string::npos) << r.message;
}

struct Refusal {
  const char* name;
  std::uint16_t index;
  std::uint32_t value;
  const char* says;
};

class BootRefuses : public ::testing::TestWithParam<Refusal> {};

TEST_P(BootRefuses, AWrongDrive) {
  const Refusal p = GetParam();
  Rig rig(1, Rig::default_options(), {}, [&](int leg, drive_sim::DriveSettings& d) {
    if (leg != 3) return;
    if (p.index == 0x1000) d.device_type = p.value;
    if (p.index == 0x6502) d.supported_modes = p.value;
    if (p.index == 0x6076) d.scaling.rated_torque = p.value / 1000.0;
  });
  const hal::Result r = rig.act->boot();
  ASSERT_FALSE(r.ok) << p.name;
  EXPECT_NE(r.message.find("leg 4 (node 4 on bus fake0)"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find(p.says), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("nothing was enabled"), std::string::npos) << r.message;
  for (const Frame& f : rig.bus[0]->log) EXPECT_NE(classify(f.id).kind, CobKind::kRpdo);
}

INSTANTIATE_TEST_SUITE_P(
    Drives, BootRefuses,
    ::testing::Values(Refusal{"device_type", 0x1000, 0x00000191, "is not a CiA 402 drive (profile 401"},
                      Refusal{"no_cst", 0x6502, 0x000000FF, "lack cyclic synchronous torque"},
                      Refusal{"rated_torque", 0x6076, 12000, "is 12000 mN m, the configuration says 10000 mN m"}),
    [](const ::testing::TestParamInfo<Refusal>& p) { return std::string(p.param.name); });

TEST(Boot, MapsTpdo2WithVelocityPdo) {
  drives::MasterOptions o = Rig::default_options();
  o.velocity_pdo = true;
  Rig rig(1, o);
  ASSERT_TRUE(rig.act->boot().ok);
  auto object = [&](std::uint16_t index, std::uint8_t sub) {
    std::uint32_t v = 0;
    std::uint8_t size = 0;
    EXPECT_EQ(rig.drive(0).read_object(index, sub, v, size), 0u) << std::hex << index;
    return v;
  };
  EXPECT_EQ(object(0x1A01, 1), 0x606C0020u);
  EXPECT_EQ(object(0x1801, 1), 0x281u);
  rig.leg(0).velocity = 0.01;  // 1 cm/s, 131072 counts/s
  rig.cycle();
  rig.cycle();
  EXPECT_NEAR(rig.fb.leg[0].velocity, 0.01, 1e-12);
}

}  // namespace
}  // namespace stewart::test

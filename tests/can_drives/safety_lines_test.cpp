// The safety lines on the CAN backend (CanActuators as hal::DigitalIo,
// docs/can-backend.md "Safety lines"): what configure() refuses, TPDO3 =
// 0x60FD on every drive against the simulated drives, CiA 401 I/O modules
// against a test peer (io_module_peer.hpp), and when a line is unknown.
// Time is the FakeClock: one cycle is 1 ms, so the 300 ms staleness is 300
// cycles whatever the machine does.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>

#include "io_module_peer.hpp"
#include "rig.hpp"

namespace stewart::test {
namespace {

using Kind = hal::DigitalSource::Kind;

hal::DigitalSource drive_line(int leg, int bit) {
  hal::DigitalSource s;
  s.kind = Kind::kDrive;
  s.leg = leg;
  s.bit = static_cast<std::uint8_t>(bit);
  return s;
}
hal::DigitalSource module_line(int bus, int node, int group, int bit) {
  hal::DigitalSource s;
  s.kind = Kind::kIoModule;
  s.bus = bus;
  s.node = static_cast<std::uint8_t>(node);
  s.group = static_cast<std::uint8_t>(group);
  s.bit = static_cast<std::uint8_t>(bit);
  return s;
}

// The SDO writes to `node` of objects index and index + 0x200 (a PDO's communication and mapping), in order.
std::vector<std::string> pdo_writes(const FakeTransport& t, std::uint8_t node, std::uint16_t comm) {
  std::vector<std::string> out;
  for (const Frame& f : t.log) {
    if (f.id != canopen::sdo_request_id(node)) continue;
    const canopen::Sdo s = canopen::decode_sdo(f, false);
    if (s.kind != canopen::SdoKind::kDownloadRequest || (s.index != comm && s.index != comm + 0x200)) continue;
    char buf[40];
    std::snprintf(buf, sizeof buf, "W %04X:%u=%X", s.index, s.sub, s.value);
    out.emplace_back(buf);
  }
  return out;
}

// No RPDO, no NMT start, no enable.
void expect_nothing_enabled(Rig& rig) {
  for (const FakeTransport* t : rig.bus)
    for (const Frame& f : t->log) {
      EXPECT_NE(canopen::classify(f.id).kind, canopen::CobKind::kRpdo) << "an RPDO was sent";
      if (f.id == canopen::kNmtId) {
        EXPECT_NE(f.data[0], 0x01) << "NMT start sent";
      }
    }
  EXPECT_FALSE(rig.act->request_enable().ok());
}

struct Refused {
  const char* name;
  std::vector<hal::DigitalSource> inputs, outputs;
  const char* says;
};
void PrintTo(const Refused& p, std::ostream* os) { *os << p.name; }

class ConfigureRefuses : public ::testing::TestWithParam<Refused> {};

// Each line the master cannot serve is refused, named, with what it would
// take; nothing is configured (a boot then maps no TPDO3).
TEST_P(ConfigureRefuses, ALineItCannotServe) {
  const Refused& p = GetParam();
  Rig rig(2);  // legs 1..3 = nodes 1..3 on bus 0, legs 4..6 = nodes 4..6 on bus 1
  const hal::Result r = rig.act->configure(p.inputs, p.outputs);
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.message, p.says);
}

INSTANTIATE_TEST_SUITE_P(
    Lines, ConfigureRefuses,
    ::testing::Values(
        Refused{"gpio", {drive_line(0, 3), [] {
                           hal::DigitalSource s;
                           s.kind = Kind::kGpio;
                           s.chip = "gpiochip0";
                           s.line = 5;
                           return s;
                         }()},
                {},
                "input 2 (GPIO gpiochip0 line 5): not a line of the CANopen master: GPIO lines are served by the controller's "
                "GPIO backend (the CAN backend serves a drive's 0x60FD bits and CiA 401 module lines)"},
        Refused{"leg", {drive_line(6, 0)}, {}, "input 1 (leg 7's digital inputs 0x60FD bit 0): no leg 7 (legs 1..6)"},
        Refused{"drive_bit", {drive_line(2, 32)}, {}, "input 1 (leg 3's digital inputs 0x60FD bit 32): 0x60FD has bits 0..31"},
        Refused{"drive_output", {}, {drive_line(2, 3)},
                "output 1 (leg 3's digital inputs 0x60FD bit 3): a drive's digital inputs 0x60FD are inputs only: an output "
                "needs a CiA 401 module (or a GPIO line)"},
        Refused{"bus", {module_line(2, 20, 1, 0)}, {},
                "input 1 (CiA 401 module node 20 on bus 2, 0x6000 sub 1 bit 0): no bus 2 in [can] buses (0..1)"},
        Refused{"node_0", {module_line(0, 0, 1, 0)}, {},
                "input 1 (CiA 401 module node 0 on bus 0, 0x6000 sub 1 bit 0): node 0 is not a CANopen node id (1..127)"},
        Refused{"node_128", {}, {module_line(0, 128, 1, 0)},
                "output 1 (CiA 401 module node 128 on bus 0, 0x6200 sub 1 bit 0): node 128 is not a CANopen node id (1..127)"},
        Refused{"drive_node", {module_line(1, 4, 1, 0)}, {},
                "input 1 (CiA 401 module node 4 on bus 1, 0x6000 sub 1 bit 0): node 4 on bus 1 is leg 4's drive ([can] "
                "leg_node): a module needs a node of its own"},
        Refused{"master_node", {module_line(0, 127, 1, 0)}, {},
                "input 1 (CiA 401 module node 127 on bus 0, 0x6000 sub 1 bit 0): node 127 is the master's own ([can] "
                "master_node): a module needs a node of its own"},
        Refused{"group_0", {module_line(0, 20, 0, 0)}, {},
                "input 1 (CiA 401 module node 20 on bus 0, 0x6000 sub 0 bit 0): group 0 is not one of 0x6000's (sub 1..8)"},
        Refused{"group_9", {}, {module_line(0, 20, 9, 0)},
                "output 1 (CiA 401 module node 20 on bus 0, 0x6200 sub 9 bit 0): group 9 is not one of 0x6200's (sub 1..8)"},
        Refused{"module_bit", {module_line(0, 20, 1, 8)}, {},
                "input 1 (CiA 401 module node 20 on bus 0, 0x6000 sub 1 bit 8): bit 8 is not in an 8-line group (bits 0..7)"},
        Refused{"same_output", {}, {module_line(0, 20, 1, 2), module_line(0, 21, 1, 2), module_line(0, 20, 1, 2)},
                "output 3 (CiA 401 module node 20 on bus 0, 0x6200 sub 1 bit 2): the same line as output 1"}),
    [](const ::testing::TestParamInfo<Refused>& p) { return std::string(p.param.name); });

TEST(SafetyLines, ANodeOfADriveOnAnotherBusIsAModulesToHave) {
  Rig rig(2);
  const std::array in{module_line(1, 3, 1, 0)};  // node 3 is leg 3's drive on bus 0, free on bus 1
  EXPECT_TRUE(rig.act->configure(in, {}).ok);
}

TEST(SafetyLines, AreConfiguredBeforeTheBoot) {
  Rig rig;
  ASSERT_TRUE(rig.act->boot().ok);
  const std::array in{drive_line(0, 3)};
  const hal::Result r = rig.act->configure(in, {});
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.message, "the safety lines are configured before the boot: the master maps their PDOs and boots their modules then");
}

// One drive line maps TPDO3 on every drive, in the CiA 301 order, event-
// driven (254) with inhibit time 0 and the 100 ms event timer; the drive's
// home switch (0x60FD bit 2, what SimulatedDrive has) reaches the line.
TEST(SafetyLines, ADriveLineMapsTpdo3OnEveryDriveAndReadsIt) {
  Rig rig(1, Rig::default_options(), {}, [](int leg, drive_sim::DriveSettings& d) {
    if (leg == 2) d.home_switch = 3.05;  // on above 3.05 m
  });
  const std::array in{drive_line(2, 2)};
  ASSERT_TRUE(rig.act->configure(in, {}).ok);
  const hal::Result b = rig.act->boot();
  ASSERT_TRUE(b.ok) << b.message;
  for (int leg = 0; leg < hal::kLegs; ++leg) {
    const auto n = static_cast<std::uint32_t>(0x380 + leg + 1);
    char invalid[32], valid[32];
    std::snprintf(invalid, sizeof invalid, "W 1802:1=%X", 0x80000000u | n);
    std::snprintf(valid, sizeof valid, "W 1802:1=%X", n);
    EXPECT_EQ(pdo_writes(*rig.bus[0], Rig::node(leg), 0x1802),
              (std::vector<std::string>{invalid, "W 1A02:0=0", "W 1A02:1=60FD0020", "W 1A02:0=1", "W 1802:2=FE", "W 1802:3=0",
                                        "W 1802:5=64", valid}))
        << "leg " << leg + 1;
    std::uint32_t v = 0;
    std::uint8_t size = 0;
    ASSERT_EQ(rig.drive(leg).read_object(0x1802, 1, v, size), 0u);
    EXPECT_EQ(v, n) << "valid, on 0x380 + node";
  }
  std::array<hal::InputLevel, 1> lv{};
  rig.act->read_inputs(lv);
  EXPECT_FALSE(lv[0].known) << "before the drive said it is operational";
  for (int k = 0; k < 30; ++k) rig.idle_cycle();  // the drives' first heartbeats in operational (20 ms)
  rig.act->read_inputs(lv);
  EXPECT_TRUE(lv[0].known);
  EXPECT_FALSE(lv[0].high) << "leg 3 below its home switch";
  EXPECT_LE(rig.clock.now - lv[0].stamp_ns, 100'000'000) << "the newest TPDO3 (on change, and every 100 ms)";
  rig.leg(2).position = 3.06;
  rig.idle_cycle();  // the drive samples at the SYNC
  rig.idle_cycle();  // the master reads it
  rig.act->read_inputs(lv);
  EXPECT_TRUE(lv[0].known);
  EXPECT_TRUE(lv[0].high);
}

// Nothing configured (or nothing that reads a drive): TPDO3 stays disabled
// as before, and the lines' reads say unknown beyond what was configured.
TEST(SafetyLines, WithoutADriveLineTpdo3StaysOff) {
  Rig rig;
  IoModulePeer mod(*rig.bus[0], rig.clock.now, 20);
  const std::array in{module_line(0, 20, 1, 0)};
  ASSERT_TRUE(rig.act->configure(in, {}).ok);
  ASSERT_TRUE(rig.act->boot().ok);
  EXPECT_EQ(pdo_writes(*rig.bus[0], 1, 0x1802), (std::vector<std::string>{"W 1802:1=80000381"}));
  std::array<hal::InputLevel, 2> lv{};
  lv[1].known = true;
  rig.act->read_inputs(lv);
  EXPECT_FALSE(lv[1].known) << "no second input configured";
}

// A drive's line is unknown when its TPDO3 is older than 3 event timer
// periods (300 ms), when its heartbeat is lost, and when its bus is down;
// the manufacturer bits (31: STO active on Beckhoff drives) read as sent.
TEST(SafetyLines, ADriveLineIsUnknownWhenStaleHeartbeatLostOrBusDown) {
  Rig rig;
  const std::array in{drive_line(4, 31), drive_line(1, 0)};
  ASSERT_TRUE(rig.act->configure(in, {}).ok);
  // Leg 5's drive reports STO active (bit 31 set in every TPDO3 it sends,
  // the first at its start in operational).
  rig.bus[0]->rewrite_in = [](Frame& f) {
    if (f.id == canopen::tpdo_id(3, 5)) f.data[3] |= 0x80;
  };
  ASSERT_TRUE(rig.act->boot().ok);
  std::array<hal::InputLevel, 2> lv{};
  for (int k = 0; k < 30; ++k) rig.idle_cycle();
  rig.act->read_inputs(lv);
  ASSERT_TRUE(lv[0].known && lv[1].known);
  EXPECT_TRUE(lv[0].high);
  EXPECT_FALSE(lv[1].high);

  // Leg 5's TPDOs stop (its heartbeat goes on).
  rig.drive(4).drop_tpdos_until(static_cast<double>(rig.clock.now) * 1e-9 + 10.0);
  rig.idle_cycle();
  rig.act->read_inputs(lv);
  const std::int64_t last = lv[0].stamp_ns;
  while (rig.clock.now - last < 290'000'000) rig.idle_cycle();
  rig.act->read_inputs(lv);
  EXPECT_TRUE(lv[0].known) << "290 ms old: not yet stale";
  EXPECT_EQ(lv[0].stamp_ns, last);
  while (rig.clock.now - last <= 310'000'000) rig.idle_cycle();
  rig.act->read_inputs(lv);
  EXPECT_FALSE(lv[0].known) << "311 ms old";
  EXPECT_TRUE(lv[0].high) << "the last value is kept, unknown";
  EXPECT_TRUE(lv[1].known);

  // Leg 2's heartbeat stops (its TPDO3 goes on): unknown once it is lost (60 ms).
  rig.drive(1).stop_heartbeat();
  for (int k = 0; k < 100; ++k) rig.idle_cycle();
  ASSERT_EQ(rig.fb.leg[1].link, hal::LinkFault::kHeartbeatLost);
  rig.act->read_inputs(lv);
  EXPECT_FALSE(lv[1].known);
  rig.drive(1).stop_heartbeat(false);
  ASSERT_TRUE(rig.act->request_fault_reset().ok());
  for (int k = 0; k < 30; ++k) rig.idle_cycle();
  rig.act->read_inputs(lv);
  EXPECT_TRUE(lv[1].known) << "after a reset, with its heartbeat back";

  // The bus goes off: every line on it is unknown at once.
  Frame off;
  off.flags = Frame::kError;
  off.id = can::err::kBusOff;
  off.len = 8;
  rig.bus[0]->deliver(off);
  rig.idle_cycle();
  rig.act->read_inputs(lv);
  EXPECT_FALSE(lv[1].known);
}

// A CiA 401 module: booted (device type, groups, heartbeats, TPDO1 =
// 0x6000 sub 1..2 event-driven, RPDO1 = 0x6200 sub 1 at the SYNC, the rest
// off), started with the drives; its inputs read, its output set through
// the RPDO1 sent with the drives' RPDO1s before each SYNC.
TEST(IoModule, IsBootedMappedAndItsLinesRead) {
  Rig rig;
  IoModulePeer mod(*rig.bus[0], rig.clock.now, 20, 2, 1);
  const std::array in{module_line(0, 20, 2, 3), module_line(0, 20, 1, 0)};
  const std::array out{module_line(0, 20, 1, 5)};
  ASSERT_TRUE(rig.act->configure(in, out).ok);
  const hal::Result b = rig.act->boot();
  ASSERT_TRUE(b.ok) << b.message;
  const std::vector<std::string> want = {
      "R 1000:0",          "R 6000:0",          "R 6200:0",          "W 1017:0=14",       "W 1016:1=7F003C",
      "W 1800:1=80000194", "W 1A00:0=0",        "W 1A00:1=60000108", "W 1A00:2=60000208", "W 1A00:0=2",
      "W 1800:2=FE",       "W 1800:3=0",        "W 1800:5=64",       "W 1800:1=194",      "W 1400:1=80000214",
      "W 1600:0=0",        "W 1600:1=62000108", "W 1600:0=1",        "W 1400:2=1",        "W 1400:1=214",
      "W 1801:1=80000294 -> ABORT 06020000",    "W 1401:1=80000314 -> ABORT 06020000",
      "W 1802:1=80000394 -> ABORT 06020000",    "W 1402:1=80000414 -> ABORT 06020000",
      "W 1803:1=80000494 -> ABORT 06020000",    "W 1403:1=80000514 -> ABORT 06020000"};
  EXPECT_EQ(mod.log, want);
  EXPECT_EQ(mod.nmt, canopen::NmtState::kOperational) << "started with the drives";

  std::array<hal::InputLevel, 2> lv{};
  for (int k = 0; k < 25; ++k) rig.idle_cycle();  // its first heartbeat in operational
  rig.act->read_inputs(lv);
  ASSERT_TRUE(lv[0].known && lv[1].known);
  EXPECT_TRUE(lv[0].high && lv[1].high) << "closed circuits";

  mod.set_input(2, 3, false);  // sent on the change
  rig.idle_cycle();
  rig.act->read_inputs(lv);
  EXPECT_TRUE(lv[0].known);
  EXPECT_FALSE(lv[0].high);
  EXPECT_TRUE(lv[1].high);
  EXPECT_EQ(lv[0].stamp_ns, rig.clock.now - 1'000'000);

  // Unchanged, the event timer repeats it every 100 ms: known throughout.
  const int before = mod.tpdos;
  bool always = true;
  for (int k = 0; k < 1000; ++k) {
    rig.idle_cycle();
    rig.act->read_inputs(lv);
    always = always && lv[0].known;
  }
  EXPECT_TRUE(always);
  EXPECT_EQ(mod.tpdos - before, 10);

  const std::array<bool, 1> on{true}, off{false};
  rig.act->write_outputs(on);
  rig.bus[0]->log.clear();
  rig.idle_cycle();
  EXPECT_EQ(mod.output(1), 0x20) << "applied at the SYNC";
  // The module's RPDO1 after the drives', before the SYNC.
  std::vector<std::uint32_t> ids;
  for (const Frame& f : rig.bus[0]->log)
    if (canopen::classify(f.id).kind == canopen::CobKind::kRpdo || canopen::is_sync(f)) ids.push_back(f.id);
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x201, 0x202, 0x203, 0x204, 0x205, 0x206, 0x214, 0x080}));
  rig.act->write_outputs(off);
  rig.idle_cycle();
  EXPECT_EQ(mod.output(1), 0x00);
}

// Its lines are unknown while it has sent no TPDO1 for 300 ms, and once its
// heartbeat is lost (it went silent) until an operator reset.
TEST(IoModule, ItsLinesAreUnknownWhenItsTpdoStopsOrItFallsSilent) {
  Rig rig;
  IoModulePeer mod(*rig.bus[0], rig.clock.now, 20, 1, 0);
  const std::array in{module_line(0, 20, 1, 7)};
  ASSERT_TRUE(rig.act->configure(in, {}).ok);
  ASSERT_TRUE(rig.act->boot().ok);
  EXPECT_EQ(std::count(mod.log.begin(), mod.log.end(), "W 1400:1=80000214"), 1) << "no outputs: RPDO1 off";
  std::array<hal::InputLevel, 1> lv{};
  for (int k = 0; k < 25; ++k) rig.idle_cycle();
  rig.act->read_inputs(lv);
  ASSERT_TRUE(lv[0].known);

  mod.tpdo_stopped = true;
  for (int k = 0; k < 200; ++k) rig.idle_cycle();
  rig.act->read_inputs(lv);
  EXPECT_TRUE(lv[0].known) << "at most 200 ms + one event period old";
  for (int k = 0; k < 200; ++k) rig.idle_cycle();
  rig.act->read_inputs(lv);
  EXPECT_FALSE(lv[0].known) << "no TPDO1 for more than 300 ms";
  mod.tpdo_stopped = false;
  for (int k = 0; k < 101; ++k) rig.idle_cycle();
  rig.act->read_inputs(lv);
  EXPECT_TRUE(lv[0].known) << "the event timer's next repeat";

  mod.silent = true;
  for (int k = 0; k < 100; ++k) rig.idle_cycle();
  rig.act->read_inputs(lv);
  EXPECT_FALSE(lv[0].known);
  EXPECT_EQ(rig.act->counters(0).heartbeats_lost, 1u);
  for (const auto& l : rig.fb.leg) EXPECT_EQ(l.link, hal::LinkFault::kNone) << "the drives are fine";
  mod.silent = false;
  for (int k = 0; k < 150; ++k) rig.idle_cycle();
  rig.act->read_inputs(lv);
  EXPECT_FALSE(lv[0].known) << "a lost heartbeat stays lost until a reset";
  ASSERT_TRUE(rig.act->request_fault_reset().ok());
  rig.idle_cycle();
  rig.act->read_inputs(lv);
  EXPECT_TRUE(lv[0].known);
}

struct ModuleRefusal {
  const char* name;
  int groups_in;               // the peer's; < 0: no module on the bus
  std::uint32_t device_type;
  const char* says;
};
void PrintTo(const ModuleRefusal& p, std::ostream* os) { *os << p.name; }
class ModuleBootRefuses : public ::testing::TestWithParam<ModuleRefusal> {};

TEST_P(ModuleBootRefuses, NamingItAndEnablingNothing) {
  const ModuleRefusal& p = GetParam();
  Rig rig;
  std::unique_ptr<IoModulePeer> mod;
  if (p.groups_in >= 0) {
    mod = std::make_unique<IoModulePeer>(*rig.bus[0], rig.clock.now, 20, p.groups_in, 1);
    mod->device_type = p.device_type;
  }
  const std::array in{module_line(0, 20, 3, 0)};
  ASSERT_TRUE(rig.act->configure(in, {}).ok);
  const hal::Result r = rig.act->boot();
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.message, p.says);
  expect_nothing_enabled(rig);
}

INSTANTIATE_TEST_SUITE_P(
    Modules, ModuleBootRefuses,
    ::testing::Values(ModuleRefusal{"missing", -1, 0,
                                    "I/O module node 20 on bus fake0: no boot-up message within 0.01 s of NMT reset "
                                    "communication, and no answer to an SDO read of 0x1000 (not powered, wrong node id or "
                                    "bus, or not connected); nothing was enabled"},
                      ModuleRefusal{"not_cia401", 3, 0x00020192,
                                    "I/O module node 20 on bus fake0: device type (0x1000) 0x00020192 is not a CiA 401 I/O "
                                    "module (profile 402, expected 401); nothing was enabled"},
                      ModuleRefusal{"too_few_groups", 2, 0x000F0191,
                                    "I/O module node 20 on bus fake0: 0x6000 sub 0 says 2 input groups; a configured line "
                                    "needs group 3 (0x6000 sub 3); nothing was enabled"}),
    [](const ::testing::TestParamInfo<ModuleRefusal>& p) { return std::string(p.param.name); });

}  // namespace
}  // namespace stewart::test

// The safety lines on the bus (issue 25; docs/can-backend.md,
// "stewart-drive-sim"), as a master sees them through DriveSimulator on the in-memory bus:
// a drive's 0x60FD mapped into TPDO3 (event-driven, 100 ms event timer) and
// a fault knob changing a bit; a CiA 401 I/O module booted, probed, mapped
// and started the way the master does it, sending its inputs on change and
// at its event timer, taking its outputs at SYNC, dropping them when the
// master's heartbeat stops or it leaves operational; the knobs io-input and
// io-silent; the safety knobs' parser.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "drive_sim/fake_bus.hpp"
#include "stewart/canopen/cia402.hpp"
#include "stewart/drive_sim/simulator.hpp"
#include "stewart/model/platform.hpp"

namespace stewart::drive_sim {
namespace {

using can::Frame;
using test::FakeBus;
namespace co = canopen;
namespace ab = canopen::abort;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::uint8_t kModule = 20;
constexpr std::uint8_t kMaster = 127;

struct IoRow {
  double t;
  int bus;
  int node;
  std::uint64_t outputs;
  SimulatedIoModule::OutputCause cause;
};

class Recorder final : public CycleObserver {
 public:
  void on_cycle(double, const sim::Plant&) noexcept override {}
  void on_io_outputs(double t, int bus, const SimulatedIoModule& m, SimulatedIoModule::OutputCause cause) noexcept override {
    rows.push_back({t, bus, m.node(), m.outputs(), cause});
  }
  std::vector<IoRow> rows;
};

FaultSpec knob(const std::string& text) {
  FaultSpec f;
  std::string why;
  EXPECT_TRUE(parse_fault(text, f, why)) << text << ": " << why;
  return f;
}

// A master's side of one bus: SDO by the book, NMT, SYNC with the RPDOs
// before it, its heartbeat every 20 ms of simulated time.
class SafetyLines : public ::testing::Test {
 protected:
  SafetyLines() : platform(reference_platform()), plant(platform, sim::PlantConfig{}) { plant.reset_at_rest(platform.neutral); }

  void make(std::vector<IoModuleSpec> modules, std::vector<FaultSpec> faults = {}, int buses = 1) {
    SimulatorSettings s;
    for (auto& k : s.scaling) k.zero_offset = platform.limits.hard_min;
    s.io_modules = std::move(modules);
    if (buses == 2) s.leg_bus = {0, 0, 0, 0, 0, 0};  // bus 1: modules only
    transports = {&bus, &bus1};
    sim = std::make_unique<DriveSimulator>(plant, s, std::span<can::Transport* const>(transports.data(), static_cast<std::size_t>(buses)),
                                           faults);
    sim->set_observer(&record);
    sim->start(wall);
  }
  // One SDO request to `node`, its one reply.
  Frame sdo(std::uint8_t node, const Frame& request, FakeBus* on = nullptr) {
    FakeBus& b = on != nullptr ? *on : bus;
    b.take();
    b.inject(request);
    sim->poll(wall);
    const auto r = test::with_id(b.take(), co::sdo_response_id(node));
    EXPECT_EQ(r.size(), 1u) << "one reply to 0x" << std::hex << request.id;
    return r.empty() ? Frame{} : r[0];
  }
  void write(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size, FakeBus* on = nullptr) {
    EXPECT_EQ(sdo(node, co::sdo_download(node, index, sub, value, size), on), co::sdo_download_reply(node, index, sub))
        << std::hex << "0x" << index << " sub " << int(sub) << " = 0x" << value;
  }
  std::uint32_t read(std::uint8_t node, std::uint16_t index, std::uint8_t sub, FakeBus* on = nullptr) {
    const co::Sdo r = co::decode_sdo(sdo(node, co::sdo_upload(node, index, sub), on), true);
    EXPECT_EQ(r.kind, co::SdoKind::kUploadReply) << std::hex << "0x" << index << " sub " << int(sub) << " abort 0x" << r.abort_code;
    return r.value;
  }
  void expect_abort(std::uint8_t node, const Frame& request, std::uint32_t code) {
    const co::Sdo r = co::decode_sdo(sdo(node, request), true);
    EXPECT_EQ(r.kind, co::SdoKind::kAbort);
    EXPECT_EQ(r.abort_code, code) << std::hex << "abort 0x" << r.abort_code << ", expected 0x" << code;
  }
  // The master's PDO writes for a module (docs/can-backend.md): TPDO1 =
  // 0x6000 sub 1..in, type 254, event timer 100 ms; RPDO1 = 0x6200 sub
  // 1..out, type 1; 0x1016 watching the master at 3 x 20 ms.
  void map_module(int in, int out, FakeBus* on = nullptr) {
    const std::uint8_t n = kModule;
    write(n, 0x1017, 0, 20, 2, on);
    write(n, 0x1016, 1, (std::uint32_t{kMaster} << 16) | 60u, 4, on);
    write(n, 0x1800, 1, 0x80000180u + n, 4, on);
    write(n, 0x1A00, 0, 0, 1, on);
    for (int g = 1; g <= in; ++g) write(n, 0x1A00, static_cast<std::uint8_t>(g), 0x60000008u | (static_cast<std::uint32_t>(g) << 8), 4, on);
    write(n, 0x1A00, 0, static_cast<std::uint32_t>(in), 1, on);
    write(n, 0x1800, 2, 254, 1, on);
    write(n, 0x1800, 3, 0, 2, on);
    write(n, 0x1800, 5, 100, 2, on);
    write(n, 0x1800, 1, 0x180u + n, 4, on);
    write(n, 0x1400, 1, 0x80000200u + n, 4, on);
    write(n, 0x1600, 0, 0, 1, on);
    for (int g = 1; g <= out; ++g) write(n, 0x1600, static_cast<std::uint8_t>(g), 0x62000008u | (static_cast<std::uint32_t>(g) << 8), 4, on);
    write(n, 0x1600, 0, static_cast<std::uint32_t>(out), 1, on);
    write(n, 0x1400, 2, 1, 1, on);
    write(n, 0x1400, 1, 0x200u + n, 4, on);
  }
  void start_all() {
    bus.inject(co::nmt(co::NmtCommand::kStart, 0));
    sim->poll(wall);
  }
  // One master cycle of 1 ms: the module's RPDO1 (if any), the master's
  // heartbeat every 20 ms (unless stopped), SYNC; what the bus carried back.
  std::vector<Frame> cycle(int outputs = -1) {
    if (outputs >= 0) bus.inject(Frame::make(0x200u + kModule, {static_cast<std::uint8_t>(outputs)}));
    if (heartbeat && cycles % 20 == 0) {
      bus.inject(co::heartbeat(kMaster, co::NmtState::kOperational));
      last_heartbeat = sim->clock();  // the drive clock the module stamps it with
    }
    bus.inject(co::sync_frame());
    wall += kMs;
    ++cycles;
    sim->poll(wall);
    return bus.take();
  }

  PlatformDescription platform;
  sim::Plant plant;
  FakeBus bus{"udp:/bus0"}, bus1{"udp:/bus1"};
  std::array<can::Transport*, 2> transports{};
  std::unique_ptr<DriveSimulator> sim;
  Recorder record;
  std::int64_t wall = 1000 * kMs;
  int cycles = 0;
  bool heartbeat = true;
  double last_heartbeat = 0.0;
};

// ------------------------------------------------------------------ a drive's 0x60FD in TPDO3

// The master maps TPDO3 of a drive to 0x60FD (type 254, event timer 100
// ms, inhibit 0) and starts it; a knob at 0.25 s reaches the positive limit
// switch of leg 2: TPDO3 carries bit 1 in the very cycle, and again 100 ms
// later unchanged; in between only TPDO1s.
TEST_F(SafetyLines, ADrivesInputBitReachesTpdo3AtTheNextSyncThenEvery100ms) {
  make({}, {knob("input@0.25:2:1")});
  const std::uint8_t n = 2;
  write(n, 0x1802, 1, 0x80000382, 4);
  write(n, 0x1A02, 0, 0, 1);
  write(n, 0x1A02, 1, 0x60FD0020, 4);
  write(n, 0x1A02, 0, 1, 1);
  write(n, 0x1802, 2, 254, 1);
  write(n, 0x1802, 3, 0, 2);
  write(n, 0x1802, 5, 100, 2);
  write(n, 0x1802, 1, 0x382, 4);
  EXPECT_EQ(read(n, 0x60FD, 0), 0u) << "healthy: every bit 0";
  start_all();
  auto first = test::with_id(bus.take(), 0x382);
  ASSERT_EQ(first.size(), 1u) << "the first value at NMT start";
  EXPECT_EQ(first[0], Frame::make(0x382, {0, 0, 0, 0}));
  std::vector<std::pair<double, std::uint32_t>> tpdo3;
  while (sim->sim_time() < 0.4 - 1e-9) {
    const double t = sim->sim_time();  // the cycle's SYNC time
    const auto out = cycle();
    EXPECT_EQ(test::with_id(out, 0x182).size(), 1u);
    for (const Frame& f : test::with_id(out, 0x382)) tpdo3.emplace_back(t, co::get_le(f.data.data(), 4));
    EXPECT_TRUE(test::with_id(out, 0x381).empty()) << "only the drive the master mapped";
  }
  // The cycle of SYNC t_k: the knob applies at its SYNC; an event timer
  // expiring at t_(k+1) fires in the timers after it (the drive clock is
  // already there), so in the cycle before: 99 ms after the one at start.
  ASSERT_EQ(tpdo3.size(), 4u);
  EXPECT_NEAR(tpdo3[0].first, 0.099, 1e-9);
  EXPECT_NEAR(tpdo3[1].first, 0.199, 1e-9);
  EXPECT_NEAR(tpdo3[2].first, 0.250, 1e-9) << "the knob's cycle";
  EXPECT_NEAR(tpdo3[3].first, 0.349, 1e-9) << "100 ms after the change";
  EXPECT_EQ(tpdo3[0].second, 0u);
  EXPECT_EQ(tpdo3[2].second, 0x2u);
  EXPECT_EQ(tpdo3[3].second, 0x2u);
  EXPECT_EQ(sim->drive(1).digital_inputs(), 0x2u);
}

// An emergency-stop chain: STO active (bit 31) on every drive at once.
TEST_F(SafetyLines, TheInputKnobOnEveryLeg) {
  make({}, {knob("input@0:all:31")});
  for (int i = 0; i < kLegs; ++i) EXPECT_EQ(sim->drive(i).digital_inputs(), 0x80000000u) << "leg " << i + 1;
  EXPECT_EQ(read(4, 0x60FD, 0), 0x80000000u);
}

// ------------------------------------------------------------------ the I/O module

TEST_F(SafetyLines, TheModuleBootsAndAnswersItsIdentityAndGroups) {
  make({{0, kModule, 2, 1}});
  const auto boot = bus.take();
  EXPECT_EQ(test::with_id(boot, 0x714).size(), 1u);
  EXPECT_EQ(test::with_id(boot, 0x714).at(0), Frame::make(0x714, {0x00}));
  EXPECT_EQ(boot.size(), 7u) << "six drives and the module";
  EXPECT_EQ(sdo(kModule, co::sdo_upload(kModule, 0x1000, 0)), Frame::make(0x594, {0x43, 0x00, 0x10, 0x00, 0x91, 0x01, 0x0F, 0x00}));
  EXPECT_EQ(read(kModule, 0x1018, 2), 0x401u);
  EXPECT_EQ(read(kModule, 0x1018, 4), kModule) << "serial number";
  EXPECT_EQ(sdo(kModule, co::sdo_upload(kModule, 0x6000, 0)), Frame::make(0x594, {0x4F, 0x00, 0x60, 0x00, 0x02, 0x00, 0x00, 0x00}));
  EXPECT_EQ(sdo(kModule, co::sdo_upload(kModule, 0x6000, 2)), Frame::make(0x594, {0x4F, 0x00, 0x60, 0x02, 0xFF, 0x00, 0x00, 0x00}))
      << "every line closed: healthy";
  EXPECT_EQ(read(kModule, 0x6200, 0), 1u);
  EXPECT_EQ(read(kModule, 0x6200, 1), 0u);
  EXPECT_EQ(read(kModule, 0x1017, 0), 20u);
  expect_abort(kModule, co::sdo_upload(kModule, 0x6000, 3), ab::kNoSubindex);
  expect_abort(kModule, co::sdo_upload(kModule, 0x6040, 0), ab::kNoObject);
  expect_abort(kModule, co::sdo_download(kModule, 0x6000, 1, 0, 1), ab::kReadOnly);
  expect_abort(kModule, co::sdo_download(kModule, 0x1000, 0, 0, 4), ab::kReadOnly);
  // The device name by segmented upload, as from a drive.
  EXPECT_EQ(sdo(kModule, co::sdo_upload(kModule, 0x1008, 0)), co::sdo_upload_reply_segmented(kModule, 0x1008, 0, 14));
  std::string name;
  for (bool toggle = false, last = false; !last; toggle = !toggle) {
    const co::Sdo s = co::decode_sdo(sdo(kModule, co::sdo_upload_segment_request(kModule, toggle)), true);
    ASSERT_EQ(s.kind, co::SdoKind::kUploadSegment);
    name.append(s.segment.begin(), s.segment.begin() + s.segment_len);
    last = s.last;
  }
  EXPECT_EQ(name, "stewart-io-sim");
  // Mapping what it does not have.
  write(kModule, 0x1800, 1, 0x80000194, 4);
  write(kModule, 0x1A00, 0, 0, 1);
  expect_abort(kModule, co::sdo_download(kModule, 0x1A00, 1, 0x60000308, 4), ab::kCannotMap);  // group 3 of 2
  expect_abort(kModule, co::sdo_download(kModule, 0x1A00, 1, 0x62000108, 4), ab::kCannotMap);  // an output in a TPDO
  expect_abort(kModule, co::sdo_download(kModule, 0x1A00, 1, 0x60000110, 4), ab::kCannotMap);  // 16 bits of an 8-bit group
  write(kModule, 0x1400, 1, 0x80000214, 4);
  write(kModule, 0x1600, 0, 0, 1);
  expect_abort(kModule, co::sdo_download(kModule, 0x1600, 1, 0x60000108, 4), ab::kCannotMap);  // an input in an RPDO
}

TEST_F(SafetyLines, AModuleWithoutOutputsHasNo6200AndNoRpdo) {
  make({{0, kModule, 1, 0}});
  expect_abort(kModule, co::sdo_upload(kModule, 0x6200, 0), ab::kNoObject);
  EXPECT_EQ(read(kModule, 0x1400, 1), 0x80000214u);
  EXPECT_EQ(read(kModule, 0x1800, 1), 0x00000194u) << "CiA 401's TPDO1, valid";
  EXPECT_EQ(read(kModule, 0x1800, 2), 255u);
}

// Mapped by the master, started: TPDO1 with both input groups at once,
// then only every 100 ms while nothing changes; a line opened by the knob
// at 0.25 s goes out in that cycle; heartbeats every 20 ms, "operational".
TEST_F(SafetyLines, InputsGoOutOnChangeAndAtTheEventTimer) {
  make({{0, kModule, 2, 1}}, {knob("io-input@0.25:20:2.3"), knob("io-input@0.32:20:2.3:1")});
  map_module(2, 1);
  start_all();
  auto first = test::with_id(bus.take(), 0x194);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0], Frame::make(0x194, {0xFF, 0xFF}));
  std::vector<std::pair<double, Frame>> tpdo1;
  std::vector<Frame> heartbeats;
  while (sim->sim_time() < 0.45 - 1e-9) {
    const double t = sim->sim_time();
    const auto out = cycle(0);
    for (const Frame& f : test::with_id(out, 0x194)) tpdo1.emplace_back(t, f);
    for (const Frame& f : test::with_id(out, 0x714)) heartbeats.push_back(f);
  }
  // In the cycle of SYNC t_k (an event timer due at t_(k+1) fires after
  // cycle k, the drive clock already there; a knob at its SYNC).
  ASSERT_EQ(tpdo1.size(), 5u);
  EXPECT_NEAR(tpdo1[0].first, 0.099, 1e-9);
  EXPECT_NEAR(tpdo1[1].first, 0.199, 1e-9);
  EXPECT_NEAR(tpdo1[2].first, 0.250, 1e-9);
  EXPECT_EQ(tpdo1[2].second, Frame::make(0x194, {0xFF, 0xF7})) << "group 2 line 3 opened";
  EXPECT_NEAR(tpdo1[3].first, 0.320, 1e-9);
  EXPECT_EQ(tpdo1[3].second, Frame::make(0x194, {0xFF, 0xFF})) << "closed again";
  EXPECT_NEAR(tpdo1[4].first, 0.419, 1e-9);
  EXPECT_GE(heartbeats.size(), 21u);
  EXPECT_LE(heartbeats.size(), 23u);
  for (const Frame& f : heartbeats) EXPECT_EQ(f, Frame::make(0x714, {0x05}));
  EXPECT_TRUE(test::with_id(bus.take(), 0x094).empty()) << "no EMCY while the master is there";
}

// RPDO1 type 1: taken at the SYNC after it, not on reception; the record
// says when and why.
TEST_F(SafetyLines, OutputsTakeEffectAtTheSyncAfterTheRpdo) {
  make({{0, kModule, 1, 2}});
  map_module(1, 2);
  start_all();
  cycle();
  ASSERT_EQ(record.rows.size(), 1u);
  EXPECT_EQ(record.rows[0].cause, SimulatedIoModule::OutputCause::kPowerOn);
  EXPECT_EQ(record.rows[0].outputs, 0u);
  bus.inject(Frame::make(0x214, {0x05, 0x80}));
  sim->poll(wall);
  EXPECT_EQ(sim->io_module(0).output(1), 0u) << "not before the SYNC";
  bus.inject(co::sync_frame());
  wall += kMs;
  sim->poll(wall);
  EXPECT_EQ(sim->io_module(0).output(1), 0x05u);
  EXPECT_EQ(sim->io_module(0).output(2), 0x80u);
  EXPECT_EQ(read(kModule, 0x6200, 2), 0x80u);
  ASSERT_EQ(record.rows.size(), 2u);
  EXPECT_EQ(record.rows[1].cause, SimulatedIoModule::OutputCause::kRpdo);
  EXPECT_EQ(record.rows[1].outputs, 0x8005u) << "group 1 in the low byte";
  EXPECT_EQ(record.rows[1].node, kModule);
  EXPECT_NEAR(record.rows[1].t, plant.time(), 1e-12) << "the time of the cycle that applied it";
  // Unchanged outputs: no new row.
  for (int k = 0; k < 10; ++k) {
    bus.inject(Frame::make(0x214, {0x05, 0x80}));
    cycle();
  }
  EXPECT_EQ(record.rows.size(), 2u);
}

// The master's heartbeat stops (its RPDOs and SYNCs go on): 3 x 20 ms
// after the last one the outputs are 0, EMCY 0x8130, and its RPDOs are not
// applied; the heartbeat back: EMCY 0x0000, the next RPDO applies again.
TEST_F(SafetyLines, OutputsDropWhenTheMastersHeartbeatStops) {
  make({{0, kModule, 1, 1}});
  map_module(1, 1);
  start_all();
  for (int k = 0; k < 40; ++k) cycle(0x03);
  ASSERT_EQ(sim->io_module(0).output(1), 0x03u);
  heartbeat = false;
  const double last = last_heartbeat;
  std::vector<Frame> emcy;
  double dropped = -1.0;
  for (int k = 0; k < 100; ++k) {
    const auto out = cycle(0x03);
    for (const Frame& f : test::with_id(out, 0x094)) emcy.push_back(f);
    if (dropped < 0.0 && sim->io_module(0).output(1) == 0) dropped = sim->clock();
  }
  ASSERT_GT(dropped, 0.0) << "the outputs never dropped";
  EXPECT_NEAR(dropped - last, 0.061, 0.0025) << "3 x 20 ms after the last heartbeat";
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(emcy[0], Frame::make(0x094, {0x30, 0x81, 0x11, 0, 0, 0, 0, 0}));
  EXPECT_TRUE(sim->io_module(0).master_lost());
  EXPECT_GT(sim->io_module(0).ignored_rpdos(), 30u);
  EXPECT_EQ(read(kModule, 0x1001, 0), 0x11u);
  expect_abort(kModule, co::sdo_download(kModule, 0x6200, 1, 1, 1), ab::kDeviceState);
  ASSERT_FALSE(record.rows.empty());
  EXPECT_EQ(record.rows.back().cause, SimulatedIoModule::OutputCause::kMasterLost);
  EXPECT_EQ(record.rows.back().outputs, 0u);
  // Back.
  heartbeat = true;
  cycles = 0;
  const auto out = cycle(0x03);
  EXPECT_EQ(test::with_id(out, 0x094), (std::vector<Frame>{Frame::make(0x094, {0, 0, 0, 0, 0, 0, 0, 0})}));
  EXPECT_EQ(sim->io_module(0).output(1), 0x03u) << "the RPDO of the cycle the heartbeat came back in";
  EXPECT_EQ(record.rows.back().cause, SimulatedIoModule::OutputCause::kRpdo);
}

TEST_F(SafetyLines, LeavingOperationalClearsTheOutputs) {
  make({{0, kModule, 1, 1}});
  map_module(1, 1);
  start_all();
  cycle(0x81);
  cycle(0x81);
  ASSERT_EQ(sim->io_module(0).output(1), 0x81u);
  bus.inject(co::nmt(co::NmtCommand::kEnterPreOperational, kModule));
  sim->poll(wall);
  EXPECT_EQ(sim->io_module(0).output(1), 0u);
  EXPECT_EQ(record.rows.back().cause, SimulatedIoModule::OutputCause::kNmt);
  bus.take();
  for (int k = 0; k < 300; ++k) {
    const auto out = cycle(0x81);
    EXPECT_TRUE(test::with_id(out, 0x194).empty()) << "no PDO in pre-operational";
  }
  EXPECT_EQ(sim->io_module(0).output(1), 0u) << "RPDOs are not taken in pre-operational";
}

TEST_F(SafetyLines, ASilentModuleSendsNothing) {
  make({{0, kModule, 1, 1}}, {knob("io-silent@0.05:20")});
  map_module(1, 1);
  start_all();
  int before = 0, after = 0;
  for (int k = 0; k < 300; ++k) {
    const double t = sim->sim_time();  // the knob applies in the cycle of SYNC t >= 0.05
    for (const Frame& f : cycle(0))
      if (co::classify(f.id).node == kModule) ++(t < 0.05 - 1e-9 ? before : after);
  }
  EXPECT_GT(before, 0) << "before the knob it spoke";
  EXPECT_EQ(after, 0) << "frames from the module after the knob";
  bus.inject(co::sdo_upload(kModule, 0x1000, 0));
  sim->poll(wall);
  EXPECT_TRUE(test::with_id(bus.take(), 0x594).empty());
  EXPECT_GT(sim->io_module(0).counters().suppressed, 10u);
}

// Silent from the start: the module the master finds missing.
TEST_F(SafetyLines, AModuleSilentAtZeroNeverAnswers) {
  make({{0, kModule, 1, 1}}, {knob("io-silent@0:20")});
  EXPECT_TRUE(test::with_id(bus.take(), 0x714).empty()) << "no boot-up";
  bus.inject(co::sdo_upload(kModule, 0x1000, 0));
  sim->poll(wall);
  EXPECT_TRUE(test::with_id(bus.take(), 0x594).empty());
}

// A module alone on its bus (no drive's SYNC to wait for): its RPDO is
// taken at that bus's SYNC at once, whatever the drives' bus does.
TEST_F(SafetyLines, OnABusWithoutDrivesItsSyncAppliesAtOnce) {
  make({{1, kModule, 1, 1}}, {}, 2);
  EXPECT_EQ(test::with_id(bus1.take(), 0x714).size(), 1u);
  EXPECT_TRUE(test::with_id(bus.take(), 0x714).empty());
  map_module(1, 1, &bus1);
  bus1.inject(co::nmt(co::NmtCommand::kStart, 0));
  sim->poll(wall);
  bus1.inject(Frame::make(0x214, {0x42}));
  bus1.inject(co::sync_frame());
  sim->poll(wall);
  EXPECT_EQ(sim->io_module(0).output(1), 0x42u);
  EXPECT_EQ(sim->counters().cycles, 0u) << "no drive cycle ran";
  EXPECT_EQ(sim->io_module_bus(0), 1);
}

// ------------------------------------------------------------------ the knobs' parser

TEST(ParseSafetyFault, AcceptsTheSafetyKinds) {
  FaultSpec f;
  std::string why;
  ASSERT_TRUE(parse_fault("input@1.5:3:31", f, why)) << why;
  EXPECT_EQ(f.kind, FaultSpec::Kind::kInput);
  EXPECT_DOUBLE_EQ(f.at, 1.5);
  EXPECT_EQ(f.leg, 2);
  EXPECT_EQ(f.bit, 31);
  EXPECT_TRUE(f.level);
  ASSERT_TRUE(parse_fault("input@2:6:0:0", f, why)) << why;
  EXPECT_EQ(f.leg, 5);
  EXPECT_EQ(f.bit, 0);
  EXPECT_FALSE(f.level);
  ASSERT_TRUE(parse_fault("input@0.5:all:31", f, why)) << why;
  EXPECT_EQ(f.leg, -1) << "every drive";
  EXPECT_EQ(f.bit, 31);
  ASSERT_TRUE(parse_fault("io-input@0.5:20:2.7", f, why)) << why;
  EXPECT_EQ(f.kind, FaultSpec::Kind::kIoInput);
  EXPECT_EQ(f.node, 20);
  EXPECT_EQ(f.group, 2);
  EXPECT_EQ(f.bit, 7);
  EXPECT_FALSE(f.level) << "default: the circuit opened";
  ASSERT_TRUE(parse_fault("io-input@0:127:8.0:1", f, why)) << why;
  EXPECT_EQ(f.node, 127);
  EXPECT_EQ(f.group, 8);
  EXPECT_TRUE(f.level);
  ASSERT_TRUE(parse_fault("io-silent@3:20", f, why)) << why;
  EXPECT_EQ(f.kind, FaultSpec::Kind::kIoSilent);
  EXPECT_EQ(f.node, 20);
  EXPECT_STREQ(to_string(FaultSpec::Kind::kIoSilent), "io-silent");
}

TEST(ParseSafetyFault, RejectsWithAPreciseReason) {
  FaultSpec f;
  std::string why;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"input@1", "input needs LEG and BIT (input@SECONDS:LEG|all:BIT[:LEVEL])"},
      {"input@1:2", "input needs LEG and BIT (input@SECONDS:LEG|all:BIT[:LEVEL])"},
      {"input@x:2:1", "time 'x' is not a number of seconds >= 0"},
      {"input@-1:2:1", "time '-1' is not a number of seconds >= 0"},
      {"input@1:7:1", "leg '7' must be 1..6 or all"},
      {"input@1:2:32", "bit '32' must be 0..31 (of 0x60FD)"},
      {"input@1:2:1:2", "level '2' must be 0 or 1"},
      {"input@1:2:1:1:1", "too many fields for input (input@SECONDS:LEG|all:BIT[:LEVEL])"},
      {"io-input@1:20", "io-input needs NODE and GROUP.BIT (io-input@SECONDS:NODE:GROUP.BIT[:LEVEL])"},
      {"io-input@1:0:1.0", "node '0' must be 1..127"},
      {"io-input@1:20:9.0", "line '9.0' must be GROUP.BIT, GROUP 1..8 (0x6000 sub-index), BIT 0..7"},
      {"io-input@1:20:1.8", "line '1.8' must be GROUP.BIT, GROUP 1..8 (0x6000 sub-index), BIT 0..7"},
      {"io-input@1:20:3", "line '3' must be GROUP.BIT, GROUP 1..8 (0x6000 sub-index), BIT 0..7"},
      {"io-input@1:20:1.0:x", "level 'x' must be 0 or 1"},
      {"io-silent@1", "io-silent needs NODE (io-silent@SECONDS:NODE)"},
      {"io-silent@1:20:1", "too many fields for io-silent (io-silent@SECONDS:NODE)"},
      {"io-silent@1:200", "node '200' must be 1..127"},
  };
  for (const auto& [text, message] : cases) {
    EXPECT_FALSE(parse_fault(text, f, why)) << text;
    EXPECT_EQ(why, message) << text;
  }
}

}  // namespace
}  // namespace stewart::drive_sim

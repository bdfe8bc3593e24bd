// SimulatedDrive on its own: SDO server replies byte for byte, the CiA 301
// re-mapping sequence and its aborts, NMT boot-up / heartbeat / start / stop,
// PDOs only in operational, the power state machine through RPDO
// controlwords, EMCY frames, the communication watchdogs and the fault knobs
// as they show on the bus.
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <numbers>

#include "drive_sim/fake_bus.hpp"
#include "stewart/canopen/cia402.hpp"
#include "stewart/canopen/eds.hpp"
#include "stewart/drive_sim/drive.hpp"

namespace stewart::drive_sim {
namespace {

using can::Frame;
using test::RecordingSink;
namespace co = canopen;
namespace ab = canopen::abort;

constexpr std::uint8_t kNode = 3;

Frame bytes(std::uint32_t id, std::initializer_list<std::uint8_t> b) { return Frame::make(id, b); }

class DriveTest : public ::testing::Test {
 protected:
  DriveTest() : drive(settings(), sink) { drive.power_on(0.0); }
  static DriveSettings settings() {
    DriveSettings s;
    s.node = kNode;
    s.heartbeat_ms = 20;
    s.sync_period = 1e-3;
    return s;
  }
  // One SDO request, the one reply.
  Frame request(const Frame& f) {
    sink.frames.clear();
    drive.on_frame(f, now);
    EXPECT_EQ(sink.frames.size(), 1u) << "one reply per request";
    return sink.frames.empty() ? Frame{} : sink.frames.back();
  }
  Frame upload(std::uint16_t index, std::uint8_t sub) { return request(co::sdo_upload(kNode, index, sub)); }
  Frame download(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) {
    return request(co::sdo_download(kNode, index, sub, value, size));
  }
  void expect_ok_download(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) {
    const Frame r = download(index, sub, value, size);
    EXPECT_EQ(r, co::sdo_download_reply(kNode, index, sub)) << std::hex << index << " sub " << int(sub) << " = " << value;
  }
  void expect_abort(const Frame& r, std::uint16_t index, std::uint8_t sub, std::uint32_t code) {
    EXPECT_EQ(r, co::sdo_abort(kNode, index, sub, code, true)) << std::hex << "0x" << index << " sub " << int(sub) << ": expected abort 0x" << code;
  }
  std::uint32_t read(std::uint16_t index, std::uint8_t sub) {
    std::uint32_t v = 0;
    std::uint8_t size = 0;
    EXPECT_EQ(drive.read_object(index, sub, v, size), 0u);
    return v;
  }
  void start() {
    drive.on_frame(co::nmt(co::NmtCommand::kStart, kNode), now);
    ASSERT_EQ(drive.nmt_state(), co::NmtState::kOperational);
  }
  void rpdo(std::uint16_t cw, std::int16_t torque) {
    Frame f = bytes(0x200 + kNode, {static_cast<std::uint8_t>(cw), static_cast<std::uint8_t>(cw >> 8), static_cast<std::uint8_t>(torque),
                                    static_cast<std::uint8_t>(static_cast<std::uint16_t>(torque) >> 8)});
    drive.on_frame(f, now);
  }
  // One cycle: RPDO before SYNC k, SYNC k, sample and transmit; returns what went out.
  std::vector<Frame> cycle(std::uint16_t cw, std::int16_t torque, double l = 2.0) {
    sink.frames.clear();
    rpdo(cw, torque);
    drive.on_sync(now);
    const LegSample s{l, 0.0, 0.0};
    drive.actuator_force(s, now);
    drive.transmit(s, now);
    now += 1e-3;
    return sink.take();
  }
  void enable() {
    start();
    ASSERT_EQ(drive.write_object(co::od::kModesOfOperation, 0, 10, 1, now), 0u);
    cycle(co::controlword::kShutdown, 0);
    cycle(co::controlword::kSwitchOn, 0);
    cycle(co::controlword::kEnableOperation, 0);
    ASSERT_EQ(drive.power_state(), co::PowerState::kOperationEnabled);
  }

  RecordingSink sink;
  SimulatedDrive drive;
  double now = 0.0;
};

// ------------------------------------------------------------------ boot, NMT, heartbeat

TEST_F(DriveTest, PowerOnSendsBootUpThenHeartbeatsInPreOperational) {
  RecordingSink s;
  SimulatedDrive d(settings(), s);
  d.power_on(1.0);
  ASSERT_EQ(s.frames.size(), 1u);
  EXPECT_EQ(s.frames[0], bytes(0x703, {0x00}));
  EXPECT_EQ(d.nmt_state(), co::NmtState::kPreOperational);
  d.tick(1.019);
  EXPECT_EQ(s.frames.size(), 1u);
  d.tick(1.020);
  ASSERT_EQ(s.frames.size(), 2u);
  EXPECT_EQ(s.frames[1], bytes(0x703, {0x7F}));
  d.tick(1.040);
  EXPECT_EQ(s.frames.size(), 3u);
}

TEST_F(DriveTest, NmtStartStopPreOperationalAndHeartbeatStates) {
  sink.frames.clear();
  drive.on_frame(bytes(0x000, {0x01, kNode}), 0.0);
  EXPECT_EQ(drive.nmt_state(), co::NmtState::kOperational);
  drive.tick(0.02);
  ASSERT_FALSE(sink.frames.empty());
  EXPECT_EQ(sink.frames.back(), bytes(0x703, {0x05}));
  drive.on_frame(bytes(0x000, {0x02, 0x00}), 0.02);  // stop, all nodes
  EXPECT_EQ(drive.nmt_state(), co::NmtState::kStopped);
  drive.tick(0.04);
  EXPECT_EQ(sink.frames.back(), bytes(0x703, {0x04}));
  // Not for us: ignored.
  drive.on_frame(bytes(0x000, {0x80, 0x05}), 0.04);
  EXPECT_EQ(drive.nmt_state(), co::NmtState::kStopped);
  drive.on_frame(bytes(0x000, {0x80, kNode}), 0.04);
  EXPECT_EQ(drive.nmt_state(), co::NmtState::kPreOperational);
}

TEST_F(DriveTest, ResetCommunicationBootsAgainWithDefaultCommunicationObjects) {
  expect_ok_download(co::od::kProducerHeartbeat, 0, 100, 2);
  sink.frames.clear();
  drive.on_frame(co::nmt(co::NmtCommand::kResetCommunication, kNode), 0.5);
  ASSERT_EQ(sink.frames.size(), 1u);
  EXPECT_EQ(sink.frames[0], bytes(0x703, {0x00}));
  EXPECT_EQ(drive.nmt_state(), co::NmtState::kPreOperational);
  EXPECT_EQ(read(co::od::kProducerHeartbeat, 0), 20u);
}

// The knob the master's tests use for a drive that lacks an object or
// refuses a value: both transfers abort with the given code until lifted.
TEST_F(DriveTest, ARefusedObjectAbortsUntilLifted) {
  drive.refuse_object(0x6060, 0, co::abort::kValueRange);
  expect_abort(download(0x6060, 0, 10, 1), 0x6060, 0, co::abort::kValueRange);
  expect_abort(upload(0x6060, 0), 0x6060, 0, co::abort::kValueRange);
  EXPECT_EQ(upload(0x1000, 0), co::sdo_upload_reply(kNode, 0x1000, 0, 0x00020192, 4)) << "other objects answer";
  drive.refuse_object(0x6060, 0, 0);
  expect_ok_download(0x6060, 0, 10, 1);
}

// 0x1008 is longer than 4 bytes: a segmented upload, segments of 7 bytes
// with the toggle alternating; a repeated toggle aborts with 0x05030000.
TEST_F(DriveTest, TheDeviceNameIsASegmentedUpload) {
  EXPECT_EQ(upload(0x1008, 0), co::sdo_upload_reply_segmented(kNode, 0x1008, 0, 17));
  std::string name;
  bool toggle = false;
  for (int k = 0; k < 3; ++k) {
    const co::Sdo s = co::decode_sdo(request(co::sdo_upload_segment_request(kNode, toggle)), true);
    ASSERT_EQ(s.kind, co::SdoKind::kUploadSegment);
    EXPECT_EQ(s.toggle, toggle);
    EXPECT_EQ(s.last, k == 2);
    name.append(s.segment.begin(), s.segment.begin() + s.segment_len);
    toggle = !toggle;
  }
  EXPECT_EQ(name, "stewart-drive-sim");
  // Done: another segment request is out of place.
  expect_abort(request(co::sdo_upload_segment_request(kNode, false)), 0x1008, 0, co::abort::kBadCommand);
  // The toggle must alternate.
  upload(0x1008, 0);
  request(co::sdo_upload_segment_request(kNode, false));
  expect_abort(request(co::sdo_upload_segment_request(kNode, false)), 0x1008, 0, co::abort::kToggle);
}

TEST_F(DriveTest, StoppedDriveAnswersNoSdo) {
  drive.on_frame(co::nmt(co::NmtCommand::kStop, kNode), 0.0);
  sink.frames.clear();
  drive.on_frame(co::sdo_upload(kNode, 0x1000, 0), 0.0);
  EXPECT_TRUE(sink.frames.empty());
}

// ------------------------------------------------------------------ SDO upload, every object

TEST_F(DriveTest, UploadsByteForByte) {
  EXPECT_EQ(upload(0x1000, 0), bytes(0x583, {0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}));
  EXPECT_EQ(upload(0x1001, 0), bytes(0x583, {0x4F, 0x01, 0x10, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x1005, 0), bytes(0x583, {0x43, 0x05, 0x10, 0x00, 0x80, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x1006, 0), bytes(0x583, {0x43, 0x06, 0x10, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x1016, 0), bytes(0x583, {0x4F, 0x16, 0x10, 0x00, 0x01, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x1016, 1), bytes(0x583, {0x43, 0x16, 0x10, 0x01, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x1017, 0), bytes(0x583, {0x4B, 0x17, 0x10, 0x00, 0x14, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x1018, 0), bytes(0x583, {0x4F, 0x18, 0x10, 0x00, 0x04, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x1018, 1), bytes(0x583, {0x43, 0x18, 0x10, 0x01, 0x57, 0x54, 0x53, 0x00}));
  EXPECT_EQ(upload(0x1018, 4), bytes(0x583, {0x43, 0x18, 0x10, 0x04, kNode, 0x00, 0x00, 0x00}));
  // PDO communication and mapping: the defaults of docs/can-backend.md.
  EXPECT_EQ(upload(0x1400, 0), bytes(0x583, {0x4F, 0x00, 0x14, 0x00, 0x02, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x1400, 1), bytes(0x583, {0x43, 0x00, 0x14, 0x01, 0x03, 0x02, 0x00, 0x00}));
  EXPECT_EQ(upload(0x1400, 2), bytes(0x583, {0x4F, 0x00, 0x14, 0x02, 0x01, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x1401, 1), bytes(0x583, {0x43, 0x01, 0x14, 0x01, 0x03, 0x03, 0x00, 0x80}));
  EXPECT_EQ(upload(0x1600, 0), bytes(0x583, {0x4F, 0x00, 0x16, 0x00, 0x02, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x1600, 1), bytes(0x583, {0x43, 0x00, 0x16, 0x01, 0x10, 0x00, 0x40, 0x60}));
  EXPECT_EQ(upload(0x1600, 2), bytes(0x583, {0x43, 0x00, 0x16, 0x02, 0x10, 0x00, 0x71, 0x60}));
  EXPECT_EQ(upload(0x1800, 0), bytes(0x583, {0x4F, 0x00, 0x18, 0x00, 0x05, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x1800, 1), bytes(0x583, {0x43, 0x00, 0x18, 0x01, 0x83, 0x01, 0x00, 0x00}));
  EXPECT_EQ(upload(0x1801, 1), bytes(0x583, {0x43, 0x01, 0x18, 0x01, 0x83, 0x02, 0x00, 0x80}));  // TPDO2 off (velocity_pdo)
  EXPECT_EQ(upload(0x1802, 1), bytes(0x583, {0x43, 0x02, 0x18, 0x01, 0x83, 0x03, 0x00, 0x80}));
  EXPECT_EQ(upload(0x1A00, 0), bytes(0x583, {0x4F, 0x00, 0x1A, 0x00, 0x03, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x1A00, 1), bytes(0x583, {0x43, 0x00, 0x1A, 0x01, 0x10, 0x00, 0x41, 0x60}));
  EXPECT_EQ(upload(0x1A00, 2), bytes(0x583, {0x43, 0x00, 0x1A, 0x02, 0x20, 0x00, 0x64, 0x60}));
  EXPECT_EQ(upload(0x1A00, 3), bytes(0x583, {0x43, 0x00, 0x1A, 0x03, 0x10, 0x00, 0x77, 0x60}));
  EXPECT_EQ(upload(0x1A00, 4), bytes(0x583, {0x43, 0x00, 0x1A, 0x04, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x1A01, 0), bytes(0x583, {0x4F, 0x01, 0x1A, 0x00, 0x01, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x1A01, 1), bytes(0x583, {0x43, 0x01, 0x1A, 0x01, 0x20, 0x00, 0x6C, 0x60}));
  // CiA 402 objects.
  EXPECT_EQ(upload(0x603F, 0), bytes(0x583, {0x4B, 0x3F, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x6040, 0), bytes(0x583, {0x4B, 0x40, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x6041, 0), bytes(0x583, {0x4B, 0x41, 0x60, 0x00, 0x60, 0x02, 0x00, 0x00}));  // switch on disabled, remote
  EXPECT_EQ(upload(0x6060, 0), bytes(0x583, {0x4F, 0x60, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x6061, 0), bytes(0x583, {0x4F, 0x61, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x6064, 0), bytes(0x583, {0x43, 0x64, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x606C, 0), bytes(0x583, {0x43, 0x6C, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x6071, 0), bytes(0x583, {0x4B, 0x71, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x6072, 0), bytes(0x583, {0x4B, 0x72, 0x60, 0x00, 0xB8, 0x0B, 0x00, 0x00}));  // 3000
  EXPECT_EQ(upload(0x6076, 0), bytes(0x583, {0x43, 0x76, 0x60, 0x00, 0x10, 0x27, 0x00, 0x00}));  // 10000 mN m
  EXPECT_EQ(upload(0x6077, 0), bytes(0x583, {0x4B, 0x77, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x6502, 0), bytes(0x583, {0x43, 0x02, 0x65, 0x00, 0xA0, 0x03, 0x00, 0x00}));  // homing, CSP, CSV, CST
}

TEST_F(DriveTest, DownloadsByteForByteAndReadBack) {
  EXPECT_EQ(request(bytes(0x603, {0x2B, 0x17, 0x10, 0x00, 0x32, 0x00, 0x00, 0x00})),
            bytes(0x583, {0x60, 0x17, 0x10, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(read(0x1017, 0), 50u);
  expect_ok_download(0x1016, 1, (127u << 16) | 60u, 4);
  EXPECT_EQ(read(0x1016, 1), 0x007F003Cu);
  expect_ok_download(0x1006, 0, 1000, 4);
  EXPECT_EQ(drive.sync_period(), 1e-3);
  expect_ok_download(0x1005, 0, 0x80, 4);
  EXPECT_EQ(request(bytes(0x603, {0x2F, 0x60, 0x60, 0x00, 0x0A, 0x00, 0x00, 0x00})),
            bytes(0x583, {0x60, 0x60, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(upload(0x6061, 0), bytes(0x583, {0x4F, 0x61, 0x60, 0x00, 0x0A, 0x00, 0x00, 0x00}));
  expect_ok_download(0x6072, 0, 2000, 2);
  EXPECT_EQ(read(0x6072, 0), 2000u);
  expect_ok_download(0x6071, 0, static_cast<std::uint16_t>(-250), 2);
  EXPECT_EQ(read(0x6071, 0), 0xFF06u);
  // Size not indicated (0x22): taken as the object's size.
  EXPECT_EQ(request(bytes(0x603, {0x22, 0x72, 0x60, 0x00, 0xE8, 0x03, 0x00, 0x00})),
            bytes(0x583, {0x60, 0x72, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(read(0x6072, 0), 1000u);
  // Controlword by SDO acts on the power machine.
  expect_ok_download(0x6040, 0, co::controlword::kShutdown, 2);
  EXPECT_EQ(drive.power_state(), co::PowerState::kReadyToSwitchOn);
}

// ------------------------------------------------------------------ SDO aborts

TEST_F(DriveTest, EveryAbortByteForByte) {
  // No such object.
  EXPECT_EQ(upload(0x2100, 0), bytes(0x583, {0x80, 0x00, 0x21, 0x00, 0x00, 0x00, 0x02, 0x06}));
  expect_abort(upload(0x1404, 1), 0x1404, 1, ab::kNoObject);
  expect_abort(download(0x60B1, 0, 1, 1), 0x60B1, 0, ab::kNoObject);
  // No such sub-index.
  EXPECT_EQ(upload(0x1000, 1), bytes(0x583, {0x80, 0x00, 0x10, 0x01, 0x11, 0x00, 0x09, 0x06}));
  expect_abort(upload(0x1018, 5), 0x1018, 5, ab::kNoSubindex);
  expect_abort(upload(0x1600, 9), 0x1600, 9, ab::kNoSubindex);
  expect_abort(upload(0x1400, 3), 0x1400, 3, ab::kNoSubindex);
  // Read-only.
  EXPECT_EQ(download(0x1000, 0, 0, 4), bytes(0x583, {0x80, 0x00, 0x10, 0x00, 0x02, 0x00, 0x01, 0x06}));
  for (std::uint16_t ro : std::initializer_list<std::uint16_t>{0x1001, 0x603F, 0x6041, 0x6061, 0x6064, 0x606C, 0x6076, 0x6077, 0x6502}) {
    std::uint32_t v = 0;
    std::uint8_t size = 0;
    ASSERT_EQ(drive.read_object(ro, 0, v, size), 0u);
    expect_abort(download(ro, 0, 0, size), ro, 0, ab::kReadOnly);
  }
  expect_abort(download(0x1018, 1, 0, 4), 0x1018, 1, ab::kReadOnly);
  // Value range: modes other than CST, a SYNC COB-ID this drive does not use, a bad transmission type.
  EXPECT_EQ(download(0x6060, 0, 8, 1), bytes(0x583, {0x80, 0x60, 0x60, 0x00, 0x30, 0x00, 0x09, 0x06}));
  expect_abort(download(0x6060, 0, 1, 1), 0x6060, 0, ab::kValueRange);
  expect_abort(download(0x1005, 0, 0x40000080, 4), 0x1005, 0, ab::kValueRange);
  expect_abort(download(0x1800, 2, 250, 1), 0x1800, 2, ab::kValueRange);
  expect_abort(download(0x1016, 1, 0x01800014, 4), 0x1016, 1, ab::kValueRange);  // node 128
  // Wrong length.
  EXPECT_EQ(download(0x6040, 0, 6, 4), bytes(0x583, {0x80, 0x40, 0x60, 0x00, 0x10, 0x00, 0x07, 0x06}));
  expect_abort(download(0x1017, 0, 20, 1), 0x1017, 0, ab::kLengthMismatch);
  // Not allowed in the current NMT state: PDO parameters in operational.
  start();
  EXPECT_EQ(download(0x1A00, 0, 0, 1), bytes(0x583, {0x80, 0x00, 0x1A, 0x00, 0x22, 0x00, 0x00, 0x08}));
  expect_abort(download(0x1400, 1, 0x80000203, 4), 0x1400, 1, ab::kDeviceState);
  // Segmented download initiate (0x21): not supported.
  EXPECT_EQ(request(bytes(0x603, {0x21, 0x00, 0x10, 0x00, 0x0A, 0x00, 0x00, 0x00})),
            bytes(0x583, {0x80, 0x00, 0x10, 0x00, 0x01, 0x00, 0x04, 0x05}));
}

// ------------------------------------------------------------------ re-mapping

TEST_F(DriveTest, RemappingSequenceIsHonouredInTheTpdoBytes) {
  // TPDO1 = statusword + torque actual + modes display (5 bytes).
  expect_ok_download(0x1800, 1, 0x80000183, 4);  // invalid
  expect_ok_download(0x1A00, 0, 0, 1);            // count 0
  expect_ok_download(0x1A00, 1, 0x60410010, 4);
  expect_ok_download(0x1A00, 2, 0x60770010, 4);
  expect_ok_download(0x1A00, 3, 0x60610008, 4);
  expect_ok_download(0x1A00, 0, 3, 1);
  expect_ok_download(0x1800, 1, 0x00000183, 4);  // valid
  // TPDO2 off.
  expect_ok_download(0x1801, 1, 0x80000283, 4);
  expect_ok_download(0x6060, 0, 10, 1);
  start();
  const LegSample s{2.0, 0.0, -3.0 * DriveScaling{}.newtons_per_permille() * 100.0};  // -300 (0.1 %)
  drive.on_sync(0.0);
  sink.frames.clear();
  drive.transmit(s, 0.0);
  ASSERT_EQ(sink.frames.size(), 1u);
  EXPECT_EQ(sink.frames[0], bytes(0x183, {0x60, 0x02, 0xD4, 0xFE, 0x0A}));  // switch on disabled, -300, mode 10
}

TEST_F(DriveTest, RemappedRpdoIsUnpackedByItsMapping) {
  // RPDO1 = target torque first, then controlword.
  expect_ok_download(0x1400, 1, 0x80000203, 4);
  expect_ok_download(0x1600, 0, 0, 1);
  expect_ok_download(0x1600, 1, 0x60710010, 4);
  expect_ok_download(0x1600, 2, 0x60400010, 4);
  expect_ok_download(0x1600, 0, 2, 1);
  expect_ok_download(0x1400, 1, 0x00000203, 4);
  start();
  drive.on_frame(bytes(0x203, {0x2C, 0x01, 0x06, 0x00}), now);  // torque 300, shutdown
  drive.on_sync(now);
  EXPECT_EQ(drive.target_torque(), 300);
  EXPECT_EQ(drive.power_state(), co::PowerState::kReadyToSwitchOn);
}

TEST_F(DriveTest, RemappingAborts) {
  // Mapping while the PDO is valid.
  expect_abort(download(0x1A00, 0, 0, 1), 0x1A00, 0, ab::kDeviceState);
  expect_abort(download(0x1600, 1, 0x60400010, 4), 0x1600, 1, ab::kDeviceState);
  expect_ok_download(0x1800, 1, 0x80000183, 4);
  // An entry while the count is not 0.
  expect_abort(download(0x1A00, 1, 0x60410010, 4), 0x1A00, 1, ab::kDeviceState);
  expect_ok_download(0x1A00, 0, 0, 1);
  // Unmappable: not a TPDO object, no such object, wrong length.
  expect_abort(download(0x1A00, 1, 0x60400010, 4), 0x1A00, 1, ab::kCannotMap);
  expect_abort(download(0x1A00, 1, 0x20000010, 4), 0x1A00, 1, ab::kCannotMap);
  expect_abort(download(0x1A00, 1, 0x60410020, 4), 0x1A00, 1, ab::kCannotMap);
  expect_abort(download(0x1A00, 1, 0x10000020, 4), 0x1A00, 1, ab::kCannotMap);  // device type: not mappable
  // Too long: three 32-bit objects = 96 bits.
  expect_ok_download(0x1A00, 1, 0x60640020, 4);
  expect_ok_download(0x1A00, 2, 0x606C0020, 4);
  expect_ok_download(0x1A00, 3, 0x60640020, 4);
  EXPECT_EQ(download(0x1A00, 0, 3, 1), bytes(0x583, {0x80, 0x00, 0x1A, 0x00, 0x42, 0x00, 0x04, 0x06}));
  // More than 8 entries.
  expect_abort(download(0x1A00, 0, 9, 1), 0x1A00, 0, ab::kValueRange);
  // A count beyond the entries written: entry 4 is empty.
  expect_abort(download(0x1A00, 0, 4, 1), 0x1A00, 0, ab::kCannotMap);
  expect_ok_download(0x1A00, 0, 2, 1);
  // The COB-ID of a valid PDO cannot change; restricted identifiers are refused.
  expect_ok_download(0x1800, 1, 0x00000183, 4);
  expect_abort(download(0x1800, 1, 0x00000185, 4), 0x1800, 1, ab::kValueRange);
  expect_ok_download(0x1800, 1, 0x80000183, 4);
  expect_abort(download(0x1800, 1, 0x00000603, 4), 0x1800, 1, ab::kValueRange);
  expect_abort(download(0x1800, 1, 0x20000183, 4), 0x1800, 1, ab::kValueRange);  // 29-bit
  // RPDO side: a TPDO object is not mappable into an RPDO.
  expect_ok_download(0x1400, 1, 0x80000203, 4);
  expect_ok_download(0x1600, 0, 0, 1);
  expect_abort(download(0x1600, 1, 0x60410010, 4), 0x1600, 1, ab::kCannotMap);
}

// ------------------------------------------------------------------ PDOs and the power machine

TEST_F(DriveTest, PdosOnlyInOperational) {
  // Pre-operational: RPDOs ignored, no TPDOs.
  auto out = cycle(co::controlword::kShutdown, 100);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(drive.power_state(), co::PowerState::kSwitchOnDisabled);
  start();
  out = cycle(co::controlword::kShutdown, 100);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 0x183u);
  EXPECT_EQ(out[0].len, 8u);
  EXPECT_EQ(drive.power_state(), co::PowerState::kReadyToSwitchOn);
  drive.on_frame(co::nmt(co::NmtCommand::kStop, kNode), now);
  out = cycle(co::controlword::kSwitchOn, 100);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(drive.power_state(), co::PowerState::kReadyToSwitchOn);
}

TEST_F(DriveTest, RpdoTakesEffectAtTheNextSyncNotOnReception) {
  start();
  rpdo(co::controlword::kShutdown, 0);
  EXPECT_EQ(drive.power_state(), co::PowerState::kSwitchOnDisabled);
  drive.on_sync(now);
  EXPECT_EQ(drive.power_state(), co::PowerState::kReadyToSwitchOn);
}

TEST_F(DriveTest, PowerStateMachineThroughRpdoControlwords) {
  start();
  expect_ok_download(0x6060, 0, 10, 1);
  const LegSample s{2.0, 0.0, 0.0};
  auto status = [&](const std::vector<Frame>& out) {
    EXPECT_FALSE(out.empty());
    return out.empty() ? 0 : static_cast<int>(co::get_le(&out[0].data[0], 2));
  };
  (void)s;
  EXPECT_EQ(status(cycle(0x0006, 0)), 0x0231);  // ready to switch on
  EXPECT_EQ(status(cycle(0x0007, 0)), 0x0233);  // switched on
  EXPECT_EQ(status(cycle(0x000F, 0)), 0x1237);  // operation enabled, torque followed
  EXPECT_EQ(drive.mechanics(), Mechanics::kTorque);
  EXPECT_EQ(status(cycle(0x0002, 0)), 0x0217);  // quick stop active
  EXPECT_EQ(drive.mechanics(), Mechanics::kHold);
  EXPECT_EQ(status(cycle(0x0000, 0)), 0x0260);  // switch on disabled
  EXPECT_EQ(drive.mechanics(), Mechanics::kBrake);
}

TEST_F(DriveTest, TorqueScalingAndFeedbackScaling) {
  enable();
  const double fpp = 10.0 / 1000.0 * 2.0 * std::numbers::pi * 0.9 / 0.01;
  EXPECT_NEAR(DriveScaling{}.newtons_per_permille(), fpp, 1e-12);
  cycle(0x000F, 1234);
  EXPECT_NEAR(drive.actuator_force({2.0, 0.0, 0.0}, now), 1234 * fpp, 1e-9);
  cycle(0x000F, -4000);  // saturated to 0x6072 = 3000
  EXPECT_NEAR(drive.actuator_force({2.0, 0.0, 0.0}, now), -3000 * fpp, 1e-9);
  // Feedback: position from zero_offset 0 in counts, velocity in counts/s, torque in 0.1 %.
  sink.frames.clear();
  drive.on_sync(now);
  drive.transmit({0.5, -0.01, 100.5 * fpp}, now);
  ASSERT_EQ(sink.frames.size(), 1u);  // TPDO1: statusword, position, torque
  EXPECT_EQ(static_cast<std::int32_t>(co::get_le(&sink.frames[0].data[2], 4)), 6553600);
  EXPECT_EQ(static_cast<std::int16_t>(co::get_le(&sink.frames[0].data[6], 2)), 101);
  EXPECT_EQ(static_cast<std::int32_t>(read(0x606C, 0)), -131072);
}

// ------------------------------------------------------------------ faults

TEST_F(DriveTest, DriveFaultEmcyStatuswordAndResetEdge) {
  enable();
  sink.frames.clear();
  drive.raise_fault(0x2310, false);
  ASSERT_EQ(sink.frames.size(), 1u);
  EXPECT_EQ(sink.frames[0], bytes(0x083, {0x10, 0x23, 0x03, 0, 0, 0, 0, 0}));  // code, error register generic + current
  auto out = cycle(0x000F, 0);
  EXPECT_EQ(drive.power_state(), co::PowerState::kFault);
  EXPECT_EQ(co::get_le(&out[0].data[0], 2) & co::statusword::kFault, co::statusword::kFault);
  EXPECT_EQ(read(0x603F, 0), 0x2310u);
  EXPECT_EQ(drive.mechanics(), Mechanics::kOff);  // power stage off at once; its brake holds (at once here: no engage delay)
  // The reset acts on the rising edge of bit 7 only.
  cycle(0x0080, 0);
  EXPECT_EQ(drive.power_state(), co::PowerState::kSwitchOnDisabled) << "0x000F then 0x0080 is an edge";
  drive.raise_fault(0x2310, false);
  cycle(0x0080, 0);
  cycle(0x0080, 0);
  EXPECT_EQ(drive.power_state(), co::PowerState::kFault) << "bit 7 held: no edge";
  sink.frames.clear();
  cycle(0x0000, 0);
  out = cycle(0x0080, 0);
  EXPECT_EQ(drive.power_state(), co::PowerState::kSwitchOnDisabled);
  const auto emcy = test::with_id(out, 0x083);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(emcy[0], bytes(0x083, {0x00, 0x00, 0x00, 0, 0, 0, 0, 0}));  // error reset
  EXPECT_EQ(read(0x603F, 0), 0u);
}

TEST_F(DriveTest, PersistentDriveFaultSurvivesTheResetEdge) {
  enable();
  drive.raise_fault(0x4310, true);
  cycle(0x0000, 0);
  cycle(0x0080, 0);
  cycle(0x0000, 0);
  cycle(0x0080, 0);
  EXPECT_EQ(drive.power_state(), co::PowerState::kFault);
  EXPECT_EQ(read(0x1001, 0), 0x09u);  // generic + temperature
}

TEST_F(DriveTest, MasterHeartbeatLossSendsEmcy8130AndQuickStops) {
  expect_ok_download(0x1016, 1, (127u << 16) | 60u, 4);
  enable();
  drive.on_frame(co::heartbeat(127, co::NmtState::kOperational), now);
  const double seen = now;
  sink.frames.clear();
  for (int k = 0; k < 59; ++k) cycle(0x000F, 0);
  EXPECT_TRUE(test::with_id(sink.frames, 0x083).empty());
  std::vector<Frame> all;
  while (now - seen < 0.065) {
    auto out = cycle(0x000F, 0);
    all.insert(all.end(), out.begin(), out.end());
  }
  const auto emcy = test::with_id(all, 0x083);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(emcy[0], bytes(0x083, {0x30, 0x81, 0x11, 0, 0, 0, 0, 0}));
  EXPECT_EQ(drive.power_state(), co::PowerState::kQuickStopActive);
  EXPECT_EQ(drive.mechanics(), Mechanics::kHold);
  // Enable operation does not take it out of the stop; after the hold it is disabled.
  for (int k = 0; k < 60; ++k) cycle(0x000F, 0);
  EXPECT_EQ(drive.power_state(), co::PowerState::kSwitchOnDisabled);
}

// Node guarding (CiA 301): with its heartbeat off the drive answers each
// guard request with its state and a toggling bit 7; life guarding, armed
// by the first request, sends EMCY 0x8130 and quick-stops when requests stop
// for guard time x life time factor (20 ms x 3).
TEST_F(DriveTest, NodeGuardingAnswersWithAToggleAndLifeGuardingStopsTheDrive) {
  expect_ok_download(0x1017, 0, 0, 2);
  expect_ok_download(0x100C, 0, 20, 2);
  expect_ok_download(0x100D, 0, 3, 1);
  enable();
  sink.frames.clear();
  drive.on_frame(co::guard_request(kNode), now);
  drive.on_frame(co::guard_request(kNode), now);
  const auto replies = test::with_id(sink.frames, 0x700 + kNode);
  ASSERT_EQ(replies.size(), 2u);
  EXPECT_EQ(replies[0], bytes(0x700 + kNode, {0x05}));
  EXPECT_EQ(replies[1], bytes(0x700 + kNode, {0x85}));
  std::uint8_t node = 0;
  co::NmtState st{};
  ASSERT_TRUE(co::decode_heartbeat(replies[1], node, st));
  EXPECT_EQ(st, co::NmtState::kOperational);
  const double seen = now;
  sink.frames.clear();
  for (int k = 0; k < 55; ++k) cycle(0x000F, 0);
  EXPECT_TRUE(test::with_id(sink.frames, 0x080 + kNode).empty()) << "within the life time";
  std::vector<Frame> all;
  while (now - seen < 0.065) {
    auto out = cycle(0x000F, 0);
    all.insert(all.end(), out.begin(), out.end());
  }
  const auto emcy = test::with_id(all, 0x080 + kNode);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(emcy[0].data[0], 0x30);
  EXPECT_EQ(emcy[0].data[1], 0x81);
  EXPECT_EQ(drive.power_state(), co::PowerState::kQuickStopActive);
}

TEST_F(DriveTest, AGuardRequestGoesUnansweredWhileTheHeartbeatRuns) {
  sink.frames.clear();
  drive.on_frame(co::guard_request(kNode), now);
  EXPECT_TRUE(test::with_id(sink.frames, 0x700 + kNode).empty());
}

TEST_F(DriveTest, RpdoLossForFivePeriodsSendsEmcy8250) {
  enable();
  sink.frames.clear();
  std::vector<Frame> all;
  for (int k = 0; k < 4; ++k) {  // SYNCs without RPDOs: 4 missing is tolerated
    drive.on_sync(now);
    now += 1e-3;
  }
  EXPECT_TRUE(test::with_id(sink.frames, 0x083).empty());
  EXPECT_EQ(drive.power_state(), co::PowerState::kOperationEnabled);
  drive.on_sync(now);
  now += 1e-3;
  const auto emcy = test::with_id(sink.frames, 0x083);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(emcy[0], bytes(0x083, {0x50, 0x82, 0x11, 0, 0, 0, 0, 0}));
  EXPECT_EQ(drive.power_state(), co::PowerState::kQuickStopActive);
}

TEST_F(DriveTest, SyncLossWhileEnabledSendsEmcy8250) {
  enable();
  sink.frames.clear();
  const double last_sync = now - 1e-3;  // the last cycle's SYNC
  drive.tick(last_sync + 0.0044);
  EXPECT_TRUE(test::with_id(sink.frames, 0x083).empty());
  drive.tick(last_sync + 0.0046);
  ASSERT_EQ(test::with_id(sink.frames, 0x083).size(), 1u);
}

TEST_F(DriveTest, NoWatchdogWhileDisabled) {
  start();
  sink.frames.clear();
  drive.tick(1.0);
  EXPECT_TRUE(test::with_id(sink.frames, 0x083).empty());
}

TEST_F(DriveTest, KnobsDropDelaySilentHeartbeatStopOnTheBus) {
  enable();
  // drop: no TPDOs until the time passes.
  drive.drop_tpdos_until(now + 0.0025);
  EXPECT_TRUE(cycle(0x000F, 0).empty());
  EXPECT_TRUE(cycle(0x000F, 0).empty());
  EXPECT_TRUE(cycle(0x000F, 0).empty());
  EXPECT_EQ(cycle(0x000F, 0).size(), 1u);
  // delay 2: the TPDOs of SYNC k leave at SYNC k+2, in order.
  drive.delay_tpdos(2);
  std::vector<std::vector<Frame>> outs;
  for (int k = 0; k < 4; ++k) outs.push_back(cycle(0x000F, 0));
  EXPECT_TRUE(outs[0].empty());
  EXPECT_TRUE(outs[1].empty());
  ASSERT_EQ(outs[2].size(), 1u);
  ASSERT_EQ(outs[3].size(), 1u);
  // heartbeat-stop: PDOs go on, heartbeats do not.
  drive.stop_heartbeat();
  sink.frames.clear();
  drive.tick(now + 1.0);
  EXPECT_TRUE(test::with_id(sink.frames, 0x703).empty());
  // silent: nothing at all, not even SDO replies.
  drive.go_silent();
  sink.frames.clear();
  cycle(0x000F, 0);
  drive.on_frame(co::sdo_upload(kNode, 0x1000, 0), now);
  drive.raise_fault(0x2310, false);
  EXPECT_TRUE(sink.frames.empty());
}

// glitch: one TPDO reports the position off by the given metres, the next is true again.
TEST_F(DriveTest, GlitchKnobOffsetsOnePositionSample) {
  enable();
  auto position = [](const std::vector<Frame>& frames) {
    EXPECT_EQ(frames.size(), 1u);
    const Frame& f = frames.at(0);
    return static_cast<std::int32_t>(static_cast<std::uint32_t>(f.data[2]) | static_cast<std::uint32_t>(f.data[3]) << 8 |
                                     static_cast<std::uint32_t>(f.data[4]) << 16 | static_cast<std::uint32_t>(f.data[5]) << 24);
  };
  const std::int32_t before = position(cycle(0x000F, 0));
  drive.glitch_position(0.01);
  const std::int32_t glitched = position(cycle(0x000F, 0));
  const std::int32_t after = position(cycle(0x000F, 0));
  EXPECT_NEAR(static_cast<double>(glitched - before), 0.01 * DriveScaling{}.counts_per_metre, 1.0);
  EXPECT_EQ(after, before);
}

// seize: the brake holds the leg where it seized, the statusword still says
// "operation enabled" and torque targets are taken, moving nothing.
TEST_F(DriveTest, SeizeKnobHoldsTheLegOnItsBrakeWhileOperationEnabled) {
  enable();
  cycle(0x000F, 1000);
  drive.seize(2.0);
  cycle(0x000F, 3000);
  EXPECT_EQ(drive.power_state(), co::PowerState::kOperationEnabled);
  EXPECT_EQ(drive.statusword() & 0x6F, 0x27);  // operation enabled
  // The brake about 2.0 m (5e6 N/m), whatever the torque target.
  EXPECT_NEAR(drive.actuator_force({2.0, 0.0, 0.0}, now), 0.0, 1e-9);
  EXPECT_NEAR(drive.actuator_force({2.001, 0.0, 0.0}, now), -5.0e3, 1e-6);
  // A quick stop or a disable does not release it, nor move where it holds.
  cycle(co::controlword::kQuickStop, 0);
  EXPECT_NEAR(drive.actuator_force({2.001, 0.0, 0.0}, now), -5.0e3, 1e-6);
}

// gain: the motor makes FACTOR x the torque commanded; the hold and the brake are untouched.
TEST_F(DriveTest, GainKnobScalesTheTorqueCommanded) {
  enable();
  const double fpp = DriveScaling{}.newtons_per_permille();
  drive.scale_torque(4.0);
  cycle(0x000F, 500);
  EXPECT_NEAR(drive.actuator_force({2.0, 0.0, 0.0}, now), 4.0 * 500 * fpp, 1e-9);
  cycle(0x000F, -4000);  // the drive still clamps its target to 0x6072 = 3000 first
  EXPECT_NEAR(drive.actuator_force({2.0, 0.0, 0.0}, now), -4.0 * 3000 * fpp, 1e-9);
  cycle(co::controlword::kQuickStop, 0);
  EXPECT_NEAR(drive.actuator_force({2.0, 0.0, 0.0}, now), 0.0, 1e-6);  // the hold, about where it began
}

// ------------------------------------------------------------------ digital inputs, event-driven TPDOs

// 0x60FD: 0 while healthy; the knob sets a bit to what a wired switch
// would read (the limit reached, STO active), over what the drive itself
// reports there, and an NMT reset does not undo the wiring.
TEST_F(DriveTest, DigitalInputsReadTheKnobsBits) {
  EXPECT_EQ(upload(0x60FD, 0), bytes(0x583, {0x43, 0xFD, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00}));
  drive.set_digital_input(1, true);   // positive limit switch
  drive.set_digital_input(31, true);  // STO active (Beckhoff)
  EXPECT_EQ(upload(0x60FD, 0), bytes(0x583, {0x43, 0xFD, 0x60, 0x00, 0x02, 0x00, 0x00, 0x80}));
  drive.set_digital_input(31, false);
  EXPECT_EQ(read(0x60FD, 0), 0x00000002u);
  drive.on_frame(co::nmt(co::NmtCommand::kResetNode, kNode), now);
  EXPECT_EQ(read(0x60FD, 0), 0x00000002u) << "a wire, not a setting";
  expect_abort(download(0x60FD, 0, 0, 4), 0x60FD, 0, ab::kReadOnly);
}

// The master's TPDO3 (docs/can-backend.md): 0x60FD, type 254, event timer
// 100 ms, inhibit 0. Its first value goes out at once after NMT start, a
// change at the next chance (here: the SYNC the knob came before), an
// unchanged value every 100 ms, nothing in between; TPDO1 goes on at every SYNC.
TEST_F(DriveTest, EventDrivenTpdoOnChangeAndAtItsEventTimer) {
  expect_ok_download(0x1A02, 0, 0, 1);
  expect_ok_download(0x1A02, 1, 0x60FD0020, 4);
  expect_ok_download(0x1A02, 0, 1, 1);
  expect_ok_download(0x1802, 2, 254, 1);
  expect_ok_download(0x1802, 3, 0, 2);
  expect_ok_download(0x1802, 5, 100, 2);
  expect_ok_download(0x1802, 1, 0x00000383, 4);
  start();
  std::vector<double> at;
  std::vector<std::uint32_t> value;
  auto run = [&](int cycles) {
    for (int k = 0; k < cycles; ++k) {
      const double t = now;
      const auto out = cycle(co::controlword::kDisableVoltage, 0);
      EXPECT_EQ(test::with_id(out, 0x183).size(), 1u) << "TPDO1 at every SYNC";
      for (const Frame& f : test::with_id(out, 0x383)) {
        EXPECT_EQ(f.len, 4u);
        at.push_back(t);
        value.push_back(co::get_le(f.data.data(), 4));
      }
    }
  };
  run(250);
  ASSERT_EQ(at.size(), 3u);
  EXPECT_NEAR(at[0], 0.0, 1e-12);
  EXPECT_NEAR(at[1], 0.100, 1e-9);
  EXPECT_NEAR(at[2], 0.200, 1e-9);
  EXPECT_EQ(value, (std::vector<std::uint32_t>{0, 0, 0}));
  // t = 0.250: the positive limit switch is reached.
  drive.set_digital_input(1, true);
  run(150);
  ASSERT_EQ(at.size(), 5u);
  EXPECT_NEAR(at[3], 0.250, 1e-9) << "the change at once";
  EXPECT_EQ(value[3], 0x2u);
  EXPECT_NEAR(at[4], 0.350, 1e-9) << "the event timer restarts at each transmission";
  EXPECT_EQ(value[4], 0x2u);
  // NMT stopped: no PDO; operational again: the value goes out at once.
  drive.on_frame(co::nmt(co::NmtCommand::kStop, kNode), now);
  sink.frames.clear();
  for (int k = 0; k < 200; ++k) drive.tick(now += 1e-3);
  EXPECT_TRUE(test::with_id(sink.frames, 0x383).empty());
  start();
  drive.tick(now);
  EXPECT_EQ(test::with_id(sink.frames, 0x383).size(), 1u);
}

// Inhibit time 0x1802 sub 3 (100 us units): a change within it waits until
// it has passed since the last transmission, then goes out (the newest value).
TEST_F(DriveTest, InhibitTimeHoldsBackAChange) {
  expect_ok_download(0x1A02, 0, 0, 1);
  expect_ok_download(0x1A02, 1, 0x60FD0020, 4);
  expect_ok_download(0x1A02, 0, 1, 1);
  expect_ok_download(0x1802, 2, 255, 1);
  expect_ok_download(0x1802, 3, 100, 2);  // 10 ms
  expect_ok_download(0x1802, 1, 0x00000383, 4);
  start();
  sink.frames.clear();
  drive.tick(now);
  ASSERT_EQ(test::with_id(sink.frames, 0x383).size(), 1u);
  const double first = now;
  drive.set_digital_input(0, true);
  drive.tick(now += 0.002);
  drive.set_digital_input(3, true);
  drive.tick(now += 0.002);
  EXPECT_EQ(test::with_id(sink.frames, 0x383).size(), 1u) << "within the inhibit time";
  for (int ms = 5; ms <= 9; ++ms) drive.tick(now = first + ms * 1e-3);
  EXPECT_EQ(test::with_id(sink.frames, 0x383).size(), 1u);
  drive.tick(now = first + 0.010);
  const auto sent = test::with_id(sink.frames, 0x383);
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(co::get_le(sent[1].data.data(), 4), 0x9u) << "bits 0 and 3";
  // No event timer (0): an unchanged value is not repeated.
  for (int k = 0; k < 1000; ++k) drive.tick(now += 0.001);
  EXPECT_EQ(test::with_id(sink.frames, 0x383).size(), 2u);
}


namespace stewart::drive_sim {
namespace {

// The shipped drive profile (firmware/config/drives/stewart-drive-sim.dcf)
// describes this drive: every entry it lists is an object of the drive, of
// the data type's size, readable, and writable exactly when the profile says
// so (the SDO download of the value read is refused as read-only otherwise).
TEST(DriveProfile, TheShippedDcfDescribesTheSimulatedDrive) {
  const canopen::EdsLoad r = canopen::load_eds(std::string(STEWART_CONFIG_DIR) + "/drives/stewart-drive-sim.dcf");
  ASSERT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0]);
  test::RecordingSink sink;
  SimulatedDrive drive(DriveSettings{}, sink);
  drive.power_on(0.0);
  int checked = 0;
  for (const canopen::EdsEntry& e : r.file->entries) {
    if (e.object_type != 7) continue;
    const std::string what = "object 0x" + std::to_string(e.index) + " sub " + std::to_string(e.sub) + " (line " + std::to_string(e.line) + ")";
    if (e.data_type == canopen::dtype::kVisibleString) continue;  // 0x1008..0x100A: segmented uploads, tested in DriveTest
    std::uint32_t v = 0;
    std::uint8_t size = 0;
    ASSERT_EQ(drive.read_object(e.index, e.sub, v, size), 0u) << what;
    std::string why;
    const auto bytes = canopen::encode_value(e.data_type, "0", 1, why);
    ASSERT_TRUE(bytes) << what << ": " << why;
    EXPECT_EQ(size, bytes->size()) << what;
    const std::uint32_t code = drive.write_object(e.index, e.sub, v, size, 0.0);
    if (e.writable()) EXPECT_NE(code, canopen::abort::kReadOnly) << what;
    else EXPECT_EQ(code, canopen::abort::kReadOnly) << what;
    ++checked;
  }
  EXPECT_GE(checked, 130);
}

}  // namespace
}  // namespace stewart::drive_sim

// Homing (mode 6) on one leg that carries 200 kg against gravity, its
// encoder incremental (0 at power-on, wherever the leg is): with method 19
// the drive's own loop raises the leg at 0x6099 sub 1 until the home switch
// (on above 2.05 m) turns on, its force never above 0x6072; there the
// position becomes 0x607C, statusword bits 12 and 10 say so, and the drive
// holds the leg. A leg that cannot follow (too low a force limit) ends in a
// homing error (bit 13) rather than pushing harder.
struct HomingLeg {
  static constexpr double kMass = 200.0, kG = 9.81, kSwitch = 2.05;
  RecordingSink sink;
  SimulatedDrive drive;
  double now = 0.0, x = 2.0, v = 0.0, f = kMass * kG;
  HomingLeg() : drive(settings(), sink) { drive.power_on(0.0); }
  static DriveSettings settings() {
    DriveSettings s;
    s.node = kNode;
    s.home_switch = kSwitch;
    s.incremental_encoder = true;
    s.brake_capacity = 1e5;
    return s;
  }
  // One SYNC cycle of 1 ms: controlword, the force on the leg, 1 ms of motion (fine steps), the sample sent.
  void cycle(std::uint16_t cw) {
    drive.on_frame(bytes(0x200 + kNode, {static_cast<std::uint8_t>(cw), static_cast<std::uint8_t>(cw >> 8), 0, 0}), now);
    drive.on_sync(now);
    f = drive.actuator_force({x, v, f}, now);
    for (int k = 0; k < 10; ++k) {
      v += (f / kMass - kG) * 1e-4;
      x += v * 1e-4;
    }
    drive.transmit({x, v, f}, now);
    now += 1e-3;
  }
  std::int32_t position() {
    std::uint32_t value = 0;
    std::uint8_t size = 0;
    drive.read_object(co::od::kPositionActual, 0, value, size);
    return static_cast<std::int32_t>(value);
  }
  void setup(std::int16_t torque_limit_permille) {
    const DriveScaling k;
    drive.on_frame(co::nmt(co::NmtCommand::kStart, kNode), now);
    EXPECT_EQ(drive.write_object(co::od::kHomingMethod, 0, 19, 1, now), 0u);
    EXPECT_EQ(drive.write_object(co::od::kHomingSpeeds, 1, static_cast<std::uint32_t>(k.mps_to_count_rate(0.01)), 4, now), 0u);
    EXPECT_EQ(drive.write_object(co::od::kHomingAcceleration, 0, static_cast<std::uint32_t>(k.mps_to_count_rate(0.1)), 4, now), 0u);
    EXPECT_EQ(drive.write_object(co::od::kHomeOffset, 0, 1000000u, 4, now), 0u);
    EXPECT_EQ(drive.write_object(co::od::kMaxTorque, 0, static_cast<std::uint32_t>(torque_limit_permille), 2, now), 0u);
    EXPECT_EQ(drive.write_object(co::od::kModesOfOperation, 0, 6, 1, now), 0u);
    cycle(co::controlword::kShutdown);
    cycle(co::controlword::kSwitchOn);
    for (int n = 0; n < 50; ++n) cycle(co::controlword::kEnableOperation);  // holding
    ASSERT_EQ(drive.power_state(), co::PowerState::kOperationEnabled);
  }
};

TEST(DriveHoming, FindsTheSwitchEdgeAtLowForceAndSetsTheHomeOffset) {
  HomingLeg leg;
  const double fpp = DriveScaling{}.newtons_per_permille();
  const auto limit = static_cast<std::int16_t>(std::lround(1.5 * HomingLeg::kMass * HomingLeg::kG / fpp));  // 1.5 x the load
  leg.setup(limit);
  // Incremental: it counted 0 where it powered on, 2.0 m; the brake, then
  // the drive's hold, give under the load (m g / 5e6 N/m = 0.4 mm) and no more.
  EXPECT_NEAR(leg.position(), (leg.x - 2.0) * DriveScaling{}.counts_per_metre, 150.0);  // (sampled before the last step)
  EXPECT_LT(std::abs(leg.x - 2.0), 6e-4) << "held, not dropped";
  EXPECT_EQ(leg.drive.statusword() & co::statusword::kHomingAttained, 0);
  double fmax = 0.0;
  int cycles = 0;
  while ((leg.drive.statusword() & (co::statusword::kHomingAttained | co::statusword::kHomingError)) == 0 && cycles < 10000) {
    leg.cycle(co::controlword::kEnableOperation | co::controlword::kHomingStart);
    fmax = std::max(fmax, std::abs(leg.f));
    ++cycles;
  }
  const std::uint16_t sw = leg.drive.statusword();
  EXPECT_NE(sw & co::statusword::kHomingAttained, 0) << std::hex << sw << std::dec << " after " << cycles << " cycles at x = " << leg.x;
  EXPECT_EQ(sw & co::statusword::kHomingError, 0);
  EXPECT_NE(sw & co::statusword::kTargetReached, 0);
  // 50 mm at 10 mm/s: about 5 s.
  EXPECT_NEAR(cycles * 1e-3, 5.0, 0.2);
  EXPECT_LE(fmax, limit * fpp + 1e-6) << "never above the homing torque limit";
  // At the edge the count is the home offset; the leg is held there.
  const std::int32_t at_home = leg.position();
  EXPECT_NEAR(at_home, 1000000, 0.01 * 0.001 * DriveScaling{}.counts_per_metre) << "within one cycle's travel of the edge";
  for (int k = 0; k < 500; ++k) leg.cycle(co::controlword::kEnableOperation);
  EXPECT_NEAR(leg.x, HomingLeg::kSwitch, 2e-4);
  EXPECT_NEAR(leg.position(), at_home, 0.0002 * DriveScaling{}.counts_per_metre);
  std::uint32_t din = 0;
  std::uint8_t size = 0;
  leg.drive.read_object(co::od::kDigitalInputs, 0, din, size);
  EXPECT_NE(din & co::kDigitalInputHomeSwitch, 0u) << "on the switch";
}

TEST(DriveHoming, ALegThatCannotFollowEndsInAHomingError) {
  HomingLeg leg;
  const double fpp = DriveScaling{}.newtons_per_permille();
  leg.setup(static_cast<std::int16_t>(std::lround(0.9 * HomingLeg::kMass * HomingLeg::kG / fpp)));  // less than the load
  int cycles = 0;
  while ((leg.drive.statusword() & (co::statusword::kHomingAttained | co::statusword::kHomingError)) == 0 && cycles < 10000) {
    leg.cycle(co::controlword::kEnableOperation | co::controlword::kHomingStart);
    ++cycles;
  }
  EXPECT_NE(leg.drive.statusword() & co::statusword::kHomingError, 0);
  EXPECT_EQ(leg.drive.statusword() & co::statusword::kHomingAttained, 0);
  EXPECT_LT(cycles, 2000) << "the lag shows within a second";
}

TEST(DriveHoming, OnlyTheMethodsItHasAreAccepted) {
  HomingLeg leg;
  EXPECT_EQ(leg.drive.write_object(co::od::kHomingMethod, 0, 37, 1, 0.0), 0u);
  EXPECT_EQ(leg.drive.write_object(co::od::kHomingMethod, 0, 21, 1, 0.0), 0u);
  EXPECT_EQ(leg.drive.write_object(co::od::kHomingMethod, 0, 1, 1, 0.0), ab::kValueRange);
  EXPECT_EQ(leg.drive.write_object(co::od::kModesOfOperation, 0, 8, 1, 0.0), ab::kValueRange);  // CSP: not implemented
}

}  // namespace
}  // namespace stewart::drive_sim

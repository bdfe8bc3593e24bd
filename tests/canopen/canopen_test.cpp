// CANopen frame codecs against byte vectors written out from CiA 301 (the
// frames a CANopen analyser shows for these services), and decoders fed
// every kind of wrong frame.
#include <gtest/gtest.h>

#include <vector>

#include "stewart/canopen/canopen.hpp"

using namespace stewart;
using namespace stewart::canopen;

namespace {
std::vector<int> bytes(const can::Frame& f) { return std::vector<int>(f.data.begin(), f.data.begin() + f.len); }
}  // namespace

TEST(CobId, PredefinedConnectionSet) {
  EXPECT_EQ(emcy_id(5), 0x085u);
  EXPECT_EQ(tpdo_id(1, 5), 0x185u);
  EXPECT_EQ(tpdo_id(2, 5), 0x285u);
  EXPECT_EQ(tpdo_id(4, 127), 0x4FFu);
  EXPECT_EQ(rpdo_id(1, 5), 0x205u);
  EXPECT_EQ(rpdo_id(3, 5), 0x405u);
  EXPECT_EQ(sdo_response_id(5), 0x585u);
  EXPECT_EQ(sdo_request_id(5), 0x605u);
  EXPECT_EQ(heartbeat_id(5), 0x705u);
  EXPECT_EQ(classify(0x000).kind, CobKind::kNmt);
  EXPECT_EQ(classify(0x080).kind, CobKind::kSync);
  EXPECT_EQ(classify(0x08A).kind, CobKind::kEmcy);
  EXPECT_EQ(classify(0x08A).node, 10);
  EXPECT_EQ(classify(0x381).kind, CobKind::kTpdo);
  EXPECT_EQ(classify(0x381).pdo, 3);
  EXPECT_EQ(classify(0x502).kind, CobKind::kRpdo);
  EXPECT_EQ(classify(0x502).pdo, 4);
  EXPECT_EQ(classify(0x5FF).kind, CobKind::kSdoResponse);
  EXPECT_EQ(classify(0x601).kind, CobKind::kSdoRequest);
  EXPECT_EQ(classify(0x77F).kind, CobKind::kHeartbeat);
  EXPECT_EQ(classify(0x700).kind, CobKind::kOther);  // node 0 is no node
  EXPECT_EQ(classify(0x100).kind, CobKind::kOther);  // TIME and friends: not ours
  EXPECT_EQ(classify(0x7E5).kind, CobKind::kOther);  // LSS
  EXPECT_EQ(classify(0x800).kind, CobKind::kOther);  // beyond 11 bits
}

TEST(Nmt, StartAllAndResetOne) {
  const can::Frame a = nmt(NmtCommand::kStart, 0);
  EXPECT_EQ(a.id, 0x000u);
  EXPECT_EQ(bytes(a), (std::vector<int>{0x01, 0x00}));
  const can::Frame b = nmt(NmtCommand::kResetCommunication, 5);
  EXPECT_EQ(bytes(b), (std::vector<int>{0x82, 0x05}));
  NmtCommand c{};
  std::uint8_t node = 0;
  ASSERT_TRUE(decode_nmt(b, c, node));
  EXPECT_EQ(c, NmtCommand::kResetCommunication);
  EXPECT_EQ(node, 5);
}

TEST(Nmt, RejectsWrongFrames) {
  NmtCommand c{};
  std::uint8_t node = 0;
  EXPECT_FALSE(decode_nmt(can::Frame::make(0x000, {0x03, 0x00}), c, node));  // no such command
  EXPECT_FALSE(decode_nmt(can::Frame::make(0x000, {0x01}), c, node));        // short
  EXPECT_FALSE(decode_nmt(can::Frame::make(0x000, {0x01, 0x80}), c, node));  // node 128
  EXPECT_FALSE(decode_nmt(can::Frame::make(0x001, {0x01, 0x00}), c, node));  // not id 0
  can::Frame rtr = can::Frame::make(0x000, {0x01, 0x00});
  rtr.flags = can::Frame::kRtr;
  EXPECT_FALSE(decode_nmt(rtr, c, node));
}

TEST(Sync, WithAndWithoutCounter) {
  EXPECT_EQ(sync_frame().id, 0x080u);
  EXPECT_EQ(sync_frame().len, 0);
  EXPECT_EQ(bytes(sync_frame(7)), (std::vector<int>{7}));
  EXPECT_TRUE(is_sync(sync_frame()));
  EXPECT_TRUE(is_sync(sync_frame(240)));
  EXPECT_FALSE(is_sync(can::Frame::make(0x080, {1, 2})));
  EXPECT_FALSE(is_sync(can::Frame::make(0x081, {})));
}

TEST(Heartbeat, StatesAndBootUp) {
  EXPECT_EQ(heartbeat(3, NmtState::kBootUp).id, 0x703u);
  EXPECT_EQ(bytes(heartbeat(3, NmtState::kBootUp)), (std::vector<int>{0x00}));
  EXPECT_EQ(bytes(heartbeat(3, NmtState::kOperational)), (std::vector<int>{0x05}));
  EXPECT_EQ(bytes(heartbeat(3, NmtState::kPreOperational)), (std::vector<int>{0x7F}));
  std::uint8_t node = 0;
  NmtState s{};
  ASSERT_TRUE(decode_heartbeat(can::Frame::make(0x77F, {0x04}), node, s));
  EXPECT_EQ(node, 127);
  EXPECT_EQ(s, NmtState::kStopped);
  // The node-guarding toggle bit is not part of the state.
  ASSERT_TRUE(decode_heartbeat(can::Frame::make(0x702, {0x85}), node, s));
  EXPECT_EQ(s, NmtState::kOperational);
  EXPECT_FALSE(decode_heartbeat(can::Frame::make(0x702, {0x06}), node, s));
  EXPECT_FALSE(decode_heartbeat(can::Frame::make(0x702, {0x05, 0x00}), node, s));
  EXPECT_FALSE(decode_heartbeat(can::Frame::make(0x602, {0x05}), node, s));
  EXPECT_FALSE(decode_heartbeat(can::Frame::make(0x700, {0x05}), node, s));
}

TEST(Emcy, CodeRegisterVendor) {
  Emcy e;
  e.code = 0x2310;  // continuous over-current
  e.error_register = 0x03;
  e.vendor = {0xDE, 0xAD, 0xBE, 0xEF, 0x01};
  const can::Frame f = emcy(2, e);
  EXPECT_EQ(f.id, 0x082u);
  EXPECT_EQ(bytes(f), (std::vector<int>{0x10, 0x23, 0x03, 0xDE, 0xAD, 0xBE, 0xEF, 0x01}));
  std::uint8_t node = 0;
  Emcy d;
  ASSERT_TRUE(decode_emcy(f, node, d));
  EXPECT_EQ(node, 2);
  EXPECT_EQ(d.code, 0x2310);
  EXPECT_EQ(d.error_register, 0x03);
  EXPECT_EQ(d.vendor, e.vendor);
  EXPECT_FALSE(decode_emcy(can::Frame::make(0x082, {0x10, 0x23}), node, d));          // short
  EXPECT_FALSE(decode_emcy(can::Frame::make(0x080, {0, 0, 0, 0, 0, 0, 0, 0}), node, d));  // SYNC id
  EXPECT_STREQ(emcy_text(0x2310), "current");
  EXPECT_STREQ(emcy_text(0x8130), "communication: heartbeat / life guard error");
  EXPECT_STREQ(emcy_text(0x4210), "temperature");
  EXPECT_STREQ(emcy_text(0x0000), "error reset / no error");
}

TEST(Sdo, ExpeditedDownloadEachSize) {
  // Modes of operation = 10 (CST), one byte.
  can::Frame f = sdo_download(1, 0x6060, 0, 10, 1);
  EXPECT_EQ(f.id, 0x601u);
  EXPECT_EQ(bytes(f), (std::vector<int>{0x2F, 0x60, 0x60, 0x00, 0x0A, 0x00, 0x00, 0x00}));
  // Producer heartbeat = 100 ms, two bytes.
  f = sdo_download(1, 0x1017, 0, 100, 2);
  EXPECT_EQ(bytes(f), (std::vector<int>{0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0x00, 0x00}));
  // Three bytes.
  f = sdo_download(1, 0x2000, 1, 0x00ABCDEF, 3);
  EXPECT_EQ(bytes(f), (std::vector<int>{0x27, 0x00, 0x20, 0x01, 0xEF, 0xCD, 0xAB, 0x00}));
  // RPDO1 mapping entry 1 = controlword, four bytes.
  f = sdo_download(1, 0x1600, 1, 0x60400010, 4);
  EXPECT_EQ(bytes(f), (std::vector<int>{0x23, 0x00, 0x16, 0x01, 0x10, 0x00, 0x40, 0x60}));
  const Sdo d = decode_sdo(f, false);
  EXPECT_EQ(d.kind, SdoKind::kDownloadRequest);
  EXPECT_EQ(d.index, 0x1600);
  EXPECT_EQ(d.sub, 1);
  EXPECT_EQ(d.value, 0x60400010u);
  EXPECT_EQ(d.size, 4);
  // Bytes beyond the size are not data.
  f = sdo_download(1, 0x6060, 0, 0xFFFFFF0A, 1);
  EXPECT_EQ(decode_sdo(f, false).value, 0x0Au);
}

TEST(Sdo, UploadAndReplies) {
  EXPECT_EQ(bytes(sdo_upload(4, 0x1000, 0)), (std::vector<int>{0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(sdo_upload(4, 0x1000, 0).id, 0x604u);
  // A CiA 402 servo drive's device type: 0x00020192.
  const can::Frame r = sdo_upload_reply(4, 0x1000, 0, 0x00020192, 4);
  EXPECT_EQ(r.id, 0x584u);
  EXPECT_EQ(bytes(r), (std::vector<int>{0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}));
  Sdo d = decode_sdo(r, true);
  EXPECT_EQ(d.kind, SdoKind::kUploadReply);
  EXPECT_EQ(d.value, 0x00020192u);
  // Statusword, two bytes: 0x4B.
  d = decode_sdo(can::Frame::make(0x584, {0x4B, 0x41, 0x60, 0x00, 0x37, 0x02, 0xAA, 0xBB}), true);
  EXPECT_EQ(d.kind, SdoKind::kUploadReply);
  EXPECT_EQ(d.index, 0x6041);
  EXPECT_EQ(d.size, 2);
  EXPECT_EQ(d.value, 0x0237u);
  // One byte: 0x4F; three: 0x47.
  EXPECT_EQ(decode_sdo(can::Frame::make(0x584, {0x4F, 0x61, 0x60, 0x00, 0x0A, 0, 0, 0}), true).size, 1);
  EXPECT_EQ(decode_sdo(can::Frame::make(0x584, {0x47, 0x61, 0x60, 0x00, 0x0A, 0, 0, 0}), true).size, 3);
  // Download confirmation.
  EXPECT_EQ(bytes(sdo_download_reply(4, 0x1017, 0)), (std::vector<int>{0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(decode_sdo(sdo_download_reply(4, 0x1017, 0), true).kind, SdoKind::kDownloadReply);
  // A request decoded as a request.
  EXPECT_EQ(decode_sdo(sdo_upload(4, 0x1000, 0), false).kind, SdoKind::kUploadRequest);
}

TEST(Sdo, AbortCodesDecodedAndNamed) {
  const can::Frame a = sdo_abort(3, 0x1000, 0, abort::kNoObject, true);
  EXPECT_EQ(a.id, 0x583u);
  EXPECT_EQ(bytes(a), (std::vector<int>{0x80, 0x00, 0x10, 0x00, 0x00, 0x00, 0x02, 0x06}));
  const Sdo d = decode_sdo(a, true);
  EXPECT_EQ(d.kind, SdoKind::kAbort);
  EXPECT_EQ(d.abort_code, 0x06020000u);
  EXPECT_STREQ(sdo_abort_text(d.abort_code), "object does not exist in the object dictionary");
  EXPECT_STREQ(sdo_abort_text(0x05040000), "SDO protocol timed out");
  EXPECT_STREQ(sdo_abort_text(0x06090030), "value range of parameter exceeded");
  EXPECT_STREQ(sdo_abort_text(0x08000022), "data cannot be transferred or stored because of the present device state");
  EXPECT_STREQ(sdo_abort_text(0x12345678), "unknown abort code");
  EXPECT_EQ(sdo_abort(3, 0x1000, 0, abort::kTimeout, false).id, 0x603u);
}

TEST(Sdo, MalformedAndSegmented) {
  EXPECT_EQ(decode_sdo(can::Frame::make(0x581, {0x43, 0x00, 0x10}), true).kind, SdoKind::kMalformed);  // short
  EXPECT_EQ(decode_sdo(can::Frame::make(0x581, {0x81, 0, 0, 0, 0, 0, 0, 0}), true).kind, SdoKind::kMalformed);
  EXPECT_EQ(decode_sdo(can::Frame::make(0x581, {0x63, 0, 0, 0, 0, 0, 0, 0}), true).kind, SdoKind::kMalformed);
  // Block transfers are not used.
  EXPECT_EQ(decode_sdo(can::Frame::make(0x581, {0xC4, 0x08, 0x10, 0x00, 20, 0, 0, 0}), true).kind, SdoKind::kUnsupported);
  EXPECT_EQ(decode_sdo(can::Frame::make(0x601, {0xA0, 0x08, 0x10, 0x00, 0, 0, 0, 0}), false).kind, SdoKind::kUnsupported);
  // Reserved bits set in a segment request / reply.
  EXPECT_EQ(decode_sdo(can::Frame::make(0x601, {0x61, 0, 0, 0, 0, 0, 0, 0}), false).kind, SdoKind::kMalformed);
  EXPECT_EQ(decode_sdo(can::Frame::make(0x581, {0x22, 0, 0, 0, 0, 0, 0, 0}), true).kind, SdoKind::kMalformed);
  can::Frame e = can::Frame::make(0x581, {0x43, 0, 0x10, 0, 0, 0, 0, 0});
  e.flags = can::Frame::kError;
  EXPECT_EQ(decode_sdo(e, true).kind, SdoKind::kMalformed);
}

// Segmented transfers byte for byte (CiA 301 7.2.4.3): a 17-byte upload of
// 0x1008 and a 10-byte download, both directions of each frame.
TEST(Sdo, SegmentedFramesByteForByte) {
  using B = std::vector<std::uint8_t>;
  auto bytes = [](const can::Frame& f) { return B(f.data.begin(), f.data.begin() + f.len); };
  // Upload: initiate reply with the length, segment requests with the toggle, segments.
  EXPECT_EQ(bytes(sdo_upload_reply_segmented(5, 0x1008, 0, 17)), (B{0x41, 0x08, 0x10, 0x00, 17, 0, 0, 0}));
  EXPECT_EQ(sdo_upload_reply_segmented(5, 0x1008, 0, 17).id, 0x585u);
  EXPECT_EQ(bytes(sdo_upload_segment_request(5, false)), (B{0x60, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(bytes(sdo_upload_segment_request(5, true)), (B{0x70, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(sdo_upload_segment_request(5, true).id, 0x605u);
  const B name{'s', 't', 'e', 'w', 'a', 'r', 't'};
  EXPECT_EQ(bytes(sdo_upload_segment(5, false, name, false)), (B{0x00, 's', 't', 'e', 'w', 'a', 'r', 't'}));
  const B tail{'s', 'i', 'm'};
  EXPECT_EQ(bytes(sdo_upload_segment(5, true, tail, true)), (B{0x19, 's', 'i', 'm', 0, 0, 0, 0}));  // t=1, n=4, c=1
  // Download: initiate with the length, segments, segment replies.
  EXPECT_EQ(bytes(sdo_download_segmented(5, 0x2000, 1, 10)), (B{0x21, 0x00, 0x20, 0x01, 10, 0, 0, 0}));
  EXPECT_EQ(bytes(sdo_download_segment(5, false, name, false)), (B{0x00, 's', 't', 'e', 'w', 'a', 'r', 't'}));
  EXPECT_EQ(bytes(sdo_download_segment(5, true, tail, true)), (B{0x19, 's', 'i', 'm', 0, 0, 0, 0}));
  EXPECT_EQ(bytes(sdo_download_segment_reply(5, false)), (B{0x20, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(bytes(sdo_download_segment_reply(5, true)), (B{0x30, 0, 0, 0, 0, 0, 0, 0}));

  // Decoding each of them.
  Sdo d = decode_sdo(sdo_upload_reply_segmented(5, 0x1008, 0, 17), true);
  EXPECT_EQ(d.kind, SdoKind::kUploadReplySegmented);
  EXPECT_EQ(d.index, 0x1008);
  EXPECT_TRUE(d.size_known);
  EXPECT_EQ(d.value, 17u);
  d = decode_sdo(can::Frame::make(0x585, {0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}), true);  // length not indicated
  EXPECT_EQ(d.kind, SdoKind::kUploadReplySegmented);
  EXPECT_FALSE(d.size_known);
  d = decode_sdo(sdo_upload_segment(5, true, tail, true), true);
  EXPECT_EQ(d.kind, SdoKind::kUploadSegment);
  EXPECT_TRUE(d.toggle);
  EXPECT_TRUE(d.last);
  EXPECT_EQ(d.segment_len, 3);
  EXPECT_EQ(B(d.segment.begin(), d.segment.begin() + 3), tail);
  d = decode_sdo(sdo_upload_segment_request(5, true), false);
  EXPECT_EQ(d.kind, SdoKind::kUploadSegmentRequest);
  EXPECT_TRUE(d.toggle);
  d = decode_sdo(sdo_download_segmented(5, 0x2000, 1, 10), false);
  EXPECT_EQ(d.kind, SdoKind::kDownloadRequestSegmented);
  EXPECT_EQ(d.sub, 1);
  EXPECT_EQ(d.value, 10u);
  d = decode_sdo(sdo_download_segment(5, false, name, false), false);
  EXPECT_EQ(d.kind, SdoKind::kDownloadSegment);
  EXPECT_FALSE(d.toggle);
  EXPECT_FALSE(d.last);
  EXPECT_EQ(d.segment_len, 7);
  d = decode_sdo(sdo_download_segment_reply(5, true), true);
  EXPECT_EQ(d.kind, SdoKind::kDownloadSegmentReply);
  EXPECT_TRUE(d.toggle);
}

TEST(Pdo, CstMappingPacksLikeTheWire) {
  // RPDO1: controlword (u16) + target torque (i16).
  PdoMap rx;
  rx.entry[0] = {0x6040, 0, 16, false};
  rx.entry[1] = {0x6071, 0, 16, true};
  rx.count = 2;
  EXPECT_EQ(rx.entry[0].mapping(), 0x60400010u);
  EXPECT_EQ(rx.entry[1].mapping(), 0x60710010u);
  EXPECT_EQ(rx.bytes(), 4);
  can::Frame f;
  f.id = rpdo_id(1, 1);
  const std::int64_t out[] = {0x000F, -123};
  ASSERT_TRUE(pdo_pack(rx, out, f));
  EXPECT_EQ(bytes(f), (std::vector<int>{0x0F, 0x00, 0x85, 0xFF}));
  std::int64_t back[2] = {};
  ASSERT_TRUE(pdo_unpack(rx, f, back));
  EXPECT_EQ(back[0], 0x000F);
  EXPECT_EQ(back[1], -123);

  // TPDO1: statusword (u16) + position actual (i32).
  PdoMap tx;
  tx.entry[0] = {0x6041, 0, 16, false};
  tx.entry[1] = {0x6064, 0, 32, true};
  tx.count = 2;
  const can::Frame t = can::Frame::make(tpdo_id(1, 1), {0x37, 0x02, 0x18, 0xFC, 0xFF, 0xFF});
  std::int64_t v[2] = {};
  ASSERT_TRUE(pdo_unpack(tx, t, v));
  EXPECT_EQ(v[0], 0x0237);
  EXPECT_EQ(v[1], -1000);
  // A frame shorter than the map is refused, not read past its end.
  EXPECT_FALSE(pdo_unpack(tx, can::Frame::make(tpdo_id(1, 1), {0x37, 0x02, 0x18}), v));
  EXPECT_EQ(decode_mapping(0x60640020).index, 0x6064);
  EXPECT_EQ(decode_mapping(0x60640020).bits, 32);
}

TEST(Pdo, InvalidMapsRefused) {
  PdoMap m;
  m.count = 3;
  m.entry[0] = {0x6064, 0, 32, true};
  m.entry[1] = {0x606C, 0, 32, true};
  m.entry[2] = {0x6041, 0, 16, false};  // 80 bits
  EXPECT_FALSE(m.valid());
  can::Frame f;
  const std::int64_t vals[3] = {};
  EXPECT_FALSE(pdo_pack(m, vals, f));
  m.count = 1;
  m.entry[0].bits = 12;  // not whole bytes
  EXPECT_FALSE(m.valid());
}

TEST(BusTime, FrameBitsAsInTheSpecification) {
  EXPECT_EQ(frame_bits(0), 47);
  EXPECT_EQ(frame_bits(8), 111);
  EXPECT_EQ(frame_bits_worst(0), 55);
  EXPECT_EQ(frame_bits_worst(4), 95);
  EXPECT_EQ(frame_bits_worst(8), 135);
  // One SYNC + six 4-byte RPDOs + six 8-byte TPDOs at 1 Mbit/s: 1.19 ms, 1.44 ms worst case.
  EXPECT_EQ(frame_bits(0) + 6 * frame_bits(4) + 6 * frame_bits(8), 1187);
  EXPECT_EQ(frame_bits_worst(0) + 6 * frame_bits_worst(4) + 6 * frame_bits_worst(8), 1435);
}

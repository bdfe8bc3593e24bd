// The SDO client (timeout, abort texts) and the boot sequence: the exact
// frames, and the drives that must be refused, named, with nothing enabled.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <memory>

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
  // The request, then the abort that ends it on the drive's side (one that
  // answers late, or is in the middle of a transfer, starts afresh).
  ASSERT_EQ(t.log.size(), 2u);
  EXPECT_EQ(t.log[0], canopen::sdo_upload(5, 0x1000, 0));
  EXPECT_EQ(t.log[1], canopen::sdo_abort(5, 0x1000, 0, canopen::abort::kTimeout, false));
  EXPECT_EQ(r.master_abort, canopen::abort::kTimeout);
  EXPECT_NE(r.error.find("; the master aborted the transfer, 0x05040000 (SDO protocol timed out)"), std::string::npos) << r.error;
}

TEST(SdoClient, DecodesAbortCodes) {
  FakeTransport t("fake0");
  const std::int64_t clock = 0;
  SimDrives d(t, clock);
  d.add(5).refuse_object(0x6060, 0, canopen::abort::kValueRange);
  drives::SdoClient c(t, 5, 50'000'000);
  drives::SdoResult r = c.read(0x2100, 3);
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

// A scripted SDO server on a FakeTransport: `reply` answers each request
// the client sends (nothing when it returns no frame).
struct ScriptedServer {
  explicit ScriptedServer(FakeTransport& t) : bus(t) {
    bus.on_send = [this](const Frame& f) {
      if (reply) {
        for (const Frame& r : reply(f)) bus.deliver(r);
      }
    };
  }
  FakeTransport& bus;
  std::function<std::vector<Frame>(const Frame&)> reply;
};

std::vector<std::uint8_t> payload(const Frame& f) { return {f.data.begin(), f.data.begin() + f.len}; }

TEST(SdoClient, ReadsASegmentedUploadByteForByte) {
  FakeTransport t("fake0");
  ScriptedServer server(t);
  const std::string name = "CiA402 servo 3kW";  // 16 bytes: segments of 7, 7, 2
  bool toggle = false;
  std::size_t at = 0;
  server.reply = [&](const Frame& f) -> std::vector<Frame> {
    const canopen::Sdo s = canopen::decode_sdo(f, false);
    if (s.kind == canopen::SdoKind::kUploadRequest) return {canopen::sdo_upload_reply_segmented(5, 0x1008, 0, 16)};
    EXPECT_EQ(s.kind, canopen::SdoKind::kUploadSegmentRequest);
    EXPECT_EQ(s.toggle, toggle) << "the client alternates the toggle from 0";
    const std::size_t n = std::min<std::size_t>(7, name.size() - at);
    const auto* p = reinterpret_cast<const std::uint8_t*>(name.data()) + at;
    const Frame seg = canopen::sdo_upload_segment(5, toggle, {p, n}, at + n == name.size());
    at += n;
    toggle = !toggle;
    return {seg};
  };
  drives::SdoClient c(t, 5, 50'000'000);
  const drives::SdoResult r = c.read_bytes(0x1008, 0);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(std::string(r.data.begin(), r.data.end()), name);
  // Initiate, then three segment requests: 0x60, 0x70, 0x60.
  ASSERT_EQ(t.log.size(), 4u);
  EXPECT_EQ(payload(t.log[0]), (std::vector<std::uint8_t>{0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(t.log[1].data[0], 0x60);
  EXPECT_EQ(t.log[2].data[0], 0x70);
  EXPECT_EQ(t.log[3].data[0], 0x60);
}

TEST(SdoClient, WritesASegmentedDownloadByteForByte) {
  FakeTransport t("fake0");
  ScriptedServer server(t);
  std::vector<std::uint8_t> got;
  server.reply = [&](const Frame& f) -> std::vector<Frame> {
    const canopen::Sdo s = canopen::decode_sdo(f, false);
    if (s.kind == canopen::SdoKind::kDownloadRequestSegmented) {
      EXPECT_TRUE(s.size_known);
      EXPECT_EQ(s.value, 10u);
      return {canopen::sdo_download_reply(5, s.index, s.sub)};
    }
    if (s.kind == canopen::SdoKind::kDownloadRequest) return {canopen::sdo_download_reply(5, s.index, s.sub)};
    EXPECT_EQ(s.kind, canopen::SdoKind::kDownloadSegment);
    got.insert(got.end(), s.segment.begin(), s.segment.begin() + s.segment_len);
    return {canopen::sdo_download_segment_reply(5, s.toggle)};
  };
  const std::vector<std::uint8_t> data{1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  drives::SdoClient c(t, 5, 50'000'000);
  const drives::SdoResult r = c.write_bytes(0x2000, 1, data);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(got, data);
  ASSERT_EQ(t.log.size(), 3u);
  EXPECT_EQ(payload(t.log[0]), (std::vector<std::uint8_t>{0x21, 0x00, 0x20, 0x01, 10, 0, 0, 0}));
  EXPECT_EQ(payload(t.log[1]), (std::vector<std::uint8_t>{0x00, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(payload(t.log[2]), (std::vector<std::uint8_t>{0x19, 8, 9, 10, 0, 0, 0, 0}));  // t=1, n=4, last
  // Four bytes or fewer go expedited.
  t.log.clear();
  ASSERT_TRUE(c.write_bytes(0x2000, 2, std::vector<std::uint8_t>{0xAA, 0xBB}).ok);
  ASSERT_EQ(t.log.size(), 1u);
  EXPECT_EQ(payload(t.log[0]), (std::vector<std::uint8_t>{0x2B, 0x00, 0x20, 0x02, 0xAA, 0xBB, 0, 0}));
}

TEST(SdoClient, ASegmentedTransferThatGoesWrongIsAbortedAndSaysHow) {
  FakeTransport t("fake0");
  ScriptedServer server(t);
  // A server that repeats the toggle: the client aborts with 0x05030000.
  server.reply = [&](const Frame& f) -> std::vector<Frame> {
    const canopen::Sdo s = canopen::decode_sdo(f, false);
    if (s.kind == canopen::SdoKind::kUploadRequest) return {canopen::sdo_upload_reply_segmented(5, 0x1008, 0, 20)};
    if (s.kind == canopen::SdoKind::kUploadSegmentRequest) {
      const std::uint8_t seven[7] = {'a', 'b', 'c', 'd', 'e', 'f', 'g'};
      return {canopen::sdo_upload_segment(5, false, seven, false)};
    }
    return {};
  };
  drives::SdoClient c(t, 5, 50'000'000);
  drives::SdoResult r = c.read_bytes(0x1008, 0);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("toggle bit not alternated"), std::string::npos) << r.error;
  ASSERT_FALSE(t.log.empty());
  EXPECT_EQ(t.log.back(), canopen::sdo_abort(5, 0x1008, 0, canopen::abort::kToggle, false));
  // A server that aborts in the middle: its code and text.
  server.reply = [&](const Frame& f) -> std::vector<Frame> {
    const canopen::Sdo s = canopen::decode_sdo(f, false);
    if (s.kind == canopen::SdoKind::kUploadRequest) return {canopen::sdo_upload_reply_segmented(5, 0x1008, 0, 20)};
    return {canopen::sdo_abort(5, 0x1008, 0, canopen::abort::kHardware, true)};
  };
  r = c.read_bytes(0x1008, 0);
  EXPECT_EQ(r.abort_code, canopen::abort::kHardware);
  EXPECT_NE(r.error.find("SDO read 0x1008 sub 0: aborted by the drive, 0x06060000 (access failed due to a hardware error)"),
            std::string::npos)
      << r.error;
  // Fewer bytes than announced.
  server.reply = [&](const Frame& f) -> std::vector<Frame> {
    const canopen::Sdo s = canopen::decode_sdo(f, false);
    if (s.kind == canopen::SdoKind::kUploadRequest) return {canopen::sdo_upload_reply_segmented(5, 0x1008, 0, 9)};
    const std::uint8_t three[3] = {'a', 'b', 'c'};
    return {canopen::sdo_upload_segment(5, false, three, true)};
  };
  r = c.read_bytes(0x1008, 0);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("announced 9 bytes and sent 3"), std::string::npos) << r.error;
}

TEST(SdoClient, RetriesATimedOutTransferAndSaysHowOften) {
  FakeTransport t("fake0");  // nobody answers
  drives::SdoClient c(t, 5, 2'000'000, {}, 2);
  const drives::SdoResult r = c.read(0x1018, 1);
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(r.attempts, 3);
  EXPECT_EQ(c.retried(), 2);
  EXPECT_EQ(t.log.size(), 6u) << "the request and two retries, each aborted";
  EXPECT_EQ(r.error,
            "SDO read 0x1018 sub 1: no answer within 2 ms (timeout); the master aborted the transfer, 0x05040000 (SDO "
            "protocol timed out) (3 attempts)");
  // An abort is an answer: not retried.
  FakeTransport t2("fake1");
  ScriptedServer server(t2);
  server.reply = [](const Frame& f) -> std::vector<Frame> {
    const canopen::Sdo s = canopen::decode_sdo(f, false);
    return {canopen::sdo_abort(5, s.index, s.sub, canopen::abort::kNoObject, true)};
  };
  drives::SdoClient c2(t2, 5, 2'000'000, {}, 2);
  EXPECT_EQ(c2.read(0x1018, 1).abort_code, canopen::abort::kNoObject);
  EXPECT_EQ(t2.log.size(), 1u);
}

// A server that serves "CiA402 servo 3kW" (16 bytes, segments of 7, 7, 2)
// by segmented upload of 0x1008; `spoil` may change what it answers to
// request number n (0 = the initiate of the first transfer), or add to it.
struct NameServer {
  explicit NameServer(FakeTransport& t) : server(t) {
    server.reply = [this](const Frame& f) -> std::vector<Frame> {
      const canopen::Sdo s = canopen::decode_sdo(f, false);
      std::vector<Frame> out;
      if (s.kind == canopen::SdoKind::kAbort) {
        aborts.push_back(s.abort_code);
        at = -1;
        return out;
      }
      if (s.kind == canopen::SdoKind::kUploadRequest) {
        at = 0;
        toggle = false;
        out.push_back(canopen::sdo_upload_reply_segmented(5, 0x1008, 0, 16));
      } else if (s.kind == canopen::SdoKind::kUploadSegmentRequest && at >= 0 && s.toggle == toggle) {
        const std::size_t n = std::min<std::size_t>(7, name.size() - static_cast<std::size_t>(at));
        const auto* p = reinterpret_cast<const std::uint8_t*>(name.data()) + at;
        out.push_back(canopen::sdo_upload_segment(5, toggle, {p, n}, static_cast<std::size_t>(at) + n == name.size()));
        at += static_cast<int>(n);
        toggle = !toggle;
      } else {
        out.push_back(canopen::sdo_abort(5, 0x1008, 0, canopen::abort::kToggle, true));
      }
      if (spoil) spoil(requests, out);
      ++requests;
      return out;
    };
  }
  ScriptedServer server;
  const std::string name = "CiA402 servo 3kW";
  std::function<void(int, std::vector<Frame>&)> spoil;
  int requests = 0, at = -1;
  bool toggle = false;
  std::vector<std::uint32_t> aborts;  // what the client aborted with
};

// One exchange that goes wrong (the server repeats its first segment: the
// toggle bit does not alternate) is aborted on the bus with 0x05030000,
// the answers still waiting are dropped, and the transfer is tried again
// from its initiate. It used to be final: only timeouts were tried again.
TEST(SdoClient, ABrokenSegmentedTransferIsAbortedThenTriedAgain) {
  FakeTransport t("fake0");
  NameServer s(t);
  s.spoil = [](int n, std::vector<Frame>& out) {
    if (n == 1) out.push_back(out.front());  // segment 0, twice
  };
  drives::SdoClient c(t, 5, 50'000'000, {}, 1);
  const drives::SdoResult r = c.read_bytes(0x1008, 0);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(std::string(r.data.begin(), r.data.end()), s.name) << "no byte of the broken attempt in the result";
  EXPECT_EQ(r.attempts, 2);
  EXPECT_EQ(c.retried(), 1);
  EXPECT_EQ(c.last_retry(), "SDO read 0x1008 sub 0: segment toggle bit not alternated (expected 1)");
  EXPECT_EQ(s.aborts, std::vector<std::uint32_t>{canopen::abort::kToggle});
  // Initiate, segment 0, segment 1 (answered by the repeated 0), the abort;
  // then the whole transfer again.
  ASSERT_EQ(t.log.size(), 8u);
  EXPECT_EQ(t.log[3], canopen::sdo_abort(5, 0x1008, 0, canopen::abort::kToggle, false));
  EXPECT_EQ(t.log[4], canopen::sdo_upload(5, 0x1008, 0));
  // Without retries it is an error that says what went wrong and what the
  // master did about it.
  FakeTransport t0("fake1");
  NameServer s0(t0);
  s0.spoil = s.spoil;
  drives::SdoClient once(t0, 5, 50'000'000);
  const drives::SdoResult r0 = once.read_bytes(0x1008, 0);
  EXPECT_FALSE(r0.ok);
  EXPECT_TRUE(r0.protocol_error);
  EXPECT_EQ(r0.error,
            "SDO read 0x1008 sub 0: segment toggle bit not alternated (expected 1); the master aborted the transfer, "
            "0x05030000 (toggle bit not alternated)");
}

// The other ways one exchange goes wrong, each tried again: an answer of
// the wrong kind (the initiate's answer repeated where segment 0 belongs),
// and the drive's own protocol abort (it got a segment request twice).
TEST(SdoClient, AWrongAnswerAndADrivesProtocolAbortAreTriedAgain) {
  {
    FakeTransport t("fake0");
    NameServer s(t);
    s.spoil = [](int n, std::vector<Frame>& out) {
      if (n == 0) out.push_back(out.front());
    };
    drives::SdoClient c(t, 5, 50'000'000, {}, 1);
    const drives::SdoResult r = c.read_bytes(0x1008, 0);
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(c.last_retry(), "SDO read 0x1008 sub 0: unexpected answer to segment 0 (segmented upload reply)");
    EXPECT_EQ(s.aborts, std::vector<std::uint32_t>{canopen::abort::kBadCommand});
  }
  {
    FakeTransport t("fake0");
    NameServer s(t);
    s.spoil = [](int n, std::vector<Frame>& out) {
      if (n == 1) out = {canopen::sdo_abort(5, 0x1008, 0, canopen::abort::kToggle, true)};
    };
    drives::SdoClient c(t, 5, 50'000'000, {}, 1);
    const drives::SdoResult r = c.read_bytes(0x1008, 0);
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(c.last_retry(), "SDO read 0x1008 sub 0: aborted by the drive, 0x05030000 (toggle bit not alternated)");
    EXPECT_TRUE(s.aborts.empty()) << "the drive ended it itself";
  }
  {  // An expedited read answered with a download reply (stale, or wrong).
    FakeTransport t("fake0");
    ScriptedServer server(t);
    int n = 0;
    server.reply = [&](const Frame& f) -> std::vector<Frame> {
      const canopen::Sdo s = canopen::decode_sdo(f, false);
      if (s.kind != canopen::SdoKind::kUploadRequest) return {};
      if (n++ == 0) return {canopen::sdo_download_reply(5, s.index, s.sub)};
      return {canopen::sdo_upload_reply(5, s.index, s.sub, 0x00020192, 4)};
    };
    drives::SdoClient c(t, 5, 50'000'000, {}, 1);
    const drives::SdoResult r = c.read(0x1000, 0);
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(r.value, 0x00020192u);
    EXPECT_EQ(c.last_retry(), "SDO read 0x1000 sub 0: unexpected answer (download reply)");
    ASSERT_EQ(t.log.size(), 3u);
    EXPECT_EQ(t.log[1], canopen::sdo_abort(5, 0x1000, 0, canopen::abort::kBadCommand, false));
  }
}

// Every attempt going wrong: the last one's reason, the master's abort and
// the number of attempts; each attempt was aborted on the bus.
TEST(SdoClient, WhenEveryAttemptGoesWrongTheErrorSaysHowAndHowOften) {
  FakeTransport t("fake0");
  NameServer s(t);
  s.spoil = [&s](int, std::vector<Frame>& out) {
    if (s.at == 7) out.push_back(out.front());  // every segment 0, twice
  };
  drives::SdoClient c(t, 5, 50'000'000, {}, 2);
  const drives::SdoResult r = c.read_bytes(0x1008, 0);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.attempts, 3);
  EXPECT_EQ(r.error,
            "SDO read 0x1008 sub 0: segment toggle bit not alternated (expected 1); the master aborted the transfer, "
            "0x05030000 (toggle bit not alternated) (3 attempts)");
  EXPECT_EQ(s.aborts, (std::vector<std::uint32_t>{canopen::abort::kToggle, canopen::abort::kToggle, canopen::abort::kToggle}));
  // The drive's answer about the object is final, whatever the retries.
  FakeTransport t2("fake1");
  ScriptedServer refusing(t2);
  refusing.reply = [](const Frame& f) -> std::vector<Frame> {
    const canopen::Sdo q = canopen::decode_sdo(f, false);
    return {canopen::sdo_abort(5, q.index, q.sub, canopen::abort::kReadOnly, true)};
  };
  drives::SdoClient c2(t2, 5, 50'000'000, {}, 2);
  const drives::SdoResult w = c2.write(0x1017, 0, 20, 2);
  EXPECT_EQ(w.attempts, 1);
  EXPECT_EQ(w.error, "SDO write 0x1017 sub 0 = 0x00000014: aborted by the drive, 0x06010002 (attempt to write a read only object)");
  EXPECT_EQ(t2.log.size(), 1u);
}

// The simulated drive serves its device name by segmented upload.
TEST(SdoClient, ReadsTheSimulatedDrivesDeviceName) {
  FakeTransport t("fake0");
  const std::int64_t clock = 0;
  SimDrives d(t, clock);
  d.add(5);
  drives::SdoClient c(t, 5, 50'000'000);
  const drives::SdoResult r = c.read_bytes(0x1008, 0);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(std::string(r.data.begin(), r.data.end()), "stewart-drive-sim");
  const drives::SdoResult v = c.read_bytes(0x100A, 0);
  ASSERT_TRUE(v.ok) << v.error;
  EXPECT_EQ(std::string(v.data.begin(), v.data.end()), "0.1.0");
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
      else if (s.kind == canopen::SdoKind::kUploadSegmentRequest)
        std::snprintf(buf, sizeof buf, "SEG %d", s.toggle ? 1 : 0);
      else if (s.kind == canopen::SdoKind::kAbort)
        std::snprintf(buf, sizeof buf, "ABORT %04X:%u %08X", s.index, s.sub, s.abort_code);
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
      "NMT 82",           "R 1000:0",          "R 6502:0",          "R 6076:0",
      "R 1018:1",         "R 1018:2",          "R 1018:3",          "R 1018:4",
      "R 1008:0",         "SEG 0",             "SEG 1",             "SEG 0",  // "stewart-drive-sim": 17 bytes, segmented
      "W 1017:0=14",
      "W 1016:1=7F003C",  "W 1400:1=80000202", "W 1600:0=0",        "W 1600:1=60400010", "W 1600:2=60710010",
      "W 1600:0=2",       "W 1400:2=1",        "W 1400:1=202",      "W 1401:1=80000302", "W 1402:1=80000402",
      "W 1403:1=80000502", "W 1800:1=80000182", "W 1A00:0=0",       "W 1A00:1=60410010", "W 1A00:2=60640020",
      "W 1A00:3=60770010", "W 1A00:0=3",        "W 1800:2=1",       "W 1800:1=182",      "W 1801:1=80000282",
      "W 1802:1=80000382", "W 1803:1=80000482", "W 1006:0=3E8",     "W 605A:0=6",
      "W 6007:0=3",       "R 60FE:1",         "R 60FE:2",          "W 6072:0=BB8",      "W 6060:0=A",        "R 6061:0",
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
  // Who each drive is.
  const drives::DriveIdentity& id = rig.act->identity(1);
  EXPECT_EQ(id.vendor, 0x00535457u);
  EXPECT_EQ(id.product, 0x00000402u);
  EXPECT_EQ(id.serial, 2u);
  EXPECT_EQ(id.name, "stewart-drive-sim");
  EXPECT_EQ(drives::describe(id), "\"stewart-drive-sim\" vendor 0x00535457 product 0x00000402 revision 0x00010000 serial 0x00000002");
}

// One SDO exchange of leg 3's boot that goes wrong on the bus, as frames the
// user-space bus repeated (and a real bus may: a frame whose last bit one
// receiver saw corrupted is sent again, and the others get it twice).
struct BadTransfer {
  const char* name;
  bool to_drive;      // the master's frame repeated (else the drive's)
  canopen::SdoKind kind;  // the first frame of this kind for node 3 comes twice
  const char* says;   // the reason, after "SDO read 0x1008 sub 0: "
};

void PrintTo(const BadTransfer& p, std::ostream* os) { *os << p.name; }

class BootSurvives : public ::testing::TestWithParam<BadTransfer> {};

// Arms the rig's bus to repeat the first frame of leg 3's SDO that is of the
// given kind (every one of them when `every`).
void repeat_once(Rig& rig, const BadTransfer& p, bool every = false) {
  auto armed = std::make_shared<bool>(true);
  const std::uint32_t id = p.to_drive ? canopen::sdo_request_id(3) : canopen::sdo_response_id(3);
  auto pick = [=](const Frame& f) {
    if (!*armed || f.id != id || canopen::decode_sdo(f, !p.to_drive).kind != p.kind) return false;
    if (p.kind == canopen::SdoKind::kUploadSegment && (f.data[0] & 0x10) != 0) return false;  // segment 0 (toggle 0)
    *armed = every;
    return true;
  };
  (p.to_drive ? rig.bus[0]->repeat_out : rig.bus[0]->repeat_in) = pick;
}

// Nothing enabled: no RPDO, no NMT start, and no enable.
void expect_nothing_enabled(Rig& rig) {
  for (const Frame& f : rig.bus[0]->log) {
    EXPECT_NE(classify(f.id).kind, CobKind::kRpdo) << "an RPDO was sent";
    if (f.id == canopen::kNmtId) {
      EXPECT_NE(f.data[0], 0x01) << "NMT start sent";
    }
  }
  EXPECT_FALSE(rig.act->request_enable().ok());
}

// With [can] sdo_retries = 1 the boot survives the bad transfer: leg 3's
// device name is read again and the retry is noted with its reason.
// Without retries the boot stops, naming the leg, the object and what went
// wrong, with nothing enabled. (Before, only a timeout was tried again.)
TEST_P(BootSurvives, OneBadTransfer) {
  const BadTransfer p = GetParam();
  const std::string reason = std::string("SDO read 0x1008 sub 0: ") + p.says;
  drives::MasterOptions o = Rig::default_options();
  o.sdo_retries = 1;
  o.sdo_timeout = 0.05;
  Rig rig(1, o);
  repeat_once(rig, p);
  const hal::Result r = rig.act->boot();
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(rig.act->identity(2).name, "stewart-drive-sim");
  EXPECT_EQ(rig.act->identity(2).sdo_retries, 1);
  EXPECT_EQ(rig.act->identity(2).sdo_retry, reason);
  for (int leg : {0, 1, 3, 4, 5}) EXPECT_EQ(rig.act->identity(leg).sdo_retries, 0) << "leg " << leg + 1;
  const std::vector<std::string> frames = frames_for(*rig.bus[0], 3);
  EXPECT_EQ(std::count(frames.begin(), frames.end(), "R 1008:0"), 2) << "the transfer, tried again from its initiate";
  if (!p.to_drive) {
    EXPECT_NE(std::find_if(frames.begin(), frames.end(), [](const std::string& f) { return f.rfind("ABORT 1008:0", 0) == 0; }),
              frames.end())
        << "the master ended the broken transfer on the bus";
  }
  ASSERT_TRUE(rig.act->request_enable().ok());

  o.sdo_retries = 0;
  Rig once(1, o);
  repeat_once(once, p);
  const hal::Result f = once.act->boot();
  ASSERT_FALSE(f.ok);
  EXPECT_NE(f.message.find("leg 3 (node 3 on bus fake0): " + reason), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("; nothing was enabled"), std::string::npos) << f.message;
  expect_nothing_enabled(once);
}

INSTANTIATE_TEST_SUITE_P(
    Bus, BootSurvives,
    ::testing::Values(
        BadTransfer{"repeated_segment", false, canopen::SdoKind::kUploadSegment, "segment toggle bit not alternated (expected 1)"},
        BadTransfer{"repeated_initiate_answer", false, canopen::SdoKind::kUploadReplySegmented,
                    "unexpected answer to segment 0 (segmented upload reply)"},
        BadTransfer{"repeated_request", true, canopen::SdoKind::kUploadSegmentRequest,
                    "aborted by the drive, 0x05030000 (toggle bit not alternated)"}),
    [](const ::testing::TestParamInfo<BadTransfer>& p) { return std::string(p.param.name); });

// Every attempt going wrong: the boot stops with the reason, the master's
// abort and the number of attempts, nothing enabled; the retries are noted.
TEST(Boot, FailsCleanlyWhenEveryRetryOfATransferGoesWrong) {
  drives::MasterOptions o = Rig::default_options();
  o.sdo_retries = 2;
  o.sdo_timeout = 0.05;
  Rig rig(1, o);
  repeat_once(rig, BadTransfer{"", false, canopen::SdoKind::kUploadSegment, ""}, true);
  const hal::Result r = rig.act->boot();
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.message,
            "leg 3 (node 3 on bus fake0): SDO read 0x1008 sub 0: segment toggle bit not alternated (expected 1); the master "
            "aborted the transfer, 0x05030000 (toggle bit not alternated) (3 attempts); nothing was enabled");
  EXPECT_EQ(rig.act->identity(2).sdo_retries, 2);
  expect_nothing_enabled(rig);
}

// Only 0x1018 sub 1 is mandatory: a drive without a device name, product,
// revision or serial boots, and says so.
TEST(Boot, ADriveWithoutTheOptionalIdentityObjectsBoots) {
  Rig rig(1, Rig::default_options(), [](Rig& r) {
    r.drive(2).refuse_object(0x1008, 0, canopen::abort::kNoObject);
    r.drive(2).refuse_object(0x1018, 2, canopen::abort::kNoSubindex);
    r.drive(2).refuse_object(0x1018, 3, canopen::abort::kNoSubindex);
    r.drive(2).refuse_object(0x1018, 4, canopen::abort::kNoSubindex);
  });
  const hal::Result r = rig.act->boot();
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(drives::describe(rig.act->identity(2)), "(no device name) vendor 0x00535457");
  // A drive without 0x1018 sub 1 is not a CiA 301 device: refused.
  Rig bad(1, Rig::default_options(), [](Rig& b) { b.drive(4).refuse_object(0x1018, 1, canopen::abort::kNoObject); });
  const hal::Result br = bad.act->boot();
  ASSERT_FALSE(br.ok);
  EXPECT_NE(br.message.find("leg 5 (node 5 on bus fake0): SDO read 0x1018 sub 1: aborted by the drive, 0x06020000"),
            std::string::npos)
      << br.message;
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

// A drive whose boot-up message never comes (already up, or the frame was
// lost) is found by an SDO read of 0x1000 after boot_timeout, and boots.
TEST(Boot, ADriveWithoutABootUpMessageIsFoundByAnSdoProbe) {
  Rig rig(1, Rig::default_options(), {}, [](int leg, drive_sim::DriveSettings& d) { d.sends_boot_up = leg != 2; });
  const hal::Result r = rig.act->boot();
  ASSERT_TRUE(r.ok) << r.message;
  for (int i = 0; i < hal::kLegs; ++i) EXPECT_EQ(rig.act->identity(i).boot_up_seen, i != 2) << "leg " << i + 1;
  ASSERT_TRUE(rig.act->request_enable().ok());
  for (int k = 0; k < 6; ++k) rig.cycle();
  EXPECT_EQ(rig.fb.leg[2].state, hal::DriveState::kEnabled);
}

// A drive without 0x1016 cannot watch the master's heartbeat: refused,
// naming the way out; with drive_watches_master = "none" for it, it boots
// and nothing is written to its 0x1016.
TEST(Boot, ADriveWithoutAHeartbeatConsumerRunsOnlyWhenItsWatchIsNone) {
  const auto no_1016 = [](Rig& r) { r.drive(3).refuse_object(0x1016, 1, canopen::abort::kNoObject); };
  Rig refused(1, Rig::default_options(), no_1016);
  const hal::Result r = refused.act->boot();
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.message.find("leg 4 (node 4 on bus fake0): SDO write 0x1016 sub 1"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("drive_watches_master = \"none\" runs it without"), std::string::npos) << r.message;

  Rig none(1, Rig::default_options(), [&](Rig& rig) {
    no_1016(rig);
    rig.watch[3] = drives::MasterWatch::kNone;
  });
  const hal::Result ok = none.act->boot();
  ASSERT_TRUE(ok.ok) << ok.message;
  std::uint32_t v = 0;
  std::uint8_t size = 0;
  ASSERT_EQ(none.drive(2).read_object(0x1016, 1, v, size), 0u);
  EXPECT_EQ(v >> 16, 127u) << "leg 3 watches the master";
  ASSERT_TRUE(none.act->request_enable().ok());
  for (int k = 0; k < 6; ++k) none.cycle();
  EXPECT_EQ(none.fb.leg[3].state, hal::DriveState::kEnabled);
}

// drive_watches_master = "node-guarding": its heartbeat off, guard time and
// life time factor written; the master's guard requests (with its heartbeat,
// every 20 ms) are answered, the answers stand for the drive's heartbeat: a
// drive that stops answering is lost as one whose heartbeat stops.
TEST(Boot, ANodeGuardedDriveIsWatchedByItsAnswers) {
  Rig rig(1, Rig::default_options(), [](Rig& r) { r.watch[2] = drives::MasterWatch::kNodeGuarding; });
  const hal::Result ok = rig.act->boot();
  ASSERT_TRUE(ok.ok) << ok.message;
  std::uint32_t v = 0;
  std::uint8_t size = 0;
  ASSERT_EQ(rig.drive(2).read_object(0x1017, 0, v, size), 0u);
  EXPECT_EQ(v, 0u);
  ASSERT_EQ(rig.drive(2).read_object(0x100C, 0, v, size), 0u);
  EXPECT_EQ(v, 20u);
  ASSERT_EQ(rig.drive(2).read_object(0x100D, 0, v, size), 0u);
  EXPECT_EQ(v, 3u);
  ASSERT_EQ(rig.drive(1).read_object(0x100C, 0, v, size), 0u);
  EXPECT_EQ(v, 0u) << "a heartbeat drive is not guarded";
  rig.bus[0]->log.clear();
  for (int k = 0; k < 200; ++k) rig.cycle();
  for (int i = 0; i < hal::kLegs; ++i) EXPECT_EQ(rig.fb.leg[static_cast<std::size_t>(i)].link, hal::LinkFault::kNone) << "leg " << i + 1;
  int requests = 0;
  for (const Frame& f : rig.bus[0]->log) requests += canopen::is_guard_request(f, 3) ? 1 : 0;
  EXPECT_EQ(requests, 10) << "one every 20 ms";
  rig.drive(2).go_silent();
  for (int k = 0; k < 100; ++k) rig.cycle();
  EXPECT_EQ(rig.fb.leg[2].link, hal::LinkFault::kHeartbeatLost);
  EXPECT_EQ(rig.fb.leg[1].link, hal::LinkFault::kNone);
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

// 0x605A = 6 (quick stop ramp, then stay in quick stop active: what
// FAULT_HOLD relies on). A drive without the object boots, flagged (stewartd
// warns); one that refuses the value is refused.
TEST(Boot, TheQuickStopOptionIsWrittenOrItsAbsenceFlagged) {
  Rig rig;
  ASSERT_TRUE(rig.act->boot().ok);
  std::uint32_t v = 0;
  std::uint8_t size = 0;
  ASSERT_EQ(rig.drive(0).read_object(0x605A, 0, v, size), 0u);
  EXPECT_EQ(v, 6u);
  EXPECT_TRUE(rig.act->identity(0).quick_stop_option);
  Rig without(1, Rig::default_options(), [](Rig& r) { r.drive(1).refuse_object(0x605A, 0, canopen::abort::kNoObject); });
  ASSERT_TRUE(without.act->boot().ok);
  EXPECT_FALSE(without.act->identity(1).quick_stop_option);
  EXPECT_TRUE(without.act->identity(0).quick_stop_option);
  Rig refusing(1, Rig::default_options(), [](Rig& r) { r.drive(1).refuse_object(0x605A, 0, canopen::abort::kValueRange); });
  const hal::Result r = refusing.act->boot();
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.message.find("SDO write 0x605A sub 0 = 0x00000006: aborted by the drive, 0x06090030"), std::string::npos) << r.message;
}

// [can.drive] quick_stop_deceleration: 0x6085 in position units per s^2
// where the drive has it (20 m/s^2 x 13107200 counts/m); a drive without it
// boots, flagged (stewartd notes its own rate applies).
TEST(Boot, TheQuickStopDecelerationIsWrittenWhereTheDriveHasIt) {
  drives::MasterOptions o = Rig::default_options();
  o.quick_stop_deceleration = 20.0;
  Rig rig(1, o, [](Rig& r) { r.drive(2).refuse_object(0x6085, 0, canopen::abort::kNoObject); });
  ASSERT_TRUE(rig.act->boot().ok);
  std::uint32_t v = 0;
  std::uint8_t size = 0;
  ASSERT_EQ(rig.drive(0).read_object(0x6085, 0, v, size), 0u);
  EXPECT_EQ(v, 262144000u);
  EXPECT_TRUE(rig.act->identity(0).quick_stop_deceleration);
  EXPECT_FALSE(rig.act->identity(2).quick_stop_deceleration);
}

// A brake test's hold left set on a drive (a stewartd killed in the middle
// of --brake-test; a reset of communication keeps 0x60FE) is released at
// boot, that drive's other outputs as they were; a drive without 0x60FE boots.
TEST(Boot, ABrakeTestsHoldLeftSetIsReleasedAndOtherOutputsKept) {
  Rig rig(1, Rig::default_options(), [](Rig& r) {
    ASSERT_EQ(r.drive(1).write_object(0x60FE, 2, 0x00010001u, 4, 0.0), 0u);
    ASSERT_EQ(r.drive(1).write_object(0x60FE, 1, 0x00010001u, 4, 0.0), 0u);
    r.drive(4).refuse_object(0x60FE, drive_sim::SimulatedDrive::kAnySub, canopen::abort::kNoObject);
  });
  ASSERT_TRUE(rig.drive(1).brake_set());
  const hal::Result r = rig.act->boot();
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_FALSE(rig.drive(1).brake_set());
  std::uint32_t v = 0;
  std::uint8_t size = 0;
  ASSERT_EQ(rig.drive(1).read_object(0x60FE, 1, v, size), 0u);
  EXPECT_EQ(v, 0x00010000u);
  ASSERT_EQ(rig.drive(1).read_object(0x60FE, 2, v, size), 0u);
  EXPECT_EQ(v, 0x00010000u) << "the mask's bit 0 cleared too, its other bits kept";
}

// The brake test's hold (hal::Actuators::hold_brakes): every drive's mask
// then its "set brake" bit, and back; a drive that refuses 0x60FE fails it
// naming the leg and the object, and the drives before it are released.
TEST(HoldBrakes, SetsAndReleasesEveryDrivesBrakeOrNone) {
  Rig rig;
  ASSERT_TRUE(rig.act->boot().ok);
  // A drive output of the installation's own (bit 8) stays as it is.
  ASSERT_EQ(rig.drive(4).write_object(0x60FE, 2, 0x100u, 4, 0.0), 0u);
  ASSERT_EQ(rig.drive(4).write_object(0x60FE, 1, 0x100u, 4, 0.0), 0u);
  ASSERT_TRUE(rig.act->hold_brakes(true)) << rig.act->hold_brakes_error();
  for (int i = 0; i < hal::kLegs; ++i) EXPECT_TRUE(rig.drive(i).brake_set()) << "leg " << i + 1;
  std::uint32_t v = 0;
  std::uint8_t size = 0;
  ASSERT_EQ(rig.drive(4).read_object(0x60FE, 1, v, size), 0u);
  EXPECT_EQ(v, 0x101u);
  ASSERT_TRUE(rig.act->hold_brakes(false)) << rig.act->hold_brakes_error();
  for (int i = 0; i < hal::kLegs; ++i) EXPECT_FALSE(rig.drive(i).brake_set()) << "leg " << i + 1;
  ASSERT_EQ(rig.drive(4).read_object(0x60FE, 1, v, size), 0u);
  EXPECT_EQ(v, 0x100u);
  ASSERT_EQ(rig.drive(4).read_object(0x60FE, 2, v, size), 0u);
  EXPECT_EQ(v, 0x100u);

  Rig refusing(1, Rig::default_options(),
               [](Rig& r) { r.drive(3).refuse_object(0x60FE, drive_sim::SimulatedDrive::kAnySub, canopen::abort::kNoObject); });
  ASSERT_TRUE(refusing.act->boot().ok);
  EXPECT_FALSE(refusing.act->hold_brakes(true));
  EXPECT_NE(refusing.act->hold_brakes_error().find("leg 4"), std::string::npos) << refusing.act->hold_brakes_error();
  EXPECT_NE(refusing.act->hold_brakes_error().find("0x60FE"), std::string::npos) << refusing.act->hold_brakes_error();
  for (int i = 0; i < hal::kLegs; ++i) EXPECT_FALSE(refusing.drive(i).brake_set()) << "leg " << i + 1;
}

// Booted for homing (stewartd --home): the homing objects, the low torque
// limit and mode 6 instead of 10; a drive without homing mode is refused.
TEST(Boot, ForHomingTheDrivesGetTheHomingObjectsAndMode6) {
  drives::MasterOptions o = Rig::default_options();
  o.homing.run = true;
  o.homing.method = 19;
  o.homing.speed = 131072;
  o.homing.acceleration = 655360;
  o.homing.torque_permille = 1160;
  for (int i = 0; i < hal::kLegs; ++i) o.homing.home_offset[static_cast<std::size_t>(i)] = 1000 * (i + 1);
  Rig rig(1, o);
  ASSERT_TRUE(rig.act->boot().ok);
  auto read = [&](int leg, std::uint16_t index, std::uint8_t sub) {
    std::uint32_t v = 0;
    std::uint8_t size = 0;
    EXPECT_EQ(rig.drive(leg).read_object(index, sub, v, size), 0u);
    return v;
  };
  EXPECT_EQ(read(0, 0x6098, 0), 19u);
  EXPECT_EQ(read(0, 0x6099, 1), 131072u);
  EXPECT_EQ(read(0, 0x6099, 2), 131072u);
  EXPECT_EQ(read(0, 0x609A, 0), 655360u);
  EXPECT_EQ(read(4, 0x607C, 0), 5000u);
  EXPECT_EQ(read(0, 0x6072, 0), 1160u);
  EXPECT_EQ(read(0, 0x6061, 0), 6u);
  drives::MasterOptions again = o;
  Rig without(1, again, [](Rig& r) { r.drive(3).refuse_object(0x6098, 0, canopen::abort::kNoObject); });
  const hal::Result r = without.act->boot();
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.message.find("leg 4"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("0x6098"), std::string::npos) << r.message;
}

TEST(Boot, AnotherMakeOfDriveIsRefusedWhenTheIdentityIsExpected) {
  drives::MasterOptions o = Rig::default_options();
  o.expect_vendor = 0x00535457;
  o.expect_product = 0x402;
  Rig same(1, o);
  EXPECT_TRUE(same.act->boot().ok);
  o.expect_product = 0x403;
  Rig other(1, o);
  const hal::Result r = other.act->boot();
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.message.find("leg 1 (node 1 on bus fake0): product code (0x1018 sub 2) 0x00000402 is not [can.drive] "
                           "expect_product = 0x00000403; nothing was enabled"),
            std::string::npos)
      << r.message;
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

namespace stewart::test {
namespace {

// The drive profile's values ([can.drive] dcf, [can.drive.sdo]) go to every
// drive at boot, $NODEID resolved per drive, and are read back.
TEST(BootWrites, TheProfilesValuesAreWrittenToEveryDriveAndReadBack) {
  drives::MasterOptions o = Rig::default_options();
  o.boot_writes = {
      canopen::BootWrite{0x2000, 1, canopen::dtype::kUint32, "$NODEID+0x53540000", "drive.dcf:41"},
      canopen::BootWrite{0x2000, 2, canopen::dtype::kUint32, "2026", "[can.drive.sdo] \"0x2000:2\""},
  };
  Rig rig(2, o);
  const hal::Result r = rig.act->boot();
  ASSERT_TRUE(r.ok) << r.message;
  for (int i = 0; i < hal::kLegs; ++i) {
    std::uint32_t v = 0;
    std::uint8_t size = 0;
    ASSERT_EQ(rig.drive(i).read_object(0x2000, 1, v, size), 0u);
    EXPECT_EQ(v, 0x53540000u + static_cast<std::uint32_t>(i + 1)) << "leg " << i + 1;
    ASSERT_EQ(rig.drive(i).read_object(0x2000, 2, v, size), 0u);
    EXPECT_EQ(v, 2026u);
  }
  // The upload after each download: the value was read back.
  int uploads = 0;
  for (const Frame& f : rig.bus[0]->log)
    if (f.id == 0x601 && (f.data[0] & 0xE0) == 0x40 && f.data[1] == 0x00 && f.data[2] == 0x20) ++uploads;
  EXPECT_EQ(uploads, 2) << "node 1: 0x2000 sub 1 and sub 2 read back";
}

TEST(BootWrites, ARefusedValueNamesWhereItCameFrom) {
  drives::MasterOptions o = Rig::default_options();
  o.boot_writes = {canopen::BootWrite{0x2000, 3, canopen::dtype::kUint32, "1", "drive.dcf:52"}};
  Rig rig(1, o);
  const hal::Result r = rig.act->boot();
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.message.find("leg 1 (node 1 on bus fake0): SDO write 0x2000 sub 3"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("(drive.dcf:52)"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("nothing was enabled"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace stewart::test

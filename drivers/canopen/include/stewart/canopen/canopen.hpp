// CANopen (CiA 301) frame codecs: the subset a motion-base master and its
// drives speak. NMT, SYNC, heartbeat, EMCY, expedited SDO, PDO mapping and
// packing, and the bus time a cycle costs. Pure functions on can::Frame: no
// I/O, no allocation, no exceptions; every decoder accepts any frame and says
// when it is not what it looks for (the fuzzers rely on that).
//
// Identifiers are those of the pre-defined connection set; all multi-byte
// fields are little-endian. Facts: docs/canopen-cia402.md in the shared docs,
// CiA 301 as quoted by CANopenNode and python-canopen.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "stewart/can/frame.hpp"

namespace stewart::canopen {

using can::Frame;

inline constexpr std::uint8_t kMaxNode = 127;
inline constexpr bool valid_node(int node) noexcept { return node >= 1 && node <= kMaxNode; }

// ------------------------------------------------------------- COB-IDs
inline constexpr std::uint32_t kNmtId = 0x000;
inline constexpr std::uint32_t kSyncId = 0x080;
inline constexpr std::uint32_t emcy_id(std::uint8_t node) noexcept { return 0x080u + node; }
// n = 1..4
inline constexpr std::uint32_t tpdo_id(int n, std::uint8_t node) noexcept { return 0x180u + 0x100u * static_cast<std::uint32_t>(n - 1) + node; }
inline constexpr std::uint32_t rpdo_id(int n, std::uint8_t node) noexcept { return 0x200u + 0x100u * static_cast<std::uint32_t>(n - 1) + node; }
inline constexpr std::uint32_t sdo_response_id(std::uint8_t node) noexcept { return 0x580u + node; }  // drive -> master
inline constexpr std::uint32_t sdo_request_id(std::uint8_t node) noexcept { return 0x600u + node; }   // master -> drive
inline constexpr std::uint32_t heartbeat_id(std::uint8_t node) noexcept { return 0x700u + node; }

// What a (11-bit, pre-defined connection set) identifier is.
enum class CobKind : std::uint8_t { kNmt, kSync, kEmcy, kTpdo, kRpdo, kSdoResponse, kSdoRequest, kHeartbeat, kOther };
struct CobInfo {
  CobKind kind = CobKind::kOther;
  std::uint8_t node = 0;  // 0 for NMT/SYNC/other
  std::uint8_t pdo = 0;   // 1..4 for PDOs
};
CobInfo classify(std::uint32_t id) noexcept;
const char* to_string(CobKind k) noexcept;

// ------------------------------------------------------------- NMT
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};
const char* to_string(NmtCommand c) noexcept;
Frame nmt(NmtCommand c, std::uint8_t node /* 0 = all */) noexcept;
// False unless the frame is a well-formed NMT command (id 0, 2 bytes, known command).
bool decode_nmt(const Frame& f, NmtCommand& c, std::uint8_t& node) noexcept;

// ------------------------------------------------------------- SYNC
// counter 0 = no counter byte (0x1019 = 0); 1..240 = a one-byte counter.
Frame sync_frame(std::uint8_t counter = 0) noexcept;
bool is_sync(const Frame& f) noexcept;

// ------------------------------------------------------------- heartbeat
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};
const char* to_string(NmtState s) noexcept;
Frame heartbeat(std::uint8_t node, NmtState s) noexcept;
// False unless the frame is a heartbeat (0x701..0x77F, 1 byte, a known state).
bool decode_heartbeat(const Frame& f, std::uint8_t& node, NmtState& s) noexcept;
// Node guarding (CiA 301): the master's remote request on 0x700 + node, and
// the node's answer, its NMT state with bit 7 toggling from 0 after a reset
// of communication (decode_heartbeat() reads the state of either).
Frame guard_request(std::uint8_t node) noexcept;
Frame guard_reply(std::uint8_t node, NmtState s, bool toggle) noexcept;
bool is_guard_request(const Frame& f, std::uint8_t node) noexcept;

// ------------------------------------------------------------- EMCY
struct Emcy {
  std::uint16_t code = 0;           // error code (0x0000 = error reset / no error)
  std::uint8_t error_register = 0;  // 0x1001
  std::array<std::uint8_t, 5> vendor{};
};
Frame emcy(std::uint8_t node, const Emcy& e) noexcept;
// False unless the frame is an EMCY (0x081..0x0FF, 8 bytes).
bool decode_emcy(const Frame& f, std::uint8_t& node, Emcy& e) noexcept;
// The class of an error code, e.g. "current", "voltage", "temperature",
// "communication: heartbeat / life guard", "following error".
const char* emcy_text(std::uint16_t code) noexcept;

// ------------------------------------------------------------- SDO
// Expedited transfers (<= 4 bytes in the initiate frame) and segmented ones
// (CiA 301: the initiate frame carries the length, then segments of up to 7
// bytes each, client and server alternating, a toggle bit flipping from 0 on
// every segment, the last one flagged). Block transfers are not used.
enum class SdoKind : std::uint8_t {
  kDownloadRequest,           // master writes, expedited (client -> server)
  kDownloadReply,             // server confirms a write (expedited, or ready for segments)
  kUploadRequest,             // master reads
  kUploadReply,               // server answers a read, expedited
  kAbort,                     // either side aborts (abort_code)
  kDownloadRequestSegmented,  // initiate a segmented write: value = the length when size_known
  kUploadReplySegmented,      // the answer to a read is segmented: value = the length when size_known
  kDownloadSegment,           // client: one segment of a write (toggle, last, segment)
  kDownloadSegmentReply,      // server: segment received (toggle)
  kUploadSegmentRequest,      // client: the next segment, please (toggle)
  kUploadSegment,             // server: one segment of a read (toggle, last, segment)
  kUnsupported,               // a block transfer (valid CANopen, not used here)
  kMalformed,                 // not an SDO frame (length, reserved bits)
};
const char* to_string(SdoKind k) noexcept;

struct Sdo {
  SdoKind kind = SdoKind::kMalformed;
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint32_t value = 0;   // data, little-endian, zero-extended
  std::uint8_t size = 0;     // data bytes 1..4 (0 when not indicated)
  std::uint32_t abort_code = 0;
  // Segmented transfers. Segment frames carry no index or sub-index.
  bool size_known = false;   // initiate: value holds the length
  bool toggle = false;       // segments: the toggle bit
  bool last = false;         // segments: no more to follow
  std::uint8_t segment_len = 0;            // data bytes in this segment, 0..7
  std::array<std::uint8_t, 7> segment{};   // the segment's data (bytes past segment_len are 0)
};

// Client (master) side, to sdo_request_id(node).
Frame sdo_download(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) noexcept;
Frame sdo_upload(std::uint8_t node, std::uint16_t index, std::uint8_t sub) noexcept;
// Server (drive) side, to sdo_response_id(node).
Frame sdo_download_reply(std::uint8_t node, std::uint16_t index, std::uint8_t sub) noexcept;
Frame sdo_upload_reply(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) noexcept;
// Segmented transfers. Client: initiate a write of `length` bytes; each
// segment (up to 7 bytes of `data`); ask for the next segment of a read.
Frame sdo_download_segmented(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t length) noexcept;
Frame sdo_download_segment(std::uint8_t node, bool toggle, std::span<const std::uint8_t> data, bool last) noexcept;
Frame sdo_upload_segment_request(std::uint8_t node, bool toggle) noexcept;
// Server: the answer to a read is `length` bytes in segments; one segment;
// a segment of a write received.
Frame sdo_upload_reply_segmented(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t length) noexcept;
Frame sdo_upload_segment(std::uint8_t node, bool toggle, std::span<const std::uint8_t> data, bool last) noexcept;
Frame sdo_download_segment_reply(std::uint8_t node, bool toggle) noexcept;
// Either side: from_server selects the identifier (response vs request).
Frame sdo_abort(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t code, bool from_server) noexcept;
// Decodes the payload of an SDO frame, either direction: `from_server`
// says which command specifiers are which (they overlap between the two).
Sdo decode_sdo(const Frame& f, bool from_server) noexcept;

// Abort codes (CiA 301 table 22).
namespace abort {
inline constexpr std::uint32_t kToggle = 0x05030000;
inline constexpr std::uint32_t kTimeout = 0x05040000;
inline constexpr std::uint32_t kBadCommand = 0x05040001;
inline constexpr std::uint32_t kUnsupportedAccess = 0x06010000;
inline constexpr std::uint32_t kWriteOnly = 0x06010001;
inline constexpr std::uint32_t kReadOnly = 0x06010002;
inline constexpr std::uint32_t kNoObject = 0x06020000;
inline constexpr std::uint32_t kCannotMap = 0x06040041;
inline constexpr std::uint32_t kPdoTooLong = 0x06040042;
inline constexpr std::uint32_t kParameterIncompatible = 0x06040043;
inline constexpr std::uint32_t kHardware = 0x06060000;
inline constexpr std::uint32_t kLengthMismatch = 0x06070010;
inline constexpr std::uint32_t kLengthTooHigh = 0x06070012;
inline constexpr std::uint32_t kLengthTooLow = 0x06070013;
inline constexpr std::uint32_t kNoSubindex = 0x06090011;
inline constexpr std::uint32_t kValueRange = 0x06090030;
inline constexpr std::uint32_t kValueTooHigh = 0x06090031;
inline constexpr std::uint32_t kValueTooLow = 0x06090032;
inline constexpr std::uint32_t kGeneral = 0x08000000;
inline constexpr std::uint32_t kCannotStore = 0x08000020;
inline constexpr std::uint32_t kLocalControl = 0x08000021;
inline constexpr std::uint32_t kDeviceState = 0x08000022;
}  // namespace abort
// "object does not exist in the object dictionary", ... ("unknown abort code" otherwise).
const char* sdo_abort_text(std::uint32_t code) noexcept;

// ------------------------------------------------------------- PDOs
// One mapped object: 0x1600.. / 0x1A00.. entries, (index << 16) | (sub << 8) | bits.
struct PdoEntry {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint8_t bits = 0;  // 8, 16, 24 or 32 here (whole bytes)
  bool is_signed = false; // how unpack() extends the value (not part of the mapping)
  constexpr std::uint32_t mapping() const noexcept {
    return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
  }
};
PdoEntry decode_mapping(std::uint32_t mapping) noexcept;

struct PdoMap {
  static constexpr int kMaxEntries = 8;
  std::array<PdoEntry, kMaxEntries> entry{};
  std::uint8_t count = 0;
  // Total bytes; > 8 (or a non-byte-sized entry) makes the map invalid.
  int bytes() const noexcept;
  bool valid() const noexcept;
};

// values[i] is entry i, as raw two's-complement bits. pack() fills f.data and f.len.
bool pdo_pack(const PdoMap& map, std::span<const std::int64_t> values, Frame& f) noexcept;
// False when the frame is shorter than the map (a drive mapped something else).
bool pdo_unpack(const PdoMap& map, const Frame& f, std::span<std::int64_t> values) noexcept;

// ------------------------------------------------------------- bus time
// Bits on the wire for one classic frame with an 11-bit identifier and n data
// bytes, including the 3-bit interframe space: without stuffing, and with the
// worst-case stuff bits.
int frame_bits(int data_bytes) noexcept;
int frame_bits_worst(int data_bytes) noexcept;

// ------------------------------------------------------------- little-endian helpers
inline void put_le(std::uint8_t* p, std::uint32_t v, int bytes) noexcept {
  for (int i = 0; i < bytes; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint32_t get_le(const std::uint8_t* p, int bytes) noexcept {
  std::uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}

}  // namespace stewart::canopen

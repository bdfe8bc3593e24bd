#include "stewart/canopen/canopen.hpp"

namespace stewart::canopen {

namespace {
bool plain_11bit(const Frame& f) noexcept { return (f.flags & (Frame::kError | Frame::kExtended | Frame::kRtr)) == 0 && f.id <= 0x7FF; }
}  // namespace

CobInfo classify(std::uint32_t id) noexcept {
  CobInfo c;
  if (id > 0x7FF) return c;
  if (id == kNmtId) {
    c.kind = CobKind::kNmt;
    return c;
  }
  if (id == kSyncId) {
    c.kind = CobKind::kSync;
    return c;
  }
  const std::uint32_t fn = id & 0x780;
  const auto node = static_cast<std::uint8_t>(id & 0x7F);
  if (node == 0) return c;
  c.node = node;
  switch (fn) {
    case 0x080: c.kind = CobKind::kEmcy; break;
    case 0x180: case 0x280: case 0x380: case 0x480:
      c.kind = CobKind::kTpdo;
      c.pdo = static_cast<std::uint8_t>((fn - 0x180) / 0x100 + 1);
      break;
    case 0x200: case 0x300: case 0x400: case 0x500:
      c.kind = CobKind::kRpdo;
      c.pdo = static_cast<std::uint8_t>((fn - 0x200) / 0x100 + 1);
      break;
    case 0x580: c.kind = CobKind::kSdoResponse; break;
    case 0x600: c.kind = CobKind::kSdoRequest; break;
    case 0x700: c.kind = CobKind::kHeartbeat; break;
    default: c.node = 0; break;
  }
  return c;
}

const char* to_string(CobKind k) noexcept {
  switch (k) {
    case CobKind::kNmt: return "NMT";
    case CobKind::kSync: return "SYNC";
    case CobKind::kEmcy: return "EMCY";
    case CobKind::kTpdo: return "TPDO";
    case CobKind::kRpdo: return "RPDO";
    case CobKind::kSdoResponse: return "SDO response";
    case CobKind::kSdoRequest: return "SDO request";
    case CobKind::kHeartbeat: return "heartbeat";
    case CobKind::kOther: break;
  }
  return "other";
}

const char* to_string(NmtCommand c) noexcept {
  switch (c) {
    case NmtCommand::kStart: return "start";
    case NmtCommand::kStop: return "stop";
    case NmtCommand::kEnterPreOperational: return "enter pre-operational";
    case NmtCommand::kResetNode: return "reset node";
    case NmtCommand::kResetCommunication: return "reset communication";
  }
  return "unknown";
}

Frame nmt(NmtCommand c, std::uint8_t node) noexcept { return Frame::make(kNmtId, {static_cast<std::uint8_t>(c), node}); }

bool decode_nmt(const Frame& f, NmtCommand& c, std::uint8_t& node) noexcept {
  if (!plain_11bit(f) || f.id != kNmtId || f.len != 2 || f.data[1] > kMaxNode) return false;
  switch (f.data[0]) {
    case 0x01: case 0x02: case 0x80: case 0x81: case 0x82: break;
    default: return false;
  }
  c = static_cast<NmtCommand>(f.data[0]);
  node = f.data[1];
  return true;
}

Frame sync_frame(std::uint8_t counter) noexcept {
  Frame f;
  f.id = kSyncId;
  if (counter != 0) {
    f.len = 1;
    f.data[0] = counter;
  }
  return f;
}

bool is_sync(const Frame& f) noexcept { return plain_11bit(f) && f.id == kSyncId && f.len <= 1; }

const char* to_string(NmtState s) noexcept {
  switch (s) {
    case NmtState::kBootUp: return "boot-up";
    case NmtState::kStopped: return "stopped";
    case NmtState::kOperational: return "operational";
    case NmtState::kPreOperational: return "pre-operational";
  }
  return "unknown";
}

Frame heartbeat(std::uint8_t node, NmtState s) noexcept { return Frame::make(heartbeat_id(node), {static_cast<std::uint8_t>(s)}); }

Frame guard_request(std::uint8_t node) noexcept {
  Frame f;
  f.id = 0x700u + node;
  f.len = 1;
  f.flags = Frame::kRtr;
  return f;
}

Frame guard_reply(std::uint8_t node, NmtState s, bool toggle) noexcept {
  Frame f = heartbeat(node, s);
  if (toggle) f.data[0] = static_cast<std::uint8_t>(f.data[0] | 0x80);
  return f;
}

bool is_guard_request(const Frame& f, std::uint8_t node) noexcept {
  return (f.flags & Frame::kRtr) != 0 && (f.flags & (Frame::kExtended | Frame::kError)) == 0 && f.id == 0x700u + node;
}

bool decode_heartbeat(const Frame& f, std::uint8_t& node, NmtState& s) noexcept {
  if (!plain_11bit(f) || f.len != 1) return false;
  const CobInfo c = classify(f.id);
  if (c.kind != CobKind::kHeartbeat) return false;
  // Bit 7 is the (obsolete) node-guarding toggle: not part of the state.
  switch (f.data[0] & 0x7F) {
    case 0x00: case 0x04: case 0x05: case 0x7F: break;
    default: return false;
  }
  node = c.node;
  s = static_cast<NmtState>(f.data[0] & 0x7F);
  return true;
}

Frame emcy(std::uint8_t node, const Emcy& e) noexcept {
  Frame f;
  f.id = emcy_id(node);
  f.len = 8;
  put_le(&f.data[0], e.code, 2);
  f.data[2] = e.error_register;
  for (int i = 0; i < 5; ++i) f.data[static_cast<std::size_t>(3 + i)] = e.vendor[static_cast<std::size_t>(i)];
  return f;
}

bool decode_emcy(const Frame& f, std::uint8_t& node, Emcy& e) noexcept {
  if (!plain_11bit(f) || f.len != 8) return false;
  const CobInfo c = classify(f.id);
  if (c.kind != CobKind::kEmcy) return false;
  node = c.node;
  e.code = static_cast<std::uint16_t>(get_le(&f.data[0], 2));
  e.error_register = f.data[2];
  for (int i = 0; i < 5; ++i) e.vendor[static_cast<std::size_t>(i)] = f.data[static_cast<std::size_t>(3 + i)];
  return true;
}

const char* emcy_text(std::uint16_t code) noexcept {
  switch (code) {
    case 0x0000: return "error reset / no error";
    case 0x8110: return "communication: CAN overrun";
    case 0x8120: return "communication: CAN error passive";
    case 0x8130: return "communication: heartbeat / life guard error";
    case 0x8140: return "communication: recovered from bus-off";
    case 0x8250: return "communication: RPDO timeout";
    case 0x8611: return "control: following error";
    default: break;
  }
  switch (code >> 12) {
    case 0x1: return "generic error";
    case 0x2: return "current";
    case 0x3: return "voltage";
    case 0x4: return "temperature";
    case 0x5: return "device hardware";
    case 0x6: return "device software";
    case 0x7: return "additional modules (sensor / hardware)";
    case 0x8: return "monitoring / communication";
    case 0x9: return "external error";
    case 0xF: return "additional functions";
    case 0xFF: return "device specific";
    default: break;
  }
  return "unknown error class";
}

const char* to_string(SdoKind k) noexcept {
  switch (k) {
    case SdoKind::kDownloadRequest: return "download request";
    case SdoKind::kDownloadReply: return "download reply";
    case SdoKind::kUploadRequest: return "upload request";
    case SdoKind::kUploadReply: return "upload reply";
    case SdoKind::kAbort: return "abort";
    case SdoKind::kDownloadRequestSegmented: return "segmented download request";
    case SdoKind::kUploadReplySegmented: return "segmented upload reply";
    case SdoKind::kDownloadSegment: return "download segment";
    case SdoKind::kDownloadSegmentReply: return "download segment reply";
    case SdoKind::kUploadSegmentRequest: return "upload segment request";
    case SdoKind::kUploadSegment: return "upload segment";
    case SdoKind::kUnsupported: return "unsupported (block transfer)";
    case SdoKind::kMalformed: break;
  }
  return "malformed";
}

namespace {
Frame sdo_frame(std::uint32_t id, std::uint8_t cmd, std::uint16_t index, std::uint8_t sub, std::uint32_t data) noexcept {
  Frame f;
  f.id = id;
  f.len = 8;
  f.data[0] = cmd;
  put_le(&f.data[1], index, 2);
  f.data[3] = sub;
  put_le(&f.data[4], data, 4);
  return f;
}
std::uint8_t clamp_size(std::uint8_t size) noexcept { return size < 1 ? 1 : (size > 4 ? 4 : size); }
std::uint32_t mask_bytes(std::uint32_t v, std::uint8_t size) noexcept { return size >= 4 ? v : (v & ((1u << (8 * size)) - 1u)); }
}  // namespace

Frame sdo_download(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) noexcept {
  size = clamp_size(size);
  // ccs = 1, expedited, size indicated, n = 4 - size unused bytes.
  const auto cmd = static_cast<std::uint8_t>(0x23 | ((4 - size) << 2));
  return sdo_frame(sdo_request_id(node), cmd, index, sub, mask_bytes(value, size));
}

Frame sdo_upload(std::uint8_t node, std::uint16_t index, std::uint8_t sub) noexcept {
  return sdo_frame(sdo_request_id(node), 0x40, index, sub, 0);
}

Frame sdo_download_reply(std::uint8_t node, std::uint16_t index, std::uint8_t sub) noexcept {
  return sdo_frame(sdo_response_id(node), 0x60, index, sub, 0);
}

Frame sdo_upload_reply(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) noexcept {
  size = clamp_size(size);
  const auto cmd = static_cast<std::uint8_t>(0x43 | ((4 - size) << 2));
  return sdo_frame(sdo_response_id(node), cmd, index, sub, mask_bytes(value, size));
}

namespace {
// A segment: byte 0 = (cs << 5) | (toggle << 4) | (n << 1) | last, n = the
// bytes of 1..7 that carry no data; the data in bytes 1..7.
Frame segment_frame(std::uint32_t id, std::uint8_t cs, bool toggle, std::span<const std::uint8_t> data, bool last) noexcept {
  Frame f;
  f.id = id;
  f.len = 8;
  const std::size_t n = data.size() > 7 ? 7 : data.size();
  f.data[0] = static_cast<std::uint8_t>((cs << 5) | (toggle ? 0x10 : 0) | ((7 - n) << 1) | (last ? 1 : 0));
  for (std::size_t i = 0; i < n; ++i) f.data[1 + i] = data[i];
  return f;
}
}  // namespace

Frame sdo_download_segmented(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t length) noexcept {
  return sdo_frame(sdo_request_id(node), 0x21, index, sub, length);  // ccs 1, e = 0, s = 1
}

Frame sdo_download_segment(std::uint8_t node, bool toggle, std::span<const std::uint8_t> data, bool last) noexcept {
  return segment_frame(sdo_request_id(node), 0, toggle, data, last);
}

namespace {
// An SDO frame that is its command byte alone (the toggle in bit 4), the rest zero.
Frame command_only(std::uint32_t id, std::uint8_t command, bool toggle) noexcept {
  Frame f;
  f.id = id;
  f.len = 8;
  f.data[0] = static_cast<std::uint8_t>(command | (toggle ? 0x10 : 0));
  return f;
}
}  // namespace

Frame sdo_upload_segment_request(std::uint8_t node, bool toggle) noexcept {
  return command_only(sdo_request_id(node), 0x60, toggle);  // ccs 3
}

Frame sdo_upload_reply_segmented(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t length) noexcept {
  return sdo_frame(sdo_response_id(node), 0x41, index, sub, length);  // scs 2, e = 0, s = 1
}

Frame sdo_upload_segment(std::uint8_t node, bool toggle, std::span<const std::uint8_t> data, bool last) noexcept {
  return segment_frame(sdo_response_id(node), 0, toggle, data, last);
}

Frame sdo_download_segment_reply(std::uint8_t node, bool toggle) noexcept {
  return command_only(sdo_response_id(node), 0x20, toggle);  // scs 1
}

Frame sdo_abort(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t code, bool from_server) noexcept {
  return sdo_frame(from_server ? sdo_response_id(node) : sdo_request_id(node), 0x80, index, sub, code);
}

Sdo decode_sdo(const Frame& f, bool from_server) noexcept {
  Sdo s;
  if (!plain_11bit(f) || f.len != 8) return s;
  const std::uint8_t cmd = f.data[0];
  s.index = static_cast<std::uint16_t>(get_le(&f.data[1], 2));
  s.sub = f.data[3];
  const std::uint32_t data = get_le(&f.data[4], 4);
  const int cs = cmd >> 5;  // command specifier
  if (cs == 4) {            // abort, either direction
    if ((cmd & 0x1F) != 0) return s;
    s.kind = SdoKind::kAbort;
    s.abort_code = data;
    return s;
  }
  const bool expedited = (cmd & 0x02) != 0;
  const bool size_indicated = (cmd & 0x01) != 0;
  const auto unused = static_cast<std::uint8_t>((cmd >> 2) & 0x03);
  // A segment: no index; toggle, the count of unused bytes, the last flag.
  auto segment = [&](SdoKind kind) {
    s.index = 0;
    s.sub = 0;
    s.kind = kind;
    s.toggle = (cmd & 0x10) != 0;
    s.last = (cmd & 0x01) != 0;
    s.segment_len = static_cast<std::uint8_t>(7 - ((cmd >> 1) & 0x07));
    for (std::size_t i = 0; i < s.segment_len; ++i) s.segment[i] = f.data[1 + i];
    return s;
  };
  // A toggle-only frame (a segment request or reply): the other bits are 0.
  auto toggle_only = [&](SdoKind kind) {
    if ((cmd & 0x0F) != 0) return s;
    s.index = 0;
    s.sub = 0;
    s.kind = kind;
    s.toggle = (cmd & 0x10) != 0;
    return s;
  };
  if (!from_server) {
    if (cs == 0) return segment(SdoKind::kDownloadSegment);
    if (cs == 3) return toggle_only(SdoKind::kUploadSegmentRequest);
    if (cs == 1) {  // initiate download
      if ((cmd & 0x10) != 0) return s;
      if (!expedited) {
        if ((cmd & 0x0C) != 0) return s;  // n is only meaningful when expedited
        s.kind = SdoKind::kDownloadRequestSegmented;
        s.size_known = size_indicated;
        s.value = size_indicated ? data : 0;
        return s;
      }
      s.kind = SdoKind::kDownloadRequest;
      s.size = size_indicated ? static_cast<std::uint8_t>(4 - unused) : 0;
      s.value = size_indicated ? mask_bytes(data, s.size) : data;
      return s;
    }
    if (cs == 2) {  // initiate upload
      if ((cmd & 0x1F) != 0) return s;
      s.kind = SdoKind::kUploadRequest;
      return s;
    }
    if (cs == 5 || cs == 6) s.kind = SdoKind::kUnsupported;  // block
    return s;
  }
  if (cs == 0) return segment(SdoKind::kUploadSegment);
  if (cs == 1) return toggle_only(SdoKind::kDownloadSegmentReply);
  if (cs == 3) {  // initiate download response
    if ((cmd & 0x1F) != 0) return s;
    s.kind = SdoKind::kDownloadReply;
    return s;
  }
  if (cs == 2) {  // initiate upload response
    if ((cmd & 0x10) != 0) return s;
    if (!expedited) {
      if ((cmd & 0x0C) != 0) return s;
      s.kind = SdoKind::kUploadReplySegmented;
      s.size_known = size_indicated;
      s.value = size_indicated ? data : 0;
      return s;
    }
    s.kind = SdoKind::kUploadReply;
    s.size = size_indicated ? static_cast<std::uint8_t>(4 - unused) : 0;
    s.value = size_indicated ? mask_bytes(data, s.size) : data;
    return s;
  }
  if (cs == 5 || cs == 6) s.kind = SdoKind::kUnsupported;
  return s;
}

const char* sdo_abort_text(std::uint32_t code) noexcept {
  switch (code) {
    case abort::kToggle: return "toggle bit not alternated";
    case abort::kTimeout: return "SDO protocol timed out";
    case abort::kBadCommand: return "client/server command specifier not valid or unknown";
    case abort::kUnsupportedAccess: return "unsupported access to an object";
    case abort::kWriteOnly: return "attempt to read a write only object";
    case abort::kReadOnly: return "attempt to write a read only object";
    case abort::kNoObject: return "object does not exist in the object dictionary";
    case abort::kCannotMap: return "object cannot be mapped to the PDO";
    case abort::kPdoTooLong: return "the number and length of the objects to be mapped would exceed PDO length";
    case abort::kParameterIncompatible: return "general parameter incompatibility";
    case abort::kHardware: return "access failed due to a hardware error";
    case abort::kLengthMismatch: return "data type does not match, length of service parameter does not match";
    case abort::kLengthTooHigh: return "data type does not match, length of service parameter too high";
    case abort::kLengthTooLow: return "data type does not match, length of service parameter too low";
    case abort::kNoSubindex: return "sub-index does not exist";
    case abort::kValueRange: return "value range of parameter exceeded";
    case abort::kValueTooHigh: return "value of parameter written too high";
    case abort::kValueTooLow: return "value of parameter written too low";
    case abort::kGeneral: return "general error";
    case abort::kCannotStore: return "data cannot be transferred or stored to the application";
    case abort::kLocalControl: return "data cannot be transferred or stored because of local control";
    case abort::kDeviceState: return "data cannot be transferred or stored because of the present device state";
    default: break;
  }
  return "unknown abort code";
}

PdoEntry decode_mapping(std::uint32_t mapping) noexcept {
  PdoEntry e;
  e.index = static_cast<std::uint16_t>(mapping >> 16);
  e.sub = static_cast<std::uint8_t>(mapping >> 8);
  e.bits = static_cast<std::uint8_t>(mapping);
  return e;
}

int PdoMap::bytes() const noexcept {
  int bits = 0;
  for (int i = 0; i < count && i < kMaxEntries; ++i) bits += entry[static_cast<std::size_t>(i)].bits;
  return bits / 8;
}

bool PdoMap::valid() const noexcept {
  if (count > kMaxEntries) return false;
  int bits = 0;
  for (int i = 0; i < count; ++i) {
    const int b = entry[static_cast<std::size_t>(i)].bits;
    if (b == 0 || b % 8 != 0 || b > 32) return false;
    bits += b;
  }
  return bits <= 64;
}

bool pdo_pack(const PdoMap& map, std::span<const std::int64_t> values, Frame& f) noexcept {
  if (!map.valid() || values.size() < map.count) return false;
  int at = 0;
  for (int i = 0; i < map.count; ++i) {
    const int n = map.entry[static_cast<std::size_t>(i)].bits / 8;
    put_le(&f.data[static_cast<std::size_t>(at)], static_cast<std::uint32_t>(values[static_cast<std::size_t>(i)]), n);
    at += n;
  }
  f.len = static_cast<std::uint8_t>(at);
  f.flags = 0;
  return true;
}

bool pdo_unpack(const PdoMap& map, const Frame& f, std::span<std::int64_t> values) noexcept {
  if (!map.valid() || values.size() < map.count || f.len < map.bytes() || f.len > 8 || f.is_error() || f.is_rtr()) return false;
  int at = 0;
  for (int i = 0; i < map.count; ++i) {
    const PdoEntry& e = map.entry[static_cast<std::size_t>(i)];
    const int n = e.bits / 8;
    const std::uint32_t raw = get_le(&f.data[static_cast<std::size_t>(at)], n);
    std::int64_t v = raw;
    if (e.is_signed && n < 8) {
      const std::uint64_t sign = std::uint64_t{1} << (8 * n - 1);
      v = static_cast<std::int64_t>((static_cast<std::uint64_t>(raw) ^ sign)) - static_cast<std::int64_t>(sign);
    }
    values[static_cast<std::size_t>(i)] = v;
    at += n;
  }
  return true;
}

int frame_bits(int data_bytes) noexcept { return 47 + 8 * data_bytes; }
int frame_bits_worst(int data_bytes) noexcept { return 47 + 8 * data_bytes + (34 + 8 * data_bytes - 1) / 4; }

}  // namespace stewart::canopen

// libFuzzer target: the CANopen (CiA 301) frame decoders of drivers/canopen,
// fed whatever a bus could deliver: classify, NMT, SYNC, heartbeat, EMCY,
// expedited SDO in both directions, and PDO unpacking with a mapping taken
// from the input. Beyond "no crash, no sanitizer report", every frame a
// decoder accepts must survive a round trip through the matching encoder.
//
// Input format (all little-endian; a short tail is ignored):
//   byte 0        PDO map entry count (taken modulo 10, so 9 = an invalid map)
//   byte 1        bit i set: entry i is signed
//   4 x count     the mapping words, (index << 16) | (sub << 8) | bits, as in 0x1600..
//   then frames, 14 bytes each:
//     4  identifier (masked to 29 bits)
//     1  length (modulo 9: the decoders' contract is 0..8)
//     1  flags (low three bits: RTR, extended, error)
//     8  data bytes (all eight, whatever the length)
// The seeds (tests/fuzz/corpus/canopen/) are an empty map plus valid frames
// of each kind, and the motion base's TPDO/RPDO maps with a matching PDO.
#include <array>
#include <span>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "stewart/canopen/canopen.hpp"

using namespace stewart::canopen;

namespace {

void require(bool ok) {
  if (!ok) std::abort();  // a broken round trip: libFuzzer saves the input
}

std::uint32_t le32(const std::uint8_t* p) { return get_le(p, 4); }

void check_frame(const PdoMap& map, const Frame& f) {
  const CobInfo info = classify(f.id);
  require(to_string(info.kind) != nullptr);
  if (info.kind != CobKind::kOther && info.kind != CobKind::kNmt && info.kind != CobKind::kSync) require(valid_node(info.node));
  if (info.kind == CobKind::kTpdo || info.kind == CobKind::kRpdo) require(info.pdo >= 1 && info.pdo <= 4);
  require(frame_bits(f.len) <= frame_bits_worst(f.len));

  NmtCommand cmd{};
  std::uint8_t node = 0;
  if (decode_nmt(f, cmd, node)) {
    require(to_string(cmd) != nullptr);
    require(nmt(cmd, node) == f);
  }
  (void)is_sync(f);

  NmtState st{};
  if (decode_heartbeat(f, node, st)) {
    require(valid_node(node) && to_string(st) != nullptr);
    Frame without_toggle = f;  // bit 7 is the node-guarding toggle, not part of the state
    without_toggle.data[0] &= 0x7F;
    require(heartbeat(node, st) == without_toggle);
  }

  Emcy e;
  if (decode_emcy(f, node, e)) {
    require(valid_node(node) && emcy_text(e.code) != nullptr);
    require(emcy(node, e) == f);
  }

  for (const bool from_server : {false, true}) {
    const Sdo s = decode_sdo(f, from_server);
    require(to_string(s.kind) != nullptr);
    Frame again;
    bool reencoded = true;
    switch (s.kind) {
      case SdoKind::kDownloadRequest:
        reencoded = s.size >= 1 && s.size <= 4;
        if (reencoded) again = sdo_download(1, s.index, s.sub, s.value, s.size);
        break;
      case SdoKind::kUploadReply:
        reencoded = s.size >= 1 && s.size <= 4;
        if (reencoded) again = sdo_upload_reply(1, s.index, s.sub, s.value, s.size);
        break;
      case SdoKind::kUploadRequest: again = sdo_upload(1, s.index, s.sub); break;
      case SdoKind::kDownloadReply: again = sdo_download_reply(1, s.index, s.sub); break;
      case SdoKind::kAbort:
        require(sdo_abort_text(s.abort_code) != nullptr);
        again = sdo_abort(1, s.index, s.sub, s.abort_code, from_server);
        break;
      case SdoKind::kDownloadRequestSegmented:
        reencoded = s.size_known;  // without the length indicated there is no encoder
        if (reencoded) again = sdo_download_segmented(1, s.index, s.sub, s.value);
        break;
      case SdoKind::kUploadReplySegmented:
        reencoded = s.size_known;
        if (reencoded) again = sdo_upload_reply_segmented(1, s.index, s.sub, s.value);
        break;
      case SdoKind::kDownloadSegment:
      case SdoKind::kUploadSegment: {
        require(s.segment_len <= 7);
        for (std::size_t i = s.segment_len; i < s.segment.size(); ++i) require(s.segment[i] == 0);
        const std::span<const std::uint8_t> data(s.segment.data(), s.segment_len);
        again = s.kind == SdoKind::kDownloadSegment ? sdo_download_segment(1, s.toggle, data, s.last)
                                                    : sdo_upload_segment(1, s.toggle, data, s.last);
        break;
      }
      case SdoKind::kDownloadSegmentReply: again = sdo_download_segment_reply(1, s.toggle); break;
      case SdoKind::kUploadSegmentRequest: again = sdo_upload_segment_request(1, s.toggle); break;
      case SdoKind::kUnsupported:
      case SdoKind::kMalformed: reencoded = false; break;
    }
    if (reencoded) {
      const Sdo t = decode_sdo(again, from_server);
      require(t.kind == s.kind && t.index == s.index && t.sub == s.sub && t.value == s.value && t.size == s.size &&
              t.abort_code == s.abort_code && t.size_known == s.size_known && t.toggle == s.toggle && t.last == s.last &&
              t.segment_len == s.segment_len && t.segment == s.segment);
    }
  }

  std::array<std::int64_t, PdoMap::kMaxEntries> values{};
  if (pdo_unpack(map, f, values)) {
    require(map.valid() && map.bytes() <= f.len);
    Frame packed;
    require(pdo_pack(map, values, packed));
    require(packed.len == map.bytes());
    require(std::memcmp(packed.data.data(), f.data.data(), packed.len) == 0);
    std::array<std::int64_t, PdoMap::kMaxEntries> back{};
    packed.id = f.id;
    require(pdo_unpack(map, packed, back) && back == values);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  PdoMap map;
  const int count = data[0] % 10;
  const std::uint8_t signed_bits = data[1];
  std::size_t at = 2;
  if (size < at + 4u * static_cast<std::size_t>(count)) return 0;
  map.count = static_cast<std::uint8_t>(count);
  for (int i = 0; i < count; ++i, at += 4) {
    PdoEntry entry = decode_mapping(le32(data + at));
    require(entry.mapping() == le32(data + at));
    if (i < PdoMap::kMaxEntries) {
      entry.is_signed = ((signed_bits >> i) & 1) != 0;
      map.entry[static_cast<std::size_t>(i)] = entry;
    }
  }
  (void)map.bytes();
  (void)map.valid();
  constexpr std::size_t kFrameBytes = 14;
  for (; at + kFrameBytes <= size; at += kFrameBytes) {
    Frame f;
    f.id = le32(data + at) & 0x1FFFFFFFu;
    f.len = static_cast<std::uint8_t>(data[at + 4] % 9);
    f.flags = static_cast<std::uint8_t>(data[at + 5] & 0x7);
    std::memcpy(f.data.data(), data + at + 6, 8);
    check_frame(map, f);
  }
  return 0;
}

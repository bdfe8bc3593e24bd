// A blocking SDO client for the boot sequence: expedited and segmented
// upload/download (CiA 301), one request outstanding, a timeout per frame
// exchanged on CLOCK_MONOTONIC, and errors that say what was asked and why
// it failed (the CiA 301 abort text). A transfer the client gives up (no
// answer in time, an answer that does not fit it: the wrong kind, a toggle
// bit repeated, lengths that disagree) it aborts on the bus first, so the
// drive is not left in the middle of it, and then tries again, up to
// `retries` times more, as it does when the drive aborts with an SDO
// protocol code (0x0503xxxx, 0x0504xxxx: it saw the exchange go wrong too).
// Any other abort is the drive's answer about the object and is final.
// Never used on the cyclic path. Frames that arrive meanwhile and are not
// the answer go to `other` (boot-up messages, heartbeats, EMCYs).
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "stewart/can/transport.hpp"
#include "stewart/canopen/canopen.hpp"

namespace stewart::drives {

struct SdoResult {
  bool ok = false;
  std::uint32_t value = 0;       // upload: the data, zero-extended (the first 4 bytes of a longer one)
  std::vector<std::uint8_t> data;  // upload by read_bytes(): every byte
  std::uint32_t abort_code = 0;  // when the server aborted
  bool timed_out = false;
  // The exchange went wrong (see above): another try may succeed.
  bool protocol_error = false;
  std::uint32_t master_abort = 0;  // the abort the client sent to end the failed transfer (0: none)
  int attempts = 0;                // transfers tried (1 + the retries used)
  std::string error;             // "SDO read 0x6502 sub 0: aborted by the drive, 0x06020000 (object does not exist ...)"
};

// CLOCK_MONOTONIC [ns].
std::int64_t wall_ns() noexcept;

class SdoClient {
 public:
  // The longest upload read_bytes() takes (a device name, a version string).
  static constexpr std::size_t kMaxUpload = 4096;

  SdoClient(can::Transport& bus, std::uint8_t node, std::int64_t timeout_ns,
            std::function<void(const can::Frame&)> other = {}, int retries = 0)
      : bus_(bus), node_(node), timeout_ns_(timeout_ns), retries_(retries), other_(std::move(other)) {}

  // Expedited reads and writes of up to 4 bytes (a drive may answer a read
  // segmented: taken too).
  SdoResult read(std::uint16_t index, std::uint8_t sub);
  SdoResult write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size);
  // Any length: the answer's bytes in `data` (expedited or segmented).
  SdoResult read_bytes(std::uint16_t index, std::uint8_t sub);
  // Expedited up to 4 bytes, segmented beyond.
  SdoResult write_bytes(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data);

  // Transfers tried again so far, and why the latest was ("" before any).
  int retried() const noexcept { return retried_; }
  const std::string& last_retry() const noexcept { return last_retry_; }

 private:
  // One transfer once; read_bytes()/write_bytes() retry it (retry()).
  SdoResult upload_once(std::uint16_t index, std::uint8_t sub, const std::string& what);
  SdoResult download_once(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data, const std::string& what);
  template <class Once>
  SdoResult with_retries(std::uint16_t index, std::uint8_t sub, Once once);
  // Ends the transfer on the drive's side: r.master_abort = code.
  void abort_transfer(std::uint16_t index, std::uint8_t sub, std::uint32_t code, SdoResult& r);
  // Takes the frames waiting now: an answer of the failed attempt is no
  // answer to the next (the rest go to `other`).
  void discard_waiting();
  bool initiate(const can::Frame& request, std::uint16_t index, std::uint8_t sub, canopen::Sdo& s, SdoResult& r,
                const std::string& what);
  // Sends f (a full queue: again until the deadline); false with r.error set.
  bool send(const can::Frame& f, std::int64_t deadline, SdoResult& r, const std::string& what);
  // The next SDO answer from the node, or false with r.error set (timeout).
  bool answer(canopen::Sdo& out, std::int64_t deadline, SdoResult& r, const std::string& what);

  can::Transport& bus_;
  std::uint8_t node_;
  std::int64_t timeout_ns_;
  int retries_;
  std::function<void(const can::Frame&)> other_;
  int retried_ = 0;
  std::string last_retry_;
};

// "0x6502 sub 0"
std::string object_name(std::uint16_t index, std::uint8_t sub);

}  // namespace stewart::drives

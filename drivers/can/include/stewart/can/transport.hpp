// One CAN interface as the protocol code sees it: send a frame, receive the
// next one, both non-blocking; wait for traffic off the cyclic path. Two
// implementations with this one interface:
//   socketcan:IFNAME   a raw SocketCAN socket (can0, vcan0, ...)
//   udp:PATH           the user-space bus: every process that opens the same
//                      PATH (a directory) sees every frame the others send,
//                      like nodes on one wire; for kernels without CAN.
// send()/receive()/counters() are the cyclic path: no allocation, no lock, no
// blocking, no logging. Opening may allocate and fails with a message.
// One transport is used by one thread at a time (no internal locking).
// drivers/can/README.md describes both transports and the stewart-can tool.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "stewart/can/frame.hpp"

namespace stewart::can {

// Receive filter, SocketCAN semantics: a frame passes when
// (frame.id & mask) == (id & mask). No filters = receive everything.
struct Filter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
};

enum class SendStatus : std::uint8_t {
  kSent,    // handed to the interface (not proof that anyone received it)
  // ENOBUFS/EAGAIN: the transmit queue is full; not now, counted. Nothing of
  // the frame went out, so sending it again is a retry, never a repeat. Only
  // SocketCAN says it: the user-space bus takes every frame (a peer with a
  // full queue gets it later from the sender's backlog).
  kBusy,
  kFailed,  // the interface is down or gone (errno in counters().last_errno)
};

struct TransportCounters {
  std::uint64_t sent = 0;
  std::uint64_t received = 0;      // data frames delivered by receive()
  std::uint64_t busy = 0;          // sends refused with ENOBUFS/EAGAIN
  std::uint64_t send_failed = 0;   // other send errors
  std::uint64_t error_frames = 0;  // error frames delivered by receive()
  std::uint64_t filtered = 0;      // frames dropped by the receive filters (user-space bus)
  std::uint64_t malformed = 0;     // datagrams that were not a frame (user-space bus)
  int last_errno = 0;
  // User-space bus only (0 on SocketCAN):
  std::uint32_t peers = 0;          // other transports on the same PATH known now
  std::uint64_t peer_overflow = 0;  // peers not added: the fixed peer table was full
  std::uint64_t peer_waited = 0;    // frame copies a peer's full queue refused at first (sent later, from the backlog)
  std::uint64_t peer_lost = 0;      // frame copies a peer never got: it fell more than the backlog behind
};

class Transport {
 public:
  virtual ~Transport() = default;
  // "socketcan:vcan0", "udp:/run/stewart/bus0": what open_transport() was given.
  virtual const std::string& name() const noexcept = 0;
  virtual SendStatus send(const Frame& f) noexcept = 0;
  // The next received frame (data or error frame); false when none is waiting.
  virtual bool receive(Frame& out) noexcept = 0;
  // Block until a frame can be received or timeout_ns passes (< 0: no
  // limit); true when the socket is readable. On the user-space bus that may
  // be a datagram receive() then drops (a hello, a filtered frame), so loop.
  virtual bool wait(std::int64_t timeout_ns) noexcept = 0;
  // The file descriptor to poll for readability.
  virtual int fd() const noexcept = 0;
  virtual const TransportCounters& counters() const noexcept = 0;
};

struct OpenResult {
  std::unique_ptr<Transport> transport;
  std::string error;  // why it could not be opened (names the interface)
  bool ok() const noexcept { return transport != nullptr; }
};

// spec: "socketcan:IFNAME", "udp:PATH", or a bare IFNAME (= socketcan).
// error_frames: also deliver error frames (bus-off, error passive, controller
// problems). Filters apply to data frames.
OpenResult open_transport(const std::string& spec, std::span<const Filter> filters = {}, bool error_frames = true);

}  // namespace stewart::can

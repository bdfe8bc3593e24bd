// What every simulated CANopen (CiA 301) node of the drive simulator has,
// whatever its device profile: the NMT slave with its boot-up message, the
// SDO server (expedited transfers, segmented uploads of the visible strings,
// the CiA 301 re-mapping rules and their aborts), the heartbeat producer
// (0x1017) and consumer (0x1016), node and life guarding (0x100C / 0x100D),
// the EMCY producer, and four RPDOs and four TPDOs: synchronous ones
// (transmission types 0..240) and event-driven ones (254 / 255: sent when
// their data changed, no sooner than the inhibit time 0x18xx sub 3 after the
// last one, and repeated at the event timer 0x18xx sub 5 while unchanged).
//
// A device profile builds on it (SimulatedDrive: CiA 402; SimulatedIoModule:
// CiA 401): it supplies its application objects (app_info / app_read /
// app_write), what its RPDOs do, its power-on PDO mapping and its reaction to
// a master whose heartbeat stopped. Pure protocol: frames go out through a
// FrameSink, time comes in as `now` [s] on the clock the owner keeps.
// Everything after construction is allocation-free.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "stewart/can/frame.hpp"
#include "stewart/canopen/canopen.hpp"

namespace stewart::drive_sim {

// Where a node's frames go (the bus it is on). Must not block.
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void send(const can::Frame& f) noexcept = 0;
};

// The communication profile's identity of a node.
struct NodeSettings {
  std::uint8_t node = 1;
  std::uint16_t heartbeat_ms = 20;  // 0x1017 at power-on and after a reset
  std::uint32_t device_type = 0;    // 0x1000
  std::uint32_t vendor_id = 0x00535457;  // 0x1018 sub 1 ("STW")
  std::uint32_t product_code = 0;
  std::uint32_t revision = 0x00010000;
  // Visible strings 0x1008..0x100A (segmented upload when longer than 4 bytes).
  const char* device_name = "";
  const char* hardware_version = "simulated";
  const char* software_version = "0.1.0";
  // false: its boot-up message never reaches the master (sent before the
  // master listened, or lost): only an SDO probe of 0x1000 finds it.
  bool sends_boot_up = true;
};

struct NodeCounters {
  std::uint64_t received = 0;   // frames addressed to this node (NMT, SYNC, SDO, RPDO, heartbeats it consumes)
  std::uint64_t sent = 0;       // frames handed to the sink
  std::uint64_t suppressed = 0; // frames not sent because of a fault knob (silent, bus-off, heartbeat-stop, drop)
  std::uint64_t syncs = 0;
  std::uint64_t rpdos = 0;
  std::uint64_t sdo_requests = 0;
  std::uint64_t sdo_aborts = 0;
  std::uint64_t emcys = 0;
  std::uint64_t rpdo_length_errors = 0;
};

class SimulatedNode {
 public:
  static constexpr int kPdos = 4;
  static constexpr int kMaxRefusals = 8;
  static constexpr std::uint8_t kAnySub = 0xFF;  // refuse_object(): every sub-index

  SimulatedNode(const SimulatedNode&) = delete;
  SimulatedNode& operator=(const SimulatedNode&) = delete;

  // Any frame seen on the node's bus; the node takes what concerns it (NMT
  // to it or to all, its SDO requests and RPDOs, the heartbeat of the node
  // 0x1016 names, a guard request). SYNC is not taken here: the owner calls
  // the profile's on_sync() when the cycle runs.
  void on_frame(const can::Frame& f, double now) noexcept;

  // Object dictionary, as the SDO server sees it: 0 or an SDO abort code.
  std::uint32_t read_object(std::uint16_t index, std::uint8_t sub, std::uint32_t& value, std::uint8_t& size) const noexcept;
  std::uint32_t write_object(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size, double now) noexcept;

  // Fault knobs.
  void stop_heartbeat(bool on = true) noexcept { heartbeat_stopped_ = on; }
  // Sends nothing at all (not there, or unplugged) while `on`; still listens.
  void go_silent(bool on = true) noexcept { silent_ = on; }
  // SDO requests for this object are answered with this abort code (0: no
  // longer), as a node that lacks it or refuses its value does. At most
  // kMaxRefusals objects; further ones are ignored. (sub kAnySub: every sub-index.)
  void refuse_object(std::uint16_t index, std::uint8_t sub, std::uint32_t abort_code) noexcept;
  // No boot-up message from now on (a node the master must probe for).
  void suppress_boot_up(bool on = true) noexcept { boot_up_suppressed_ = on; }
  void set_bus_off(bool on) noexcept { bus_off_ = on; }

  std::uint8_t node() const noexcept { return node_.node; }
  canopen::NmtState nmt_state() const noexcept { return nmt_; }
  std::uint32_t sync_period_us() const noexcept { return sync_period_us_; }
  // The master's heartbeat (0x1016) came late and has not come back since.
  bool master_lost() const noexcept { return master_lost_; }
  const NodeCounters& counters() const noexcept { return counters_; }

 protected:
  struct ObjInfo {
    std::uint8_t size = 0;   // bytes
    bool writable = false;
    std::uint8_t map = 0;    // 0 not mappable, 1 RPDO, 2 TPDO
    bool is_signed = false;
  };
  struct Pdo {
    std::uint32_t cob_id = 0;
    std::uint8_t type = 1;
    std::uint16_t inhibit = 0;      // [100 us]
    std::uint16_t event_timer = 0;  // [ms]
    std::array<std::uint32_t, canopen::PdoMap::kMaxEntries> raw{};
    canopen::PdoMap map;
    std::uint32_t syncs = 0;  // SYNCs since the last transmission (TPDO type n)
    bool pending = false;     // RPDO: received, applied at the next SYNC
    can::Frame frame;         // RPDO: the received data; TPDO: the last sent
    bool sent = false;        // event-driven TPDO: sent since it became valid (or since NMT start)
    double sent_at = 0.0;     // ... when
    bool valid() const noexcept { return (cob_id & 0x80000000u) == 0; }
    bool event_driven() const noexcept { return type >= 254; }
  };

  SimulatedNode(const NodeSettings& settings, FrameSink& sink) noexcept;
  ~SimulatedNode() = default;

  // The profile's application objects (everything but the communication
  // profile's 0x1000..0x1FFF): info gives 0 or kNoObject / kNoSubindex;
  // read and write are called only for an object info accepted (write: a
  // writable one, the size checked, the value masked to it).
  virtual std::uint32_t app_info(std::uint16_t index, std::uint8_t sub, ObjInfo& out) const noexcept = 0;
  virtual std::uint32_t app_read(std::uint16_t index, std::uint8_t sub) const noexcept = 0;
  virtual std::uint32_t app_write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, double now) noexcept = 0;
  // An RPDO's values (entry i of its map), applied at a SYNC (types 0..240)
  // or on reception (254 / 255).
  virtual void apply_rpdo(const canopen::PdoMap& map, std::span<const std::int64_t> values) noexcept = 0;
  // The power-on mapping (reset_communication() left every PDO invalid with
  // its pre-defined COB-ID, no entries), and the profile's own
  // communication state back to its power-on value.
  virtual void communication_defaults() noexcept = 0;
  // NMT reset node: the application's objects to their power-on values.
  virtual void reset_application() noexcept = 0;
  virtual std::uint8_t error_register() const noexcept = 0;
  // The master's heartbeat (or its guard requests) stopped; and came back.
  virtual void on_master_lost(double now) noexcept = 0;
  virtual void on_master_back() noexcept {}
  // The NMT state changed (after the change; `before` the old one).
  virtual void on_nmt_change(canopen::NmtState before) noexcept { (void)before; }
  // A TPDO due (the drive's drop and delay knobs hold some back).
  virtual void send_tpdo(const can::Frame& f) noexcept { send(f); }

  // Communication objects to their power-on values, then the boot-up message.
  void reset_communication(double now) noexcept;
  // SYNC: counts it and applies the synchronous RPDOs received since the
  // last one (true if any was).
  bool sync_received(double now) noexcept;
  // Synchronous TPDOs due at a SYNC (at_sync) and the event-driven ones due
  // now (a change, the event timer); in operational only.
  void transmit_tpdos(double now, bool at_sync) noexcept;
  // Between SYNCs: heartbeat producer, master-heartbeat consumer, life
  // guarding, event-driven TPDOs.
  void tick_communication(double now) noexcept;
  void send(const can::Frame& f) noexcept;
  void send_emcy(std::uint16_t code) noexcept;
  const NodeSettings& node_settings() const noexcept { return node_; }

  double now_ = 0.0;
  double last_rpdo_ = 0.0;  // when the last RPDO came
  NodeCounters counters_;
  std::array<Pdo, kPdos> rpdo_{};
  std::array<Pdo, kPdos> tpdo_{};

 private:
  // A segmented upload in progress (one at a time, as CiA 301 has it).
  struct Upload {
    bool active = false;
    std::uint16_t index = 0;
    std::uint8_t sub = 0;
    const char* data = nullptr;
    std::size_t length = 0, offset = 0;
    bool toggle = false;
  };
  struct Refusal {
    std::uint32_t key = 0;  // index << 8 | sub
    std::uint32_t code = 0;
  };

  std::uint32_t info(std::uint16_t index, std::uint8_t sub, ObjInfo& out) const noexcept;
  std::uint32_t check_entry(std::uint32_t mapping, bool rpdo) const noexcept;
  std::uint32_t write_pdo(bool rpdo, int n, std::uint8_t sub, std::uint32_t value) noexcept;
  void boot(double now) noexcept;
  void on_nmt(canopen::NmtCommand c, double now) noexcept;
  void on_sdo(const can::Frame& f, double now) noexcept;
  void unpack_and_apply(Pdo& p) noexcept;
  bool tpdo_frame(const Pdo& p, can::Frame& f) const noexcept;
  const char* string_object(std::uint16_t index) const noexcept;

  NodeSettings node_;
  FrameSink& sink_;
  canopen::NmtState nmt_ = canopen::NmtState::kBootUp;

  std::uint32_t sync_cob_id_ = 0x80;
  std::uint32_t sync_period_us_ = 0;
  std::uint32_t consumer_ = 0;  // 0x1016 sub 1
  std::uint16_t heartbeat_ms_ = 0;
  // Node guarding (0x100C, 0x100D): answered while heartbeat_ms_ is 0; life
  // guarding armed by the first request, late after guard x factor.
  std::uint16_t guard_time_ms_ = 0;
  std::uint8_t life_time_factor_ = 0;
  bool guard_toggle_ = false;
  bool guard_armed_ = false;
  double guard_seen_ = 0.0;

  double next_heartbeat_ = 0.0;
  double master_seen_ = 0.0;
  bool master_armed_ = false;  // monitoring starts at the first heartbeat
  bool master_lost_ = false;

  bool silent_ = false;
  bool bus_off_ = false;
  bool heartbeat_stopped_ = false;
  bool boot_up_suppressed_ = false;
  std::array<Refusal, kMaxRefusals> refusals_{};
  Upload upload_;
};

}  // namespace stewart::drive_sim

#include "stewart/host/moog.hpp"

#include <bit>
#include <cmath>

namespace stewart::host::moog {

namespace {

std::uint32_t load_be(const std::uint8_t* p) noexcept {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}
void store_be(std::uint32_t v, std::uint8_t* p) noexcept {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}

}  // namespace

bool known(std::uint32_t mcw) noexcept {
  switch (static_cast<Mcw>(mcw)) {
    case Mcw::kDisable:
    case Mcw::kPark:
    case Mcw::kLowLimitEnable:
    case Mcw::kLowLimitDisable:
    case Mcw::kEngage:
    case Mcw::kStart:
    case Mcw::kLengthMode:
    case Mcw::kDofMode:
    case Mcw::kReset:
    case Mcw::kInhibit:
    case Mcw::kMdaMode:
    case Mcw::kNewPosition: return true;
  }
  return false;
}

const char* to_string(Mcw m) noexcept {
  switch (m) {
    case Mcw::kDisable: return "DISABLE";
    case Mcw::kPark: return "PARK";
    case Mcw::kLowLimitEnable: return "LOW_LIM_ENABLE";
    case Mcw::kLowLimitDisable: return "LOW_LIM_DISABLE";
    case Mcw::kEngage: return "ENGAGE";
    case Mcw::kStart: return "START";
    case Mcw::kLengthMode: return "LENGTH_MODE";
    case Mcw::kDofMode: return "DOF_MODE";
    case Mcw::kReset: return "RESET";
    case Mcw::kInhibit: return "INHIBIT";
    case Mcw::kMdaMode: return "MDA_MODE";
    case Mcw::kNewPosition: return "NEW_POSITION";
  }
  return "unknown";
}

const char* to_string(Reject r) noexcept {
  switch (r) {
    case Reject::kNone: return "none";
    case Reject::kLength: return "length";
    case Reject::kUnknownWord: return "unknown-command-word";
    case Reject::kNonFinite: return "non-finite";
    case Reject::kSpareNotZero: return "spare-not-zero";
    case Reject::kSourceNotAllowed: return "source-not-allowed";
    case Reject::kNoPose: return "no-pose";
  }
  return "unknown";
}

Reject decode_command(std::span<const std::uint8_t> bytes, CommandFrame& out) noexcept {
  if (bytes.size() != kCommandBytes) return Reject::kLength;
  const std::uint8_t* p = bytes.data();
  CommandFrame f;
  f.mcw = load_be(p);
  if (!known(f.mcw)) return Reject::kUnknownWord;
  for (std::size_t i = 0; i < 6; ++i) {
    f.word[i] = std::bit_cast<float>(load_be(p + 4 * (i + 1)));
    if (!std::isfinite(f.word[i])) return Reject::kNonFinite;
  }
  if (load_be(p + 28) != 0) return Reject::kSpareNotZero;
  out = f;
  return Reject::kNone;
}

void encode_command(const CommandFrame& in, std::array<std::uint8_t, kCommandBytes>& out) noexcept {
  store_be(in.mcw, out.data());
  for (std::size_t i = 0; i < 6; ++i) store_be(std::bit_cast<std::uint32_t>(in.word[i]), out.data() + 4 * (i + 1));
  store_be(0, out.data() + 28);
}

void encode_status(const StatusFrame& in, std::array<std::uint8_t, kStatusBytes>& out) noexcept {
  store_be(in.faults, out.data());
  store_be(in.io, out.data() + 4);
  store_be(in.machine_state, out.data() + 8);
  for (std::size_t i = 0; i < 6; ++i) store_be(std::bit_cast<std::uint32_t>(in.dof[i]), out.data() + 12 + 4 * i);
  store_be(0, out.data() + 36);
}

bool decode_status(std::span<const std::uint8_t> bytes, StatusFrame& out) noexcept {
  if (bytes.size() != kStatusBytes) return false;
  const std::uint8_t* p = bytes.data();
  out.faults = load_be(p);
  out.io = load_be(p + 4);
  out.machine_state = load_be(p + 8);
  for (std::size_t i = 0; i < 6; ++i) out.dof[i] = std::bit_cast<float>(load_be(p + 12 + 4 * i));
  return true;
}

MachineState machine_state(runtime::State s, runtime::Fault fault, bool inhibited) noexcept {
  using runtime::State;
  switch (s) {
    case State::kBoot: return MachineState::kPowerUp;
    case State::kParked: return fault == runtime::Fault::kNone ? MachineState::kIdle : MachineState::kFault1;
    case State::kEngaging: return MachineState::kStandby;
    case State::kEngaged: return inhibited ? MachineState::kInhibited : MachineState::kEngaged;
    case State::kParking: return MachineState::kParking;
    case State::kSafeStop: return MachineState::kFault2;
    case State::kFaultHold: return MachineState::kFault3;
    case State::kBrakeTest: return MachineState::kDisabled;  // parked, testing its brakes: not available
  }
  return MachineState::kPowerUp;
}

std::uint32_t fault_bits(runtime::Fault fault) noexcept {
  using runtime::Fault;
  switch (fault) {
    case Fault::kNone: return 0;
    case Fault::kDriveFault:
    case Fault::kDriveDisabled: return kFaultAmplifier;
    case Fault::kFeedbackStale:
    case Fault::kFeedbackNonFinite: return kFaultComms;
    case Fault::kFeedbackJump:
    case Fault::kFollowingError: return kFaultActuatorRunaway;
    case Fault::kLegOutOfRange: return kFaultLimitSwitch;
    case Fault::kLoopOverrun: return kFaultWatchdog;
    case Fault::kControllerFault:
    case Fault::kOscillation: return kFaultTorqueMonitor;
    case Fault::kForwardKinematics: return kFaultEnvelope;
    case Fault::kBusFault:
    case Fault::kHeartbeatLost: return kFaultDriveBus;
    case Fault::kReferenceTimeout: return kFaultComms;
    case Fault::kOperatorStop:
    case Fault::kEmergencyStop: return kFaultEstop;
    case Fault::kLimitSwitch: return kFaultLimitSwitch;
    case Fault::kPowerLost: return kFaultBattery;
    case Fault::kCount: break;
  }
  return 0;
}

Pose dof_to_pose(const std::array<float, 6>& dof, const Pose& neutral) noexcept {
  auto d = [&](std::size_t i) { return static_cast<double>(dof[i]); };
  Pose p = neutral;
  p.position += Vec3(d(3), d(5), d(2));  // surge, lateral, heave
  p.angles += Vec3(d(0), d(1), d(4));    // roll, pitch, yaw
  return p;
}

std::array<float, 6> pose_to_dof(const Pose& pose, const Pose& neutral) noexcept {
  const Vec3 d = pose.position - neutral.position, a = pose.angles - neutral.angles;
  return {static_cast<float>(a[0]), static_cast<float>(a[1]), static_cast<float>(d[2]),
          static_cast<float>(d[0]), static_cast<float>(a[2]), static_cast<float>(d[1])};
}

}  // namespace stewart::host::moog

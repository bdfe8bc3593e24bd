// What a servo drive does to its leg, the one model of it that both
// simulated drives use: the sim backend's (sim::SimActuators, six drives
// behind hal::Actuators) and the CAN ones (drive_sim::SimulatedDrive, a
// CiA 402 drive on a bus). A drive follows its force command while enabled,
// holds the position where a quick stop began (on top of the force it had
// then), and otherwise its spring-applied holding brake holds the leg where
// the brake engaged: a stiff spring-damper up to the brake's capacity.
// A seized leg (or a brake that did not release) is held by the brake
// whatever the drive does.
// The brake closes `brake_engage_delay` after the drive lets go of its leg.
// Meanwhile a drive that was disabled (kBrake: a controlword, its own quick
// stop ending) keeps its power stage on and holds the leg where the disable
// found it, as servo drives with a brake output do (their "brake engage
// delay"); a drive whose power stage went off at once (kOff: a fault
// reaction) leaves the leg free: no force at all until the brake holds.
// Pure and allocation-free; the positions where a hold or the brake began
// are taken at the first force() call in that mode (the brake's at the
// instant it closes; at the very first call the leg rests on its brake,
// which already carries the force the leg has then).
#pragma once

#include <algorithm>
#include <cstdint>

namespace stewart::sim {

// kBrake and kOff both end on the brake; they differ while it closes.
enum class Mechanics : std::uint8_t { kTorque, kHold, kBrake, kOff };

// The plant's truth for one leg at this instant.
struct LegSample {
  double position = 0.0;  // [m]
  double velocity = 0.0;  // [m/s]
  double force = 0.0;     // actuator force [N] (what the drive applies now)
};

class DriveMechanics {
 public:
  // Drive-side position hold (quick stop): the stiffness and damping of the
  // MATLAB demo's PID.
  static constexpr double kHoldStiffness = 2.0e6;  // [N/m]
  static constexpr double kHoldDamping = 4.5e4;    // [N s/m]
  static constexpr double kBrakeStiffness = 5.0e6;  // [N/m]
  static constexpr double kBrakeDamping = 1.0e5;    // [N s/m]

  DriveMechanics() noexcept = default;
  // brake_engage_delay [s] >= 0: from the drive letting go to the brake holding.
  explicit DriveMechanics(double brake_capacity, double brake_engage_delay = 0.0) noexcept
      : brake_capacity_(brake_capacity), brake_engage_delay_(brake_engage_delay) {}

  // The force on the leg from now (time `now` [s]) until the next call, in
  // mode `m` (`command`: the force the drive makes in kTorque, its torque
  // factor applied by the caller). A change of mode takes the hold or brake
  // position from `s`.
  double force(Mechanics m, double command, const LegSample& s, double now) noexcept {
    return force(m, command, s.position, s.velocity, s.force, now);
  }
  // The same, with the leg's state as values (the sim backend's loop).
  double force(Mechanics m, double command, double position, double velocity, double force_now, double now) noexcept {
    if (m != mode_) change_mode(m, position, velocity, force_now, now);
    if (closing_ && now >= brake_closes_at_ - 1e-12) {
      closing_ = false;
      brake_position_ = position;
      applied_ = Mechanics::kBrake;
    }
    if (brake_held_ && applied_ == Mechanics::kTorque) {
      // A brake test: the motor's torque against the closed brake, which
      // holds the leg where it closed up to its capacity, then slips.
      return command + std::clamp(kBrakeStiffness * (brake_position_ - position) - kBrakeDamping * velocity, -brake_capacity_,
                                  brake_capacity_);
    }
    switch (applied_) {
      case Mechanics::kTorque: return command;
      case Mechanics::kHold: {
        // The hold's target: where the stop began, moving on at the speed it
        // had and slowing at the quick-stop deceleration until at rest (0x6085;
        // none: it stops at once, as stiff as the hold).
        double x = hold_position_, v = 0.0;
        if (hold_speed_ != 0.0) {
          const double dir = hold_speed_ > 0.0 ? 1.0 : -1.0, a = quick_stop_deceleration_;
          const double t_stop = std::abs(hold_speed_) / a, t = std::min(now - hold_since_, t_stop);
          x += hold_speed_ * t - 0.5 * dir * a * t * t;
          v = now - hold_since_ < t_stop ? hold_speed_ - dir * a * t : 0.0;
        }
        return hold_force_ + kHoldStiffness * (x - position) - kHoldDamping * (velocity - v);
      }
      case Mechanics::kOff: return 0.0;
      case Mechanics::kBrake: break;
    }
    return std::clamp(kBrakeStiffness * (brake_position_ - position) - kBrakeDamping * velocity, -brake_capacity_,
                      brake_capacity_);
  }
  // The brake holds the leg at `position` (where it is now; where the brake
  // already holds it if it is on) from now on, whatever the mode.
  void seize(double position) noexcept;
  bool seized() const noexcept { return seized_; }
  // A holding-brake test (CiA 402 0x60FE "set brake"): while `on`, the brake
  // stays closed with the drive enabled, holding the leg where it is now (or
  // where it already holds it), and the drive's torque acts against it.
  void hold_brake(bool on, double position) noexcept {
    if (on && !brake_held_ && !(lets_go(mode()) && !closing_)) brake_position_ = position;
    brake_held_ = on;
  }
  bool brake_held() const noexcept { return brake_held_; }
  // [N] how much the brake holds before it slips (a worn brake: less).
  void set_brake_capacity(double f) noexcept { brake_capacity_ = f > 0.0 ? f : 0.0; }
  double brake_capacity() const noexcept { return brake_capacity_; }
  // The mode of the last force() call (kBrake before the first).
  Mechanics mode() const noexcept { return mode_ == kNone ? Mechanics::kBrake : mode_; }
  // [m/s^2] > 0: a quick stop (kHold) slows the leg at this rate from the
  // speed it had (the drive's quick stop deceleration, CiA 402 0x6085);
  // 0: it holds the position where it began at once.
  void set_quick_stop_deceleration(double a) noexcept { quick_stop_deceleration_ = a > 0.0 ? a : 0.0; }
  double quick_stop_deceleration() const noexcept { return quick_stop_deceleration_; }
  // The drive has let go and its brake is not holding yet.
  bool brake_closing() const noexcept { return closing_; }
  double brake_engage_delay() const noexcept { return brake_engage_delay_; }

 private:
  void change_mode(Mechanics m, double position, double velocity, double force_now, double now) noexcept;
  static bool lets_go(Mechanics m) noexcept { return m == Mechanics::kBrake || m == Mechanics::kOff; }

  // Before the first force(): no mode yet, the brake position is not known.
  static constexpr Mechanics kNone = static_cast<Mechanics>(0xFF);

  double brake_capacity_ = 0.0;  // [N]
  double brake_engage_delay_ = 0.0;  // [s]
  Mechanics mode_ = kNone;
  Mechanics applied_ = Mechanics::kBrake;  // what acts: the mode, or the brake of a seized leg
  bool seized_ = false;
  bool brake_held_ = false;
  double hold_position_ = 0.0;
  double hold_force_ = 0.0;
  double brake_position_ = 0.0;
  double quick_stop_deceleration_ = 0.0;  // [m/s^2]
  double hold_speed_ = 0.0;  // [m/s] the leg's speed when the hold began (0: hold where it began)
  double hold_since_ = 0.0;  // [s]
  bool closing_ = false;         // let go, the brake not holding yet
  double brake_closes_at_ = 0.0; // [s]
};

}  // namespace stewart::sim

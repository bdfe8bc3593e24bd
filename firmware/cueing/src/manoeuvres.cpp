#include "stewart/cueing/manoeuvres.hpp"

#include <cmath>
#include <numbers>

namespace stewart::cueing {

namespace {

constexpr double kG = 9.81;
constexpr double kPi = std::numbers::pi;

// 0 before t0, 1 after t1, a smooth (cosine) ramp between.
double ramp(double t, double t0, double t1) {
  if (t <= t0) return 0.0;
  if (t >= t1) return 1.0;
  return 0.5 - 0.5 * std::cos(kPi * (t - t0) / (t1 - t0));
}

CueInput braking(double t) {
  CueInput in{Vec3(0.0, 0.0, kG), Vec3::Zero()};
  in.specific_force[0] = -4.0 * (ramp(t, 1.0, 1.2) - ramp(t, 9.0, 9.2));
  return in;
}

CueInput turn(double t) {
  const double s = ramp(t, 2.0, 3.0) - ramp(t, 14.0, 15.0);
  return CueInput{Vec3(0.0, 15.0 * 0.2 * s, kG), Vec3(0.0, 0.0, 0.2 * s)};
}

CueInput runway(double t) {
  CueInput in{Vec3(2.5 * ramp(t, 1.0, 1.5), 0.0, kG), Vec3::Zero()};
  const double phase = std::fmod(t, 1.5);
  if (t > 2.0 && phase < 0.1) in.specific_force[2] += 3.0 * std::sin(kPi * phase / 0.1);
  return in;
}

constexpr Manoeuvre kAll[] = {
    {"braking", "braking step: -4 m/s^2 from 1 s to 9 s", 16.0, braking},
    {"turn", "coordinated turn at 15 m/s: yaw rate 0.2 rad/s, lateral 3 m/s^2, 2-14 s", 20.0, turn},
    {"runway", "runway roll: 2.5 m/s^2 forward from 1 s, a 3 m/s^2 bump every 1.5 s", 14.0, runway},
};

}  // namespace

std::span<const Manoeuvre> manoeuvres() noexcept { return kAll; }

const Manoeuvre* find_manoeuvre(std::string_view name) noexcept {
  for (const Manoeuvre& m : kAll)
    if (name == m.name) return &m;
  return nullptr;
}

}  // namespace stewart::cueing

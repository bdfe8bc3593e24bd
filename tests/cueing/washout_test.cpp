// The classical washout (firmware/cueing) against what it is defined to be:
// its channels' transfer functions (step and frequency responses computed
// analytically, not by the code under test), the tilt's rate and
// acceleration limits, the return to neutral of a sustained acceleration
// through the first-order break while the tilt keeps presenting it, the
// envelope scaling toward neutral, and [washout]'s reader.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>

#include "stewart/config/reader.hpp"
#include "stewart/cueing/washout.hpp"
#include "stewart/cueing/washout_config.hpp"
#include "stewart/model/kinematics.hpp"
#include "stewart/model/platform.hpp"

namespace stewart::cueing {
namespace {

constexpr double kDt = 1e-3, kG = 9.81, kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

CueInput at_rest() { return CueInput{Vec3(0.0, 0.0, kG), Vec3::Zero()}; }

// Heave: a step of the specific force, dF. X(s) = k dF / ((s + w)^2 (s + b))
// for zeta = 1 (the translational channel at its defaults: w = 2.5, b = 0.5):
// x(t) = k dF [c1 (e^-bt - e^-wt) + c3 t e^-wt], c1 = 1/(w-b)^2, c3 = 1/(b-w).
TEST(Washout, AHeaveStepFollowsItsThirdOrderHighPassExactly) {
  const WashoutConfig c;
  Washout w(c, kDt);
  const double dF = 2.0, A = c.force_scale * dF, wn = c.translation_omega[2], b = c.translation_break[2];
  const double c1 = 1.0 / ((wn - b) * (wn - b)), c3 = 1.0 / (b - wn);
  CueInput in = at_rest();
  in.specific_force[2] += dF;
  double worst = 0.0, peak = 0.0;
  for (int k = 1; k <= 20000; ++k) {
    const double t = k * kDt;
    const CuePose& p = w.step(in);
    const double want = A * (c1 * (std::exp(-b * t) - std::exp(-wn * t)) + c3 * t * std::exp(-wn * t));
    worst = std::max(worst, std::abs(p.offset[2] - want));
    peak = std::max(peak, p.offset[2]);
    // No other axis moves: heave has no tilt and no rotation.
    ASSERT_LT(p.offset.head<2>().norm() + p.offset.tail<3>().norm(), 1e-12) << "t = " << t;
  }
  std::printf("heave step %.1f m/s^2 (scaled %.1f): peak %.2f mm, worst error against the analytic response %.2e m\n", dF, A,
              peak * 1e3, worst);
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(peak, 0.05);
  EXPECT_LT(std::abs(w.output().offset[2]), 1e-4) << "back to neutral after 20 s (break 1/b = 2 s)";
}

// Heave again, in frequency: the steady-state gain and phase of heave
// against a sinusoidal specific force are |G(jw)| and arg G(jw) of
// G(s) = k s / ((s^2 + 2 zeta wn s + wn^2)(s + wb)), within the zero-order
// hold's half-period delay.
TEST(Washout, HeaveFrequencyResponseIsItsTransferFunction) {
  const WashoutConfig c;
  for (double omega : {0.3, 1.0, 2.5, 8.0}) {
    Washout w(c, kDt);
    const int settle = static_cast<int>(30.0 / kDt);
    const int periods = 5;
    const int n = static_cast<int>(periods * 2.0 * kPi / omega / kDt);
    double sc = 0.0, cc = 0.0;
    for (int k = 0; k < settle + n; ++k) {
      const double t = k * kDt;
      CueInput in = at_rest();
      in.specific_force[2] += std::sin(omega * (t + 0.5 * kDt));  // held over the step: its midpoint
      const double x = w.step(in).offset[2];
      if (k >= settle) {
        const double te = t + kDt;  // the output is at the end of the step
        sc += x * std::sin(omega * te);
        cc += x * std::cos(omega * te);
      }
    }
    const std::complex<double> measured(2.0 * sc / n, 2.0 * cc / n);  // x = Re(M) sin + Im(M) cos
    const std::complex<double> s(0.0, omega);
    const double wn = c.translation_omega[2], z = c.translation_zeta[2], wb = c.translation_break[2];
    const std::complex<double> g = c.force_scale * s / ((s * s + 2.0 * z * wn * s + wn * wn) * (s + wb));
    const double gain = std::abs(measured), phase = std::atan2(measured.imag(), measured.real());
    std::printf("heave at %.1f rad/s: gain %.5f (analytic %.5f), phase %.2f deg (analytic %.2f)\n", omega, gain, std::abs(g),
                phase / kDeg, std::arg(g) / kDeg);
    EXPECT_NEAR(gain / std::abs(g), 1.0, 0.01) << omega;
    EXPECT_NEAR(phase, std::arg(g), 1.0 * kDeg) << omega;
  }
}

// A sustained surge acceleration (a braking step, reversed: 2 m/s^2 forward
// for 60 s): the translation first moves with it, then returns to neutral
// through the first-order break, while the tilt pitches the platform nose up
// to beta = -asin(k a / g) and holds it, never faster than 3 deg/s nor harder
// than 20 deg/s^2. What the occupant feels along x at the end (gravity
// through the tilt, plus the platform's own acceleration) is the scaled
// command.
TEST(Washout, ASustainedAccelerationReturnsToNeutralWhileTheTiltHoldsIt) {
  const WashoutConfig c;
  Washout w(c, kDt);
  const double a = 2.0;
  CueInput in = at_rest();
  in.specific_force[0] = a;
  double max_rate = 0.0, max_acc = 0.0, max_x = 0.0, prev_rate = 0.0;
  for (int k = 0; k < static_cast<int>(60.0 / kDt); ++k) {
    const CuePose& p = w.step(in);
    max_x = std::max(max_x, std::abs(p.offset[0]));
    const double rate = w.tilt_rate()[1];
    max_rate = std::max(max_rate, std::abs(rate));
    max_acc = std::max(max_acc, std::abs(rate - prev_rate) / kDt);
    prev_rate = rate;
  }
  const CuePose& end = w.output();
  const double beta = -std::asin(c.force_scale * a / kG);
  std::printf("surge 2 m/s^2 for 60 s: travel up to %.1f mm, at the end %.3f mm; tilt %.3f deg (%.3f wanted), rate <= %.3f deg/s, "
              "acceleration <= %.2f deg/s^2\n",
              max_x * 1e3, end.offset[0] * 1e3, end.offset[4] / kDeg, beta / kDeg, max_rate / kDeg, max_acc / kDeg);
  EXPECT_GT(max_x, 0.05) << "the translation does present the onset";
  EXPECT_LT(std::abs(end.offset[0]), 1e-3) << "back to neutral through the break";
  EXPECT_NEAR(end.offset[4], beta, 1e-3) << "nose up, holding the sustained part";
  EXPECT_LT(std::abs(end.offset[3]) + std::abs(end.offset[5]), 1e-9);
  EXPECT_LE(max_rate, c.tilt_rate_max * kDeg * (1.0 + 1e-9));
  EXPECT_LE(max_acc, c.tilt_acceleration_max * kDeg * (1.0 + 1e-6));
  // The felt specific force along the platform's x: gravity through the tilt
  // (platform at rest at the end) is -g sin(beta) = the scaled command.
  const Mat3 r = rotation_from_angles(end.offset.tail<3>());
  const Vec3 felt = r.transpose() * (end.acc.head<3>() + Vec3(0.0, 0.0, kG));
  EXPECT_NEAR(felt[0], c.force_scale * a, 1e-3);
}

// A yaw rate step (a coordinated turn's entry) through the second-order
// high-pass and the integration: gamma(s) = k R / (s + w)^2 for zeta = 1,
// gamma(t) = k R t e^-wt: its peak k R / (w e) at t = 1/w, then back to 0.
TEST(Washout, AYawRateStepPeaksAndReturnsAsItsHighPassSays) {
  const WashoutConfig c;
  Washout w(c, kDt);
  const double R = 0.2, k = c.rotation_scale, wr = c.rotation_omega[2];
  CueInput in = at_rest();
  in.angular_rate[2] = R;
  double peak = 0.0, t_peak = 0.0, worst = 0.0;
  for (int n = 1; n <= 20000; ++n) {
    const double t = n * kDt;
    const double g = w.step(in).offset[5];
    if (g > peak) {
      peak = g;
      t_peak = t;
    }
    worst = std::max(worst, std::abs(g - k * R * t * std::exp(-wr * t)));
  }
  EXPECT_NEAR(peak, k * R / (wr * std::numbers::e), 1e-4);
  EXPECT_NEAR(t_peak, 1.0 / wr, 0.01);
  EXPECT_LT(worst, 1e-4);
  EXPECT_LT(std::abs(w.output().offset[5]), 1e-6);
}

// A coordinated turn: lateral specific force and yaw rate together, 20 s.
// The tilt rolls the platform to present the lateral force (alpha =
// asin(k f_y / g)), the yaw washes out; reset() brings it all back.
TEST(Washout, ACoordinatedTurnRollsToPresentTheLateralForce) {
  const WashoutConfig c;
  Washout w(c, kDt);
  CueInput in = at_rest();
  in.specific_force[1] = 1.5;
  in.angular_rate[2] = 0.15;
  for (int n = 0; n < 20000; ++n) w.step(in);
  EXPECT_NEAR(w.tilt()[0], std::asin(c.force_scale * 1.5 / kG), 1e-3);
  EXPECT_LT(std::abs(w.output().offset[5]), 1e-3);
  EXPECT_LT(std::abs(w.output().offset[1]), 1e-3);
  w.reset();
  EXPECT_EQ(w.output().offset, Vec6::Zero());
  EXPECT_EQ(w.step(at_rest()).offset, Vec6::Zero()) << "at rest it stays at neutral";
}

// An output beyond the envelope is scaled toward neutral along its own
// direction: every leg inside, the axes' ratios unchanged (no axis clipped
// alone); an output inside is left as it is.
TEST(Envelope, AnOutputBeyondTheLegLimitsIsScaledTowardNeutralNotClipped) {
  const PlatformDescription p = reference_platform();
  Envelope e;
  e.neutral = p.neutral;
  e.leg_min = p.limits.soft_min;
  e.leg_max = p.limits.soft_max;
  CuePose inside;
  inside.offset << 0.05, 0.0, 0.02, 0.0, 0.01, 0.0;
  CuePose copy = inside;
  EXPECT_EQ(scale_into_envelope(p.geometry, e, copy), 1.0);
  EXPECT_EQ(copy.offset, inside.offset);
  CuePose far;
  far.offset << 1.5, 0.0, 0.8, 0.0, -0.3, 0.2;
  far.rate << 0.3, 0.0, 0.1, 0.0, 0.0, 0.0;
  const Vec6 dir = far.offset;
  const double lambda = scale_into_envelope(p.geometry, e, far);
  ASSERT_GT(lambda, 0.0);
  ASSERT_LT(lambda, 1.0);
  EXPECT_LT((far.offset - lambda * dir).norm(), 1e-12) << "along its own direction";
  EXPECT_NEAR(far.rate[0], 0.3 * lambda, 1e-12);
  Pose q;
  q.position = p.neutral.position + far.offset.head<3>();
  q.angles = p.neutral.angles + far.offset.tail<3>();
  const LegVec l = leg_lengths(p.geometry, q);
  EXPECT_LE(l.maxCoeff(), e.leg_max + 1e-9);
  EXPECT_GE(l.minCoeff(), e.leg_min - 1e-9);
  EXPECT_GT(std::max(e.leg_max - l.maxCoeff(), l.minCoeff() - e.leg_min), -1e-9);
  EXPECT_LT(std::min(e.leg_max - l.maxCoeff(), l.minCoeff() - e.leg_min), 1e-6) << "on the boundary, not short of it";
}

TEST(WashoutConfig, ReadsEveryKeyAndSaysWhereAValueIsWrong) {
  config::ConfigErrors errors;
  const config::Document doc = config::Document::parse(
      "[washout]\nforce_scale = 0.6\ntranslation_omega = [2.0, 2.5, 3.0]\nrotation_zeta = 0.8\ntilt_rate_max = 4.0\n", "w.toml",
      errors);
  WashoutConfig c;
  read_washout_config(doc.root().optional_table("washout"), c);
  ASSERT_TRUE(errors.empty()) << errors.lines()[0];
  EXPECT_EQ(c.force_scale, 0.6);
  EXPECT_EQ(c.translation_omega, Eigen::Vector3d(2.0, 2.5, 3.0));
  EXPECT_EQ(c.rotation_zeta, Eigen::Vector3d(0.8, 0.8, 0.8));
  EXPECT_EQ(c.tilt_rate_max, 4.0);
  // describe() reads back to the same values.
  config::ConfigErrors again_errors;
  const config::Document again = config::Document::parse(describe_washout_config(c), "described.toml", again_errors);
  WashoutConfig d;
  read_washout_config(again.root().optional_table("washout"), d);
  ASSERT_TRUE(again_errors.empty());
  EXPECT_EQ(d.translation_omega, c.translation_omega);
  EXPECT_EQ(d.force_scale, c.force_scale);

  config::ConfigErrors bad_errors;
  const config::Document bad = config::Document::parse("[washout]\ntranslation_break = [0.5, -1.0, 0.5]\n", "bad.toml", bad_errors);
  WashoutConfig e;
  read_washout_config(bad.root().optional_table("washout"), e);
  ASSERT_EQ(bad_errors.size(), 1u);
  const std::string line = bad_errors.lines()[0];
  EXPECT_NE(line.find("bad.toml:2"), std::string::npos) << line;
  EXPECT_NE(line.find("translation_break"), std::string::npos) << line;
}

}  // namespace
}  // namespace stewart::cueing

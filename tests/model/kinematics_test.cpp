// Kinematics invariants: the angle convention, IK against FK, the Jacobian
// against finite differences of IK, leg rates against finite differences.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "stewart/model/kinematics.hpp"
#include "stewart/model/platform.hpp"

namespace stewart {
namespace {

const PlatformDescription kRef = reference_platform();

Pose random_reachable_pose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> xy(-0.6, 0.6), z(1.9, 3.4), ang(-0.35, 0.35);
  for (;;) {
    Pose p{Vec3(xy(rng), xy(rng), z(rng)), Vec3(ang(rng), ang(rng), ang(rng))};
    const LegVec l = leg_lengths(kRef.geometry, p);
    if (l.minCoeff() >= kRef.limits.hard_min && l.maxCoeff() <= kRef.limits.hard_max) return p;
  }
}

TEST(Angles, RotationIsZYXProductOfElementaryRotations) {
  const Vec3 a(0.3, -0.2, 0.7);
  const Mat3 expected = (Eigen::AngleAxisd(a.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(a.y(), Vec3::UnitY()) *
                         Eigen::AngleAxisd(a.x(), Vec3::UnitX()))
                            .toRotationMatrix();
  EXPECT_LT((rotation_from_angles(a) - expected).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((angles_from_rotation(expected) - a).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Angles, EulerRateMatrixGivesWorldAngularVelocity) {
  // omega from finite differences of R: skew(omega) = R_dot R^T.
  const Vec3 a(0.2, 0.4, -0.6), rate(0.7, -0.3, 0.5);
  const double h = 1e-6;
  const Mat3 Rd = (rotation_from_angles(a + h * rate) - rotation_from_angles(a - h * rate)) / (2 * h);
  const Mat3 W = Rd * rotation_from_angles(a).transpose();
  const Vec3 w_fd(W(2, 1), W(0, 2), W(1, 0));
  EXPECT_LT((euler_rate_matrix(a) * rate - w_fd).norm(), 1e-8);
  // omega_dot for constant angle rates, by finite differences of omega.
  const Vec3 wd_fd = (euler_rate_matrix(a + h * rate) * rate - euler_rate_matrix(a - h * rate) * rate) / (2 * h);
  EXPECT_LT((euler_rate_matrix_dot_times(a, rate) - wd_fd).norm(), 1e-8);
}

TEST(InverseKinematics, NeutralLegLengthMatchesReference) {
  const LegVec l = leg_lengths(kRef.geometry, kRef.neutral);
  for (int i = 0; i < kLegs; ++i) EXPECT_NEAR(l[i], 3.1538, 5e-5) << "leg " << i + 1;
}

TEST(InverseKinematics, PaperTrajectoryStartLengths) {
  // plant-reference.md: at t = 0 of the paper trajectory (X = Y = 0.1, Z = 2.5).
  const LegVec l = leg_lengths(kRef.geometry, Pose{Vec3(0.1, 0.1, 2.5), Vec3::Zero()});
  const double expected[kLegs] = {3.4086, 3.4457, 3.4954, 3.4454, 3.5796, 3.5925};
  for (int i = 0; i < kLegs; ++i) EXPECT_NEAR(l[i], expected[i], 1e-4) << "leg " << i + 1;
}

TEST(ForwardKinematics, RoundTripTenThousandRandomPosesFromNeutral) {
  std::mt19937_64 rng(42);
  double worst_pos = 0.0, worst_ang = 0.0;
  int worst_iterations = 0;
  for (int n = 0; n < 10000; ++n) {
    const Pose truth = random_reachable_pose(rng);
    const FkResult r = forward_kinematics(kRef.geometry, leg_lengths(kRef.geometry, truth), kRef.neutral);
    ASSERT_TRUE(r.ok()) << "pose " << n << ": " << to_string(r.status);
    worst_pos = std::max(worst_pos, (r.pose.position - truth.position).cwiseAbs().maxCoeff());
    worst_ang = std::max(worst_ang, (r.pose.angles - truth.angles).cwiseAbs().maxCoeff());
    worst_iterations = std::max(worst_iterations, r.iterations);
  }
  EXPECT_LT(worst_pos, 1e-9);
  EXPECT_LT(worst_ang, 1e-9);
  RecordProperty("worst_position_error_m", std::to_string(worst_pos));
  RecordProperty("worst_iterations", worst_iterations);
}

TEST(ForwardKinematics, WarmStartConvergesInFewIterations) {
  Pose prev = kRef.neutral;
  int worst = 0;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * 1e-3;
    const Pose truth{Vec3(0.2 * std::sin(2 * t), 0.1 * std::cos(3 * t), 2.6 + 0.2 * std::sin(t)),
                     Vec3(0.1 * std::sin(t), -0.05 * std::sin(2 * t), 0.08 * std::cos(t))};
    const FkResult r = forward_kinematics(kRef.geometry, leg_lengths(kRef.geometry, truth), prev);
    ASSERT_TRUE(r.ok());
    EXPECT_LT((r.pose.as_vec() - truth.as_vec()).cwiseAbs().maxCoeff(), 1e-9);
    worst = std::max(worst, r.iterations);
    prev = r.pose;
  }
  EXPECT_LE(worst, 4);
}

TEST(ForwardKinematics, PoorGuessConvergesCorrectlyOrReportsFailure) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> wild(-3.0, 3.0);
  int converged = 0, failed = 0;
  for (int n = 0; n < 2000; ++n) {
    const Pose truth = random_reachable_pose(rng);
    const LegVec lengths = leg_lengths(kRef.geometry, truth);
    const Pose guess{Vec3(wild(rng), wild(rng), wild(rng)), Vec3(wild(rng), wild(rng), wild(rng))};
    const FkResult r = forward_kinematics(kRef.geometry, lengths, guess);
    if (r.ok()) {
      ++converged;
      // Whatever pose it returns must really have these leg lengths, above the base.
      EXPECT_LT((leg_lengths(kRef.geometry, r.pose) - lengths).cwiseAbs().maxCoeff(), 1e-11);
      EXPECT_GT(r.pose.position.z(), 0.0);
    } else {
      ++failed;
      EXPECT_NE(r.status, FkStatus::kConverged);
    }
  }
  EXPECT_EQ(converged + failed, 2000);
  RecordProperty("converged", converged);
}

TEST(ForwardKinematics, ImpossibleLengthsAreReportedNotReturned) {
  LegVec lengths;
  lengths << 0.5, 9.0, 0.5, 9.0, 0.5, 9.0;  // no assembly exists
  const FkResult r = forward_kinematics(kRef.geometry, lengths, kRef.neutral);
  EXPECT_FALSE(r.ok());
  EXPECT_GT(r.residual, 1e-6);
}

TEST(ForwardKinematics, NonFiniteInputIsReported) {
  LegVec lengths = LegVec::Constant(3.2);
  lengths[3] = std::nan("");
  EXPECT_EQ(forward_kinematics(kRef.geometry, lengths, kRef.neutral).status, FkStatus::kNonFinite);
}

TEST(Jacobian, MatchesFiniteDifferencesOfInverseKinematics) {
  std::mt19937_64 rng(3);
  for (int n = 0; n < 200; ++n) {
    const Pose pose = random_reachable_pose(rng);
    const LegGeometry legs = inverse_kinematics(kRef.geometry, pose);
    const Mat3 R = rotation_from_angles(pose.angles);
    // Twist Jacobian: translate by h e_k, or rotate by h about world axis e_k.
    Mat6 fd;
    const double h = 1e-6;
    for (int k = 0; k < 6; ++k) {
      LegGeometry plus, minus;
      Vec3 dp = Vec3::Zero();
      Mat3 Rp = R, Rm = R;
      if (k < 3) {
        dp[k] = h;
      } else {
        Rp = Eigen::AngleAxisd(h, Vec3::Unit(k - 3)).toRotationMatrix() * R;
        Rm = Eigen::AngleAxisd(-h, Vec3::Unit(k - 3)).toRotationMatrix() * R;
      }
      inverse_kinematics(kRef.geometry, pose.position + dp, Rp, plus);
      inverse_kinematics(kRef.geometry, pose.position - dp, Rm, minus);
      fd.col(k) = (plus.length - minus.length) / (2 * h);
    }
    EXPECT_LT((jacobian(legs) - fd).cwiseAbs().maxCoeff(), 1e-8) << "pose " << n;
    // Pose-rate Jacobian against differences in (X, Y, Z, alpha, beta, gamma).
    Mat6 fdp;
    for (int k = 0; k < 6; ++k) {
      Vec6 e = Vec6::Zero();
      e[k] = h;
      fdp.col(k) = (leg_lengths(kRef.geometry, Pose::from_vec(pose.as_vec() + e)) -
                    leg_lengths(kRef.geometry, Pose::from_vec(pose.as_vec() - e))) /
                   (2 * h);
    }
    EXPECT_LT((pose_jacobian(legs, pose.angles) - fdp).cwiseAbs().maxCoeff(), 1e-8) << "pose " << n;
  }
}

TEST(LegMotion, RatesAndAccelerationsMatchFiniteDifferences) {
  // A smooth pose path x(t); compare leg_motion with differences of IK along it.
  auto path = [](double t) {
    Vec6 x;
    x << 0.2 * std::sin(1.3 * t), -0.1 * std::cos(0.7 * t), 2.7 + 0.3 * std::sin(2.1 * t), 0.15 * std::sin(1.9 * t),
        -0.1 * std::cos(1.1 * t), 0.2 * std::sin(0.5 * t);
    return x;
  };
  const double h = 1e-4;
  for (double t = 0.0; t < 5.0; t += 0.37) {
    const Vec6 rate = (path(t + h) - path(t - h)) / (2 * h);
    const Vec6 acc = (path(t + h) - 2 * path(t) + path(t - h)) / (h * h);
    const LegMotion m = leg_motion(kRef.geometry, Pose::from_vec(path(t)), rate, acc);
    const LegVec lp = leg_lengths(kRef.geometry, Pose::from_vec(path(t + h)));
    const LegVec l0 = leg_lengths(kRef.geometry, Pose::from_vec(path(t)));
    const LegVec lm = leg_lengths(kRef.geometry, Pose::from_vec(path(t - h)));
    EXPECT_LT((m.q - l0).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((m.qd - (lp - lm) / (2 * h)).cwiseAbs().maxCoeff(), 1e-6) << "t = " << t;
    EXPECT_LT((m.qdd - (lp - 2 * l0 + lm) / (h * h)).cwiseAbs().maxCoeff(), 1e-4) << "t = " << t;
  }
}

}  // namespace
}  // namespace stewart

// The one-pass forward_terms (and the block solve the plant uses) against the
// leg-by-leg reference of dynamics_reference.hpp: the optimised path must give
// the same M, h, J, leg lengths and rates, and the same accelerations, to
// rounding (1e-12 relative), on the reference platform and on a platform with
// different masses and joints out of the plate planes.
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "model/dynamics_reference.hpp"
#include "stewart/model/dynamics.hpp"

namespace stewart {
namespace {

constexpr double kRel = 1e-12;

double max_abs(const Eigen::MatrixXd& a) { return a.cwiseAbs().maxCoeff(); }

RigidState random_state(std::mt19937_64& rng, double speed) {
  std::uniform_real_distribution<double> xy(-0.4, 0.4), z(2.2, 3.2), ang(-0.3, 0.3), u(-1.0, 1.0);
  const Pose pose{Vec3(xy(rng), xy(rng), z(rng)), Vec3(ang(rng), ang(rng), ang(rng))};
  Vec6 tw;
  for (int k = 0; k < 6; ++k) tw[k] = speed * u(rng);
  return rigid_state(pose, tw);
}

PlatformDescription skewed_platform() {
  PlatformDescription p = reference_platform();
  p.mass.platform = {900.0, Vec3(250.0, 320.0, 500.0)};
  p.mass.upper = {40.0, 20.0, 0.02, 1.1};
  p.mass.lower = {70.0, 35.0, 0.1, 1.3};
  p.mass.gravity = 9.7;
  for (int i = 0; i < kLegs; ++i) {
    const auto k = static_cast<std::size_t>(i);
    p.geometry.top_joints[k].z() = -0.05 + 0.02 * i;
    p.geometry.base_joints[k].z() = 0.03 * (i % 3);
  }
  return p;
}

void expect_terms_match_reference(const PlatformDescription& pd, std::uint64_t seed) {
  const Dynamics dyn(pd.geometry, pd.mass);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> force(-2e4, 2e4);
  for (int n = 0; n < 300; ++n) {
    // Slow, fast (5 rad/s) and at rest, so both the velocity and the gravity parts are compared.
    const RigidState s = random_state(rng, n % 3 == 0 ? 0.0 : (n % 3 == 1 ? 1.0 : 5.0));
    Mat6 M_ref;
    Vec6 h_ref;
    LegGeometry legs_ref;
    reference::mass_matrix_and_bias(pd.geometry, pd.mass, s, M_ref, h_ref, legs_ref);

    ForwardTerms t;
    dyn.forward_terms(s, t);
    EXPECT_LE(max_abs(t.M - M_ref), kRel * max_abs(M_ref)) << "sample " << n;
    EXPECT_LE(max_abs(t.h - h_ref), kRel * max_abs(h_ref)) << "sample " << n;
    const Mat6 J_ref = jacobian(legs_ref);
    EXPECT_LE(max_abs(t.J - J_ref), kRel * max_abs(J_ref)) << "sample " << n;
    EXPECT_LE(max_abs(t.length - legs_ref.length), kRel * max_abs(legs_ref.length)) << "sample " << n;
    EXPECT_LE(max_abs(t.rate - J_ref * s.twist), kRel * (1.0 + max_abs(J_ref * s.twist))) << "sample " << n;

    // The public forms built on it.
    Mat6 M;
    Vec6 h;
    LegGeometry legs;
    dyn.mass_matrix_and_bias(s, M, h, legs);
    EXPECT_EQ(M, t.M);
    EXPECT_EQ(h, t.h);
    for (int i = 0; i < kLegs; ++i) {
      const auto k = static_cast<std::size_t>(i);
      EXPECT_LE((legs.unit[k] - legs_ref.unit[k]).cwiseAbs().maxCoeff(), kRel);
      EXPECT_LE((legs.arm[k] - legs_ref.arm[k]).cwiseAbs().maxCoeff(), kRel * legs_ref.arm[k].norm());
    }

    LegVec tau;
    for (int i = 0; i < kLegs; ++i) tau[i] = force(rng);
    const Vec6 acc_ref = reference::forward_dynamics(pd.geometry, pd.mass, s, tau);
    const Vec6 acc = dyn.forward_dynamics(s, tau);
    // Relative to the size of the generalised forces over M's smallest eigenvalue.
    const double scale = max_abs(h_ref) + max_abs(J_ref.transpose() * tau);
    const double lambda_min = Eigen::SelfAdjointEigenSolver<Mat6>(M_ref).eigenvalues().minCoeff();
    EXPECT_LE(max_abs(acc - acc_ref), kRel * scale / lambda_min) << "sample " << n;
  }
}

TEST(ForwardTerms, AgreeWithTheLegByLegReferenceOnTheReferencePlatform) {
  expect_terms_match_reference(reference_platform(), 21);
}

TEST(ForwardTerms, AgreeWithTheLegByLegReferenceWithOtherMassesAndJointsOutOfPlane) {
  expect_terms_match_reference(skewed_platform(), 22);
}

TEST(SolveSpd, AgreesWithCholeskyAndReadsOnlyTheLowerTriangle) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 500; ++n) {
    Mat6 Q;
    for (int k = 0; k < 36; ++k) Q(k) = u(rng);
    // Eigenvalues from 1 to about 1e3 times the scale: more spread than any mass matrix of ours.
    Mat6 A = Q * Q.transpose() + 1e-3 * Mat6::Identity();
    A *= 1e3;
    Vec6 b;
    for (int k = 0; k < 6; ++k) b[k] = u(rng);
    const Vec6 x_ref = A.llt().solve(b);
    Mat6 lower = A;
    lower.triangularView<Eigen::StrictlyUpper>().setConstant(std::nan(""));
    const Vec6 x = solve_spd(lower, b);
    const double cond = Eigen::SelfAdjointEigenSolver<Mat6>(A).eigenvalues().maxCoeff() /
                        Eigen::SelfAdjointEigenSolver<Mat6>(A).eigenvalues().minCoeff();
    EXPECT_LE(max_abs(x - x_ref), 1e-14 * cond * max_abs(x_ref)) << "sample " << n << ", cond " << cond;
  }
}

}  // namespace
}  // namespace stewart

// Rigid-body dynamics of the whole platform: the moving plate (6 DOF) and the
// twelve leg bodies whose motion the plate's motion fixes, gravity on every
// body. Written as
//
//     M(x) * twist_dot + h(x, twist) = J(x)^T * tau
//
// in the twist coordinates [v; omega] (world frame), derived by virtual work
// (Tsai 2000): each body contributes J_c^T (its inertial wrench minus
// gravity). Each leg body's angular velocity is s x s_dot (spin neglected), so
// only its transverse inertia enters.
//
// The platform's mass and inertia, and each leg body's, enter linearly: the
// inverse dynamics equal regressor(...) * [m_platform, m_upper, m_lower] when
// the inertias scale with their masses (the A-S baseline relies on this).
//
// Pure functions: no allocation, no clock.
#pragma once

#include "stewart/model/kinematics.hpp"
#include "stewart/model/platform.hpp"
#include "stewart/model/types.hpp"

namespace stewart {

// Platform state in the form the dynamics and the plant use.
struct RigidState {
  Vec3 p = Vec3::Zero();
  Mat3 R = Mat3::Identity();
  Vec6 twist = Vec6::Zero();  // [v; omega], world frame
};

// Everything one forward-dynamics evaluation needs at a state, computed in one
// pass over the legs (Dynamics::forward_terms): what the plant evaluates four
// times per RK4 step.
struct ForwardTerms {
  Mat6 M;            // mass matrix (symmetric positive definite)
  Vec6 h;            // bias forces: Coriolis, centrifugal, gravity
  Mat6 J;            // Jacobian, row i = [s_i^T, (r_i x s_i)^T]
  LegVec length;     // l_i
  LegVec rate;       // l_dot = J twist
};

// Solves A x = b for a symmetric positive definite 6x6 A (reads its lower
// triangle) by block elimination on its 3x3 blocks, without pivoting.
Vec6 solve_spd(const Mat6& A, const Vec6& b) noexcept;

class Dynamics {
 public:
  Dynamics(const Geometry& geometry, const MassProps& mass) noexcept;

  const Geometry& geometry() const noexcept { return geometry_; }
  const MassProps& mass() const noexcept { return mass_; }

  // Mass matrix M and bias forces h (Coriolis, centrifugal, gravity) at a
  // state, plus the leg geometry there (for J). M is symmetric positive definite.
  void mass_matrix_and_bias(const RigidState& s, Mat6& M, Vec6& h, LegGeometry& legs) const noexcept;

  // M, h, J, the leg lengths and the leg rates at a state, in one pass.
  void forward_terms(const RigidState& s, ForwardTerms& out) const noexcept;

  // Generalised force M * twist_dot + h, computed directly from the body
  // accelerations (independent of mass_matrix_and_bias: a test compares them).
  Vec6 generalized_force(const RigidState& s, const Vec6& twist_dot) const noexcept;

  // Leg forces tau that produce twist_dot at state s: J^T tau = M twist_dot + h.
  LegVec inverse_dynamics(const RigidState& s, const Vec6& twist_dot) const noexcept;

  // The inverse dynamics and, from the same leg geometry, the platform's
  // regressor in its mass m and first moment h = m com (platform frame):
  // column 0 the leg forces per kilogram at the platform origin (inertia
  // about the COM scaled with the mass, gravity included), columns 1-3 per
  // kilogram-metre of h along the platform's X, Y, Z. A platform (m', h')
  // where the model has (m, h) needs total + Y [m' - m; h' - h], up to the
  // terms quadratic in the COM offset (m rho x (w' x rho): zero at rest).
  void inverse_dynamics_and_platform_regressor(const RigidState& s, const Vec6& twist_dot, LegVec& total,
                                               Mat64& platform) const noexcept;
  // The platform body (what rides on it) replaced: mass, inertia, COM.
  void set_platform(const RigidBodyProps& p) noexcept { mass_.platform = p; }

  // Columns: inverse dynamics with a unit mass (and inertia scaled alike) in
  // the platform, the upper leg bodies, the lower leg bodies; gravity included.
  Mat63 mass_regressor(const RigidState& s, const Vec6& twist_dot) const noexcept;

  // Twist derivative under leg forces tau: M^-1 (J^T tau - h).
  Vec6 forward_dynamics(const RigidState& s, const LegVec& tau) const noexcept;

  double kinetic_energy(const RigidState& s) const noexcept;
  // Gravity potential, zero at Z = 0 for every body.
  double potential_energy(const RigidState& s) const noexcept;

  // Leg forces that hold the platform at rest at `pose`: J^-T * (gravity wrench of all bodies).
  LegVec static_forces(const Pose& pose) const noexcept;

 private:
  Geometry geometry_;
  MassProps mass_;
  // For forward_terms: the joint coordinates leg by leg (column k holds
  // coordinate k of the six legs), and m_lo d_lo^2 + I_lo + I_up, the legs'
  // moment about the base joint without the upper body's m_up (l - d_up)^2.
  Eigen::Matrix<double, kLegs, 3> top_by_leg_, base_by_leg_;
  double leg_moment0_;
};

RigidState rigid_state(const Pose& pose, const Vec6& twist = Vec6::Zero()) noexcept;

}  // namespace stewart

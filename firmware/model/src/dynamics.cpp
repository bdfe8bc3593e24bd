// Rigid-body dynamics of the platform and its twelve leg bodies (see dynamics.hpp).
//
// Per leg, with the top joint moving at v_a and accelerating at a_a:
//   l_dot = s . v_a,  s_dot = (v_a - l_dot s) / l,  omega_leg = s x s_dot,
//   l_ddot = s_dot . v_a + s . a_a,  s_ddot = (a_a - l_ddot s - 2 l_dot s_dot) / l,
//   lower COM = b + d_lo s,  upper COM = b + (l - d_up) s.
// Each body's velocity is G_c v_a, so its inertial wrench minus gravity maps to
// an equivalent force at the top joint f_a = sum G_c^T (...), and that force to
// the platform twist through A = [I, -skew(r)]: generalised force [f_a; r x f_a].
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "stewart/model/dynamics.hpp"

namespace stewart {

namespace {

std::size_t idx(int i) { return static_cast<std::size_t>(i); }

// One leg at a state: its geometry and the equivalent force at its top joint
// of both its bodies' inertial forces minus gravity, for the platform
// accelerating at (vd, wd). f_a = sum over the bodies of G_c^T (...), with
// G_lo = (d_lo / l) P, G_up = s s^T + ((l - d_up) / l) P, G_omega = skew(s) / l,
// P = I - s s^T.
struct LegTerms {
  Vec3 r, s, fa;
  double l;
};

LegTerms leg_terms(const Geometry& g, const MassProps& m, const RigidState& st, int i, const Vec3& vd,
                   const Vec3& wd) noexcept {
  const Vec3 gvec(0.0, 0.0, -m.gravity);
  const Vec3 v = st.twist.head<3>(), w = st.twist.tail<3>();
  const double d_lo = m.lower.com_from_joint, d_up = m.upper.com_from_joint;
  const double I_leg = m.lower.inertia_transverse + m.upper.inertia_transverse;
  LegTerms t;
  t.r = st.R * g.top_joints[idx(i)];
  const Vec3 L = st.p + t.r - g.base_joints[idx(i)];
  t.l = L.norm();
  t.s = L / t.l;
  const Vec3& s = t.s;
  const double l = t.l;
  const Vec3 va = v + w.cross(t.r);
  const Vec3 aa = vd + wd.cross(t.r) + w.cross(w.cross(t.r));
  const double ld = s.dot(va);
  const Vec3 sd = (va - ld * s) / l;
  const double ldd = sd.dot(va) + s.dot(aa);
  const Vec3 sdd = (aa - ldd * s - 2.0 * ld * sd) / l;

  const Vec3 F_lo = m.lower.mass * (d_lo * sdd - gvec);
  const Vec3 F_up = m.upper.mass * (ldd * s + 2.0 * ld * sd + (l - d_up) * sdd - gvec);
  const Vec3 N = I_leg * s.cross(sdd);  // both bodies turn with omega_leg = s x s_dot
  const Vec3 pl = F_lo - s * s.dot(F_lo), pu = F_up - s * s.dot(F_up);
  t.fa = (d_lo / l) * pl + s * s.dot(F_up) + ((l - d_up) / l) * pu + N.cross(s) / l;
  return t;
}

// Generalised force M * twist_dot + h for the given mass properties.
Vec6 generalized_force_of(const Geometry& g, const MassProps& m, const RigidState& st,
                          const Vec6& twist_dot) noexcept {
  const Vec3 gvec(0.0, 0.0, -m.gravity);
  const Vec3 w = st.twist.tail<3>();
  const Vec3 vd = twist_dot.head<3>(), wd = twist_dot.tail<3>();

  const Mat3 Iw = st.R * m.platform.inertia.asDiagonal() * st.R.transpose();
  Vec6 gf;
  gf.head<3>() = m.platform.mass * (vd - gvec);
  gf.tail<3>() = Iw * wd + w.cross(Iw * w);

  for (int i = 0; i < kLegs; ++i) {
    const LegTerms t = leg_terms(g, m, st, i, vd, wd);
    gf.head<3>() += t.fa;
    gf.tail<3>() += t.r.cross(t.fa);
  }
  return gf;
}

MassProps unit_group(const MassProps& m, int group) noexcept {
  MassProps u;
  u.gravity = m.gravity;
  u.platform = {0.0, Vec3::Zero()};
  u.upper = {0.0, 0.0, 0.0, m.upper.com_from_joint};
  u.lower = {0.0, 0.0, 0.0, m.lower.com_from_joint};
  if (group == 0) u.platform = {1.0, m.platform.inertia / m.platform.mass};
  if (group == 1) u.upper = {1.0, m.upper.inertia_transverse / m.upper.mass, m.upper.inertia_axial / m.upper.mass, m.upper.com_from_joint};
  if (group == 2) u.lower = {1.0, m.lower.inertia_transverse / m.lower.mass, m.lower.inertia_axial / m.lower.mass, m.lower.com_from_joint};
  return u;
}

}  // namespace

RigidState rigid_state(const Pose& pose, const Vec6& twist) noexcept {
  return RigidState{pose.position, rotation_from_angles(pose.angles), twist};
}

Dynamics::Dynamics(const Geometry& geometry, const MassProps& mass) noexcept : geometry_(geometry), mass_(mass) {}

void Dynamics::mass_matrix_and_bias(const RigidState& st, Mat6& M, Vec6& h, LegGeometry& legs) const noexcept {
  const MassProps& m = mass_;
  const Vec3 gvec(0.0, 0.0, -m.gravity);
  const Vec3 w = st.twist.tail<3>();
  const Mat3 Iw = st.R * m.platform.inertia.asDiagonal() * st.R.transpose();

  M.setZero();
  M.topLeftCorner<3, 3>().diagonal().setConstant(m.platform.mass);
  M.bottomRightCorner<3, 3>() = Iw;
  h.head<3>() = -m.platform.mass * gvec;
  h.tail<3>() = w.cross(Iw * w);

  const double d_lo = m.lower.com_from_joint, d_up = m.upper.com_from_joint;
  const double I_leg = m.lower.inertia_transverse + m.upper.inertia_transverse;
  const Vec3 zero = Vec3::Zero();
  for (int i = 0; i < kLegs; ++i) {
    // Bias: the body accelerations with twist_dot = 0.
    const LegTerms t = leg_terms(geometry_, m, st, i, zero, zero);
    const Vec3& r = t.r;
    const Vec3& s = t.s;
    const double l = t.l;
    legs.length[i] = l;
    legs.unit[idx(i)] = s;
    legs.arm[idx(i)] = r;
    h.head<3>() += t.fa;
    h.tail<3>() += r.cross(t.fa);

    // Mass matrix: the leg's kinetic energy is 1/2 v_a^T K v_a with
    // K = alpha P + m_up s s^T, and v_a = A twist.
    const double alpha = (m.lower.mass * d_lo * d_lo + m.upper.mass * (l - d_up) * (l - d_up) + I_leg) / (l * l);
    const double beta = m.upper.mass - alpha;
    Vec6 j;
    j << s, r.cross(s);
    const Mat3 Rx = skew(r);
    M.topLeftCorner<3, 3>().diagonal().array() += alpha;
    M.topRightCorner<3, 3>() -= alpha * Rx;
    M.bottomLeftCorner<3, 3>() += alpha * Rx;
    M.bottomRightCorner<3, 3>() += alpha * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
    M += beta * j * j.transpose();
  }
}

Vec6 Dynamics::generalized_force(const RigidState& s, const Vec6& twist_dot) const noexcept {
  return generalized_force_of(geometry_, mass_, s, twist_dot);
}

LegVec Dynamics::inverse_dynamics(const RigidState& s, const Vec6& twist_dot) const noexcept {
  LegGeometry legs;
  inverse_kinematics(geometry_, s.p, s.R, legs);
  const Mat6 J = jacobian(legs);
  return J.transpose().partialPivLu().solve(generalized_force(s, twist_dot));
}

Mat63 Dynamics::mass_regressor(const RigidState& s, const Vec6& twist_dot) const noexcept {
  LegGeometry legs;
  inverse_kinematics(geometry_, s.p, s.R, legs);
  const Eigen::PartialPivLU<Mat6> lu(jacobian(legs).transpose());
  Mat63 Y;
  for (int k = 0; k < 3; ++k) Y.col(k) = lu.solve(generalized_force_of(geometry_, unit_group(mass_, k), s, twist_dot));
  return Y;
}

Vec6 Dynamics::forward_dynamics(const RigidState& s, const LegVec& tau) const noexcept {
  Mat6 M;
  Vec6 h;
  LegGeometry legs;
  mass_matrix_and_bias(s, M, h, legs);
  return M.llt().solve(jacobian(legs).transpose() * tau - h);
}

double Dynamics::kinetic_energy(const RigidState& st) const noexcept {
  const MassProps& m = mass_;
  const Vec3 v = st.twist.head<3>(), w = st.twist.tail<3>();
  const Mat3 Iw = st.R * m.platform.inertia.asDiagonal() * st.R.transpose();
  double T = 0.5 * m.platform.mass * v.squaredNorm() + 0.5 * w.dot(Iw * w);
  const double d_lo = m.lower.com_from_joint, d_up = m.upper.com_from_joint;
  const double I_leg = m.lower.inertia_transverse + m.upper.inertia_transverse;
  for (int i = 0; i < kLegs; ++i) {
    const Vec3 r = st.R * geometry_.top_joints[idx(i)];
    const Vec3 L = st.p + r - geometry_.base_joints[idx(i)];
    const double l = L.norm();
    const Vec3 s = L / l;
    const Vec3 va = v + w.cross(r);
    const double ld = s.dot(va);
    const Vec3 sd = (va - ld * s) / l;
    const Vec3 v_lo = d_lo * sd;
    const Vec3 v_up = ld * s + (l - d_up) * sd;
    const Vec3 w_leg = s.cross(sd);
    T += 0.5 * m.lower.mass * v_lo.squaredNorm() + 0.5 * m.upper.mass * v_up.squaredNorm() +
         0.5 * I_leg * w_leg.squaredNorm();
  }
  return T;
}

double Dynamics::potential_energy(const RigidState& st) const noexcept {
  const MassProps& m = mass_;
  double V = m.platform.mass * m.gravity * st.p.z();
  for (int i = 0; i < kLegs; ++i) {
    const Vec3& b = geometry_.base_joints[idx(i)];
    const Vec3 a = st.p + st.R * geometry_.top_joints[idx(i)];
    const Vec3 s = (a - b).normalized();
    V += m.lower.mass * m.gravity * (b.z() + m.lower.com_from_joint * s.z());
    V += m.upper.mass * m.gravity * (a.z() - m.upper.com_from_joint * s.z());
  }
  return V;
}

LegVec Dynamics::static_forces(const Pose& pose) const noexcept {
  return inverse_dynamics(rigid_state(pose), Vec6::Zero());
}

}  // namespace stewart

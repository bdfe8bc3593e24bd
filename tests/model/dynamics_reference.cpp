// Leg-by-leg reference dynamics (see dynamics_reference.hpp). Per leg, with the
// top joint moving at v_a and accelerating at a_a (here the bias, a_a from the
// twist alone):
//   l_dot = s . v_a,  s_dot = (v_a - l_dot s) / l,  omega_leg = s x s_dot,
//   l_ddot = s_dot . v_a + s . a_a,  s_ddot = (a_a - l_ddot s - 2 l_dot s_dot) / l,
// and the equivalent force at the top joint of both bodies' inertial forces
// minus gravity f_a = sum G_c^T (...), with G_lo = (d_lo / l) P,
// G_up = s s^T + ((l - d_up) / l) P, G_omega = skew(s) / l, P = I - s s^T.
#include "dynamics_reference.hpp"

#include <Eigen/Cholesky>

namespace stewart::reference {

namespace {

std::size_t idx(int i) { return static_cast<std::size_t>(i); }

struct LegTerms {
  Vec3 r, s, fa;
  double l;
};

LegTerms leg_terms(const Geometry& g, const MassProps& m, const RigidState& st, int i) noexcept {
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
  const Vec3 aa = w.cross(w.cross(t.r));
  const double ld = s.dot(va);
  const Vec3 sd = (va - ld * s) / l;
  const double ldd = sd.dot(va) + s.dot(aa);
  const Vec3 sdd = (aa - ldd * s - 2.0 * ld * sd) / l;

  const Vec3 F_lo = m.lower.mass * (d_lo * sdd - gvec);
  const Vec3 F_up = m.upper.mass * (ldd * s + 2.0 * ld * sd + (l - d_up) * sdd - gvec);
  const Vec3 N = I_leg * s.cross(sdd);
  const Vec3 pl = F_lo - s * s.dot(F_lo), pu = F_up - s * s.dot(F_up);
  t.fa = (d_lo / l) * pl + s * s.dot(F_up) + ((l - d_up) / l) * pu + N.cross(s) / l;
  return t;
}

}  // namespace

void mass_matrix_and_bias(const Geometry& g, const MassProps& m, const RigidState& st, Mat6& M, Vec6& h,
                          LegGeometry& legs) noexcept {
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
  for (int i = 0; i < kLegs; ++i) {
    const LegTerms t = leg_terms(g, m, st, i);
    const Vec3& r = t.r;
    const Vec3& s = t.s;
    const double l = t.l;
    legs.length[i] = l;
    legs.unit[idx(i)] = s;
    legs.arm[idx(i)] = r;
    h.head<3>() += t.fa;
    h.tail<3>() += r.cross(t.fa);

    // The leg's kinetic energy is 1/2 v_a^T K v_a with K = alpha P + m_up s s^T
    // and v_a = A twist, A = [I, -skew(r)].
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

Vec6 forward_dynamics(const Geometry& g, const MassProps& m, const RigidState& s, const LegVec& tau) noexcept {
  Mat6 M;
  Vec6 h;
  LegGeometry legs;
  mass_matrix_and_bias(g, m, s, M, h, legs);
  return M.llt().solve(jacobian(legs).transpose() * tau - h);
}

}  // namespace stewart::reference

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
  // The plate's COM at rho from the origin: a_c = v' + w' x rho + w x (w x rho).
  const Vec3 rho = st.R * m.platform.com;
  const Vec3 f = m.platform.mass * (vd + wd.cross(rho) + w.cross(w.cross(rho)) - gvec);
  Vec6 gf;
  gf.head<3>() = f;
  gf.tail<3>() = Iw * wd + w.cross(Iw * w) + rho.cross(f);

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
  if (group == 0) u.platform = {1.0, m.platform.inertia / m.platform.mass, m.platform.com};
  if (group == 1) u.upper = {1.0, m.upper.inertia_transverse / m.upper.mass, m.upper.inertia_axial / m.upper.mass, m.upper.com_from_joint};
  if (group == 2) u.lower = {1.0, m.lower.inertia_transverse / m.lower.mass, m.lower.inertia_axial / m.lower.mass, m.lower.com_from_joint};
  return u;
}

}  // namespace

RigidState rigid_state(const Pose& pose, const Vec6& twist) noexcept {
  return RigidState{pose.position, rotation_from_angles(pose.angles), twist};
}

namespace {

// Inverse of a symmetric 3x3 matrix from its adjugate: the cofactors are
// independent of each other, so the only serial step is one division.
Mat3 symmetric_inverse3(const Mat3& a) noexcept {
  const double c00 = a(1, 1) * a(2, 2) - a(1, 2) * a(1, 2);
  const double c01 = a(0, 2) * a(1, 2) - a(0, 1) * a(2, 2);
  const double c02 = a(0, 1) * a(1, 2) - a(0, 2) * a(1, 1);
  const double c11 = a(0, 0) * a(2, 2) - a(0, 2) * a(0, 2);
  const double c12 = a(0, 1) * a(0, 2) - a(0, 0) * a(1, 2);
  const double c22 = a(0, 0) * a(1, 1) - a(0, 1) * a(0, 1);
  const double k = 1.0 / (a(0, 0) * c00 + a(0, 1) * c01 + a(0, 2) * c02);
  Mat3 inv;
  inv(0, 0) = k * c00;
  inv(1, 1) = k * c11;
  inv(2, 2) = k * c22;
  inv(0, 1) = inv(1, 0) = k * c01;
  inv(0, 2) = inv(2, 0) = k * c02;
  inv(1, 2) = inv(2, 1) = k * c12;
  return inv;
}

}  // namespace

// Block elimination on [A B; B^T C] (3x3 blocks): the Schur complement
// S = C - B^T A^-1 B of a symmetric positive definite matrix is symmetric
// positive definite too, so no pivoting is needed, and the 3x3 inverses by
// adjugate keep the critical path to two divisions (an L D L^T of the 6x6
// has six in a chain).
[[gnu::flatten]] Vec6 solve_spd(const Mat6& M, const Vec6& b) noexcept {
  Mat3 A = M.topLeftCorner<3, 3>(), C = M.bottomRightCorner<3, 3>();
  A.triangularView<Eigen::StrictlyUpper>() = A.transpose();  // read the lower triangle only
  C.triangularView<Eigen::StrictlyUpper>() = C.transpose();
  const Mat3 Bt = M.bottomLeftCorner<3, 3>();  // B^T
  const Mat3 Ai = symmetric_inverse3(A);
  Mat3 X;  // A^-1 B
  X.noalias() = Ai * Bt.transpose();
  Mat3 S = C;
  S.noalias() -= Bt * X;
  const Vec3 y1 = Ai * b.head<3>();
  Vec3 z = b.tail<3>();
  z.noalias() -= Bt * y1;
  Vec6 x;
  x.tail<3>() = symmetric_inverse3(S) * z;
  x.head<3>() = y1;
  x.head<3>().noalias() -= X * x.tail<3>();
  return x;
}

Dynamics::Dynamics(const Geometry& geometry, const MassProps& mass) noexcept
    : geometry_(geometry),
      mass_(mass),
      top_by_leg_(),
      base_by_leg_(),
      leg_moment0_(mass.lower.mass * mass.lower.com_from_joint * mass.lower.com_from_joint +
                   mass.lower.inertia_transverse + mass.upper.inertia_transverse) {
  for (int i = 0; i < kLegs; ++i) {
    top_by_leg_.row(i) = geometry.top_joints[idx(i)].transpose();
    base_by_leg_.row(i) = geometry.base_joints[idx(i)].transpose();
  }
}

// One pass over the legs. With the bias acceleration of the top joint
// a_a = omega x (omega x r), the identities s . s_dot = 0 and
// s . s_ddot = -s_dot . v_a / l turn the top-joint force of a leg (see
// leg_terms) into
//   f_a = alpha a_a + c_sd s_dot + c_s s + G g e_z,
//   alpha = (m_lo d_lo^2 + m_up (l - d_up)^2 + I_lo + I_up) / l^2,
//   G = (m_lo d_lo + m_up (l - d_up)) / l,
//   c_sd = 2 l_dot (m_up (l - d_up) / l - alpha),
//   c_s = m_up (d_up s_dot.v_a / l + s.a_a + g s_z) - alpha s.a_a - G g s_z,
// and its kinetic energy 1/2 v_a^T (alpha I + beta s s^T) v_a, beta = m_up - alpha,
// into the mass matrix A^T (alpha I) A + beta j j^T with A = [I, -skew(r)],
// j = [s; r x s]. The alpha parts of all six legs need only the moments
// sum alpha, sum alpha r, sum alpha r r^T, sum alpha |r|^2; the beta parts are
// J^T diag(beta) J. tests/model compares this against the leg-by-leg form.
[[gnu::flatten]] void Dynamics::forward_terms(const RigidState& st, ForwardTerms& out) const noexcept {
  // The six legs side by side: every LegArray holds one quantity of each leg.
  using LegArray = Eigen::Array<double, kLegs, 1>;
  const MassProps& m = mass_;
  const double g0 = m.gravity;
  const double m_lo = m.lower.mass, m_up = m.upper.mass;
  const double d_lo = m.lower.com_from_joint, d_up = m.upper.com_from_joint;
  const Mat3& R = st.R;
  const Vec3& p = st.p;
  const double vx = st.twist[0], vy = st.twist[1], vz = st.twist[2];
  const double wx = st.twist[3], wy = st.twist[4], wz = st.twist[5];
  const auto tx = top_by_leg_.col(0).array(), ty = top_by_leg_.col(1).array(), tz = top_by_leg_.col(2).array();

  const LegArray rx = R(0, 0) * tx + R(0, 1) * ty + R(0, 2) * tz;
  const LegArray ry = R(1, 0) * tx + R(1, 1) * ty + R(1, 2) * tz;
  const LegArray rz = R(2, 0) * tx + R(2, 1) * ty + R(2, 2) * tz;
  const LegArray Lx = rx - base_by_leg_.col(0).array() + p.x();
  const LegArray Ly = ry - base_by_leg_.col(1).array() + p.y();
  const LegArray Lz = rz - base_by_leg_.col(2).array() + p.z();
  const LegArray l = (Lx * Lx + Ly * Ly + Lz * Lz).sqrt();
  const LegArray il = l.inverse();
  const LegArray sx = Lx * il, sy = Ly * il, sz = Lz * il;
  // u = omega x r, v_a = v + u, a_a = omega x u.
  const LegArray ux = wy * rz - wz * ry, uy = wz * rx - wx * rz, uz = wx * ry - wy * rx;
  const LegArray vax = ux + vx, vay = uy + vy, vaz = uz + vz;
  const LegArray aax = wy * uz - wz * uy, aay = wz * ux - wx * uz, aaz = wx * uy - wy * ux;
  const LegArray ld = sx * vax + sy * vay + sz * vaz;
  const LegArray sdx = (vax - ld * sx) * il, sdy = (vay - ld * sy) * il, sdz = (vaz - ld * sz) * il;
  const LegArray sdva = sdx * vax + sdy * vay + sdz * vaz;
  const LegArray sa = sx * aax + sy * aay + sz * aaz;
  const LegArray e = l - d_up;
  const LegArray alpha = (leg_moment0_ + m_up * e * e) * (il * il);
  const LegArray G = (m_lo * d_lo + m_up * e) * il;
  const LegArray c_sd = 2.0 * ld * (m_up * e * il - alpha);
  const LegArray c_s = m_up * (d_up * il * sdva + sa + g0 * sz) - alpha * sa - G * g0 * sz;
  const LegArray fx = alpha * aax + c_sd * sdx + c_s * sx;
  const LegArray fy = alpha * aay + c_sd * sdy + c_s * sy;
  const LegArray fz = alpha * aaz + c_sd * sdz + c_s * sz + G * g0;

  // J, and M's lower triangle: the legs' beta parts J^T diag(beta) J, then the
  // platform and the legs' alpha parts. Scalars throughout, mirrored once at
  // the end (small Eigen blocks written piecewise and read back whole stall
  // on store forwarding).
  out.J.col(0) = sx.matrix();
  out.J.col(1) = sy.matrix();
  out.J.col(2) = sz.matrix();
  out.J.col(3) = (ry * sz - rz * sy).matrix();
  out.J.col(4) = (rz * sx - rx * sz).matrix();
  out.J.col(5) = (rx * sy - ry * sx).matrix();
  const LegArray beta = m_up - alpha;
  double Ml[6][6];
  for (int c = 0; c < 6; ++c) {
    const LegArray bj = beta * out.J.col(c).array();
    for (int r = c; r < 6; ++r) Ml[r][c] = (out.J.col(r).array() * bj).sum();
  }
  const double I0 = m.platform.inertia[0], I1 = m.platform.inertia[1], I2 = m.platform.inertia[2];
  double Iw[3][3];  // R diag(I) R^T, lower triangle
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c <= r; ++c) Iw[r][c] = R(r, 0) * I0 * R(c, 0) + R(r, 1) * I1 * R(c, 1) + R(r, 2) * I2 * R(c, 2);
  const LegArray arx = alpha * rx, ary = alpha * ry, arz = alpha * rz;
  // The plate's COM at rho = R com enters like one more alpha r term, with
  // alpha = its mass: m (|rho|^2 I - rho rho^T) and skew(m rho).
  const double mp = m.platform.mass;
  const Vec3 rho = R * m.platform.com;
  const double ar2 = (arx * rx + ary * ry + arz * rz).sum() + mp * rho.squaredNorm();
  const double m_sum = mp + alpha.sum();
  const double sax = arx.sum() + mp * rho.x(), say = ary.sum() + mp * rho.y(), saz = arz.sum() + mp * rho.z();
  Ml[0][0] += m_sum;
  Ml[1][1] += m_sum;
  Ml[2][2] += m_sum;
  // Lower-left block += skew(sum alpha r).
  Ml[3][1] -= saz;
  Ml[3][2] += say;
  Ml[4][0] += saz;
  Ml[4][2] -= sax;
  Ml[5][0] -= say;
  Ml[5][1] += sax;
  // Lower-right block += R diag(I) R^T + sum alpha (|r|^2 I - r r^T).
  Ml[3][3] += Iw[0][0] + ar2 - (arx * rx).sum() - mp * rho.x() * rho.x();
  Ml[4][4] += Iw[1][1] + ar2 - (ary * ry).sum() - mp * rho.y() * rho.y();
  Ml[5][5] += Iw[2][2] + ar2 - (arz * rz).sum() - mp * rho.z() * rho.z();
  Ml[4][3] += Iw[1][0] - (arx * ry).sum() - mp * rho.x() * rho.y();
  Ml[5][3] += Iw[2][0] - (arx * rz).sum() - mp * rho.x() * rho.z();
  Ml[5][4] += Iw[2][1] - (ary * rz).sum() - mp * rho.y() * rho.z();
  for (int c = 0; c < 6; ++c)
    for (int r = c; r < 6; ++r) out.M(r, c) = out.M(c, r) = Ml[r][c];

  // h: the legs' top-joint forces and their moments, the platform's weight and omega x I omega.
  const Vec3 Iw_w(Iw[0][0] * wx + Iw[1][0] * wy + Iw[2][0] * wz, Iw[1][0] * wx + Iw[1][1] * wy + Iw[2][1] * wz,
                  Iw[2][0] * wx + Iw[2][1] * wy + Iw[2][2] * wz);
  // The plate: its weight and centripetal force at its COM, m (w x (w x rho) + g e_z), and their moment.
  const Vec3 wv(wx, wy, wz);
  const Vec3 fp = mp * (wv.cross(wv.cross(rho)) + Vec3(0.0, 0.0, g0));
  const Vec3 np = rho.cross(fp);
  out.h[0] = fx.sum() + fp.x();
  out.h[1] = fy.sum() + fp.y();
  out.h[2] = fz.sum() + fp.z();
  out.h[3] = (ry * fz - rz * fy).sum() + (wy * Iw_w.z() - wz * Iw_w.y()) + np.x();
  out.h[4] = (rz * fx - rx * fz).sum() + (wz * Iw_w.x() - wx * Iw_w.z()) + np.y();
  out.h[5] = (rx * fy - ry * fx).sum() + (wx * Iw_w.y() - wy * Iw_w.x()) + np.z();

  out.length = l.matrix();
  out.rate = ld.matrix();
}

void Dynamics::mass_matrix_and_bias(const RigidState& st, Mat6& M, Vec6& h, LegGeometry& legs) const noexcept {
  ForwardTerms t;
  forward_terms(st, t);
  M = t.M;
  h = t.h;
  legs.length = t.length;
  for (int i = 0; i < kLegs; ++i) {
    legs.unit[idx(i)] = t.J.row(i).head<3>().transpose();
    legs.arm[idx(i)] = st.R * geometry_.top_joints[idx(i)];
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

void Dynamics::inverse_dynamics_and_platform_regressor(const RigidState& s, const Vec6& twist_dot, LegVec& total,
                                                       Mat64& platform) const noexcept {
  LegGeometry legs;
  inverse_kinematics(geometry_, s.p, s.R, legs);
  const Eigen::PartialPivLU<Mat6> lu(jacobian(legs).transpose());
  total = lu.solve(generalized_force_of(geometry_, mass_, s, twist_dot));
  // The generalised force of the plate, linear in (m, h): m [v' - g; I^ w' +
  // w x I^ w] + [w' x e + w x (w x e); e x (v' - g)] per unit of h along e.
  const Vec3 gvec(0.0, 0.0, -mass_.gravity);
  const Vec3 w = s.twist.tail<3>(), vd = twist_dot.head<3>(), wd = twist_dot.tail<3>();
  const Vec3 unit_inertia = mass_.platform.mass > 0.0 ? Vec3(mass_.platform.inertia / mass_.platform.mass) : Vec3::Zero();
  const Mat3 Iw = s.R * unit_inertia.asDiagonal() * s.R.transpose();
  Mat64 W;
  W.col(0) << vd - gvec, Iw * wd + w.cross(Iw * w);
  for (int k = 0; k < 3; ++k) {
    const Vec3 e = s.R.col(k);
    W.col(k + 1) << wd.cross(e) + w.cross(w.cross(e)), e.cross(vd - gvec);
  }
  platform = lu.solve(W);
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
  ForwardTerms t;
  forward_terms(s, t);
  Vec6 rhs = -t.h;
  rhs.noalias() += t.J.transpose() * tau;
  return solve_spd(t.M, rhs);
}

double Dynamics::kinetic_energy(const RigidState& st) const noexcept {
  const MassProps& m = mass_;
  const Vec3 v = st.twist.head<3>(), w = st.twist.tail<3>();
  const Mat3 Iw = st.R * m.platform.inertia.asDiagonal() * st.R.transpose();
  const Vec3 vc = v + w.cross(st.R * m.platform.com);  // the plate's COM
  double T = 0.5 * m.platform.mass * vc.squaredNorm() + 0.5 * w.dot(Iw * w);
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
  double V = m.platform.mass * m.gravity * (st.p + st.R * m.platform.com).z();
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

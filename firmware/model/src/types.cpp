// Orientation helpers for the project's one convention: R = Rz(gamma) Ry(beta) Rx(alpha).
#include <cmath>

#include "stewart/model/types.hpp"

namespace stewart {

Mat3 rotation_from_angles(const Vec3& a) noexcept {
  const double ca = std::cos(a.x()), sa = std::sin(a.x());
  const double cb = std::cos(a.y()), sb = std::sin(a.y());
  const double cg = std::cos(a.z()), sg = std::sin(a.z());
  Mat3 R;
  R << cg * cb, cg * sb * sa - sg * ca, cg * sb * ca + sg * sa,  //
      sg * cb, sg * sb * sa + cg * ca, sg * sb * ca - cg * sa,   //
      -sb, cb * sa, cb * ca;
  return R;
}

Vec3 angles_from_rotation(const Mat3& R) noexcept {
  const double beta = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  const double alpha = std::atan2(R(2, 1), R(2, 2));
  const double gamma = std::atan2(R(1, 0), R(0, 0));
  return {alpha, beta, gamma};
}

Mat3 euler_rate_matrix(const Vec3& a) noexcept {
  // omega = gamma_dot ez + beta_dot Rz ey + alpha_dot Rz Ry ex
  const double cb = std::cos(a.y()), sb = std::sin(a.y());
  const double cg = std::cos(a.z()), sg = std::sin(a.z());
  Mat3 E;
  E << cg * cb, -sg, 0.0,  //
      sg * cb, cg, 0.0,    //
      -sb, 0.0, 1.0;
  return E;
}

Vec3 euler_rate_matrix_dot_times(const Vec3& a, const Vec3& rate) noexcept {
  // Column derivatives: e1 = Rz Ry ex turns with (gamma_dot ez + beta_dot e2),
  // e2 = Rz ey turns with gamma_dot ez, e3 = ez is fixed.
  const Mat3 E = euler_rate_matrix(a);
  const Vec3 e1 = E.col(0), e2 = E.col(1), ez = Vec3::UnitZ();
  const Vec3 e1_dot = (rate.z() * ez + rate.y() * e2).cross(e1);
  const Vec3 e2_dot = (rate.z() * ez).cross(e2);
  return rate.x() * e1_dot + rate.y() * e2_dot;
}

}  // namespace stewart

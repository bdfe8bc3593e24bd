// Inverse/forward kinematics and Jacobians of the 6-UPS platform (see kinematics.hpp).
#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "stewart/model/kinematics.hpp"

namespace stewart {

namespace {
std::size_t idx(int i) { return static_cast<std::size_t>(i); }
}  // namespace

void inverse_kinematics(const Geometry& g, const Vec3& p, const Mat3& R, LegGeometry& out) noexcept {
  for (int i = 0; i < kLegs; ++i) {
    const Vec3 r = R * g.top_joints[idx(i)];
    const Vec3 L = p + r - g.base_joints[idx(i)];
    const double l = L.norm();
    out.length[i] = l;
    out.unit[idx(i)] = L / l;
    out.arm[idx(i)] = r;
  }
}

LegGeometry inverse_kinematics(const Geometry& g, const Pose& pose) noexcept {
  LegGeometry out;
  inverse_kinematics(g, pose.position, rotation_from_angles(pose.angles), out);
  return out;
}

LegVec leg_lengths(const Geometry& g, const Pose& pose) noexcept {
  return inverse_kinematics(g, pose).length;
}

Mat6 jacobian(const LegGeometry& legs) noexcept {
  Mat6 J;
  for (int i = 0; i < kLegs; ++i) {
    const Vec3& s = legs.unit[idx(i)];
    J.row(i) << s.transpose(), legs.arm[idx(i)].cross(s).transpose();
  }
  return J;
}

Mat6 pose_jacobian(const LegGeometry& legs, const Vec3& angles) noexcept {
  Mat6 J = jacobian(legs);
  J.rightCols<3>() = J.rightCols<3>() * euler_rate_matrix(angles);
  return J;
}

Vec6 twist_from_pose_rate(const Vec3& angles, const Vec6& pose_rate) noexcept {
  Vec6 t;
  t << pose_rate.head<3>(), euler_rate_matrix(angles) * pose_rate.tail<3>();
  return t;
}

Vec6 twist_dot_from_pose_acc(const Vec3& angles, const Vec6& pose_rate, const Vec6& pose_acc) noexcept {
  Vec6 t;
  t << pose_acc.head<3>(),
      euler_rate_matrix(angles) * pose_acc.tail<3>() + euler_rate_matrix_dot_times(angles, pose_rate.tail<3>());
  return t;
}

LegMotion leg_motion_twist(const Geometry& g, const Vec3& p, const Mat3& R, const Vec6& twist,
                           const Vec6& twist_dot) noexcept {
  LegMotion m;
  const Vec3 v = twist.head<3>(), w = twist.tail<3>();
  const Vec3 vd = twist_dot.head<3>(), wd = twist_dot.tail<3>();
  for (int i = 0; i < kLegs; ++i) {
    const Vec3 r = R * g.top_joints[idx(i)];
    const Vec3 L = p + r - g.base_joints[idx(i)];
    const double l = L.norm();
    const Vec3 s = L / l;
    const Vec3 va = v + w.cross(r);
    const Vec3 aa = vd + wd.cross(r) + w.cross(w.cross(r));
    const double ld = s.dot(va);
    const Vec3 sd = (va - ld * s) / l;
    m.q[i] = l;
    m.qd[i] = ld;
    m.qdd[i] = sd.dot(va) + s.dot(aa);
  }
  return m;
}

LegMotion leg_motion(const Geometry& g, const Pose& pose, const Vec6& pose_rate, const Vec6& pose_acc) noexcept {
  return leg_motion_twist(g, pose.position, rotation_from_angles(pose.angles),
                          twist_from_pose_rate(pose.angles, pose_rate),
                          twist_dot_from_pose_acc(pose.angles, pose_rate, pose_acc));
}

const char* to_string(FkStatus s) noexcept {
  switch (s) {
    case FkStatus::kConverged: return "converged";
    case FkStatus::kMaxIterations: return "no convergence within the iteration cap";
    case FkStatus::kSingular: return "singular Jacobian";
    case FkStatus::kNonFinite: return "non-finite input or iterate";
    case FkStatus::kWrongBranch: return "converged to an assembly mode below the base";
  }
  return "unknown";
}

FkResult forward_kinematics(const Geometry& g, const LegVec& lengths, const Pose& guess,
                            const FkOptions& opt) noexcept {
  FkResult res;
  res.pose = guess;
  if (!lengths.allFinite() || !guess.position.allFinite() || !guess.angles.allFinite()) {
    res.status = FkStatus::kNonFinite;
    return res;
  }
  Vec6 x = guess.as_vec();
  LegGeometry legs;
  for (int it = 0;; ++it) {
    inverse_kinematics(g, x.head<3>(), rotation_from_angles(x.tail<3>()), legs);
    const Vec6 f = legs.length - lengths;
    res.residual = f.cwiseAbs().maxCoeff();
    res.iterations = it;
    if (!std::isfinite(res.residual)) {
      res.status = FkStatus::kNonFinite;
      return res;
    }
    if (res.residual <= opt.tolerance) {
      res.pose = Pose::from_vec(x);
      res.status = x.z() > 0.0 ? FkStatus::kConverged : FkStatus::kWrongBranch;
      return res;
    }
    if (it >= opt.max_iterations) {
      res.status = FkStatus::kMaxIterations;
      return res;
    }
    const Eigen::PartialPivLU<Mat6> lu(pose_jacobian(legs, x.tail<3>()));
    if (!(lu.rcond() > 1e-10)) {
      res.status = FkStatus::kSingular;
      return res;
    }
    Vec6 dx = lu.solve(f);
    const double biggest = dx.cwiseAbs().maxCoeff();
    if (biggest > opt.max_step) dx *= opt.max_step / biggest;
    x -= dx;
  }
}

}  // namespace stewart

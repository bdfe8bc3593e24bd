// The linearised sampled-data loop and its margins (see loop_analysis.hpp).
#include "stewart/control/loop_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

namespace stewart::control {
namespace {

using Eigen::MatrixXd;

// The channels the loop is built on: n legs (6) or one ring mode (1), their
// mass matrix, the ring Laplacian in that basis, and the basis of the
// coupling integral (the ring modes with a nonzero Laplacian eigenvalue).
struct Channels {
  MatrixXd mass;  // n x n
  MatrixXd lap;   // n x n
  MatrixXd v;     // n x nc: the coupling integral is v * xi
  MatrixXd vt_lap;  // nc x n: xi' = vt_lap * x
  int n() const { return static_cast<int>(mass.rows()); }
  int nc() const { return static_cast<int>(v.cols()); }
};

Channels six_legs(const Mat6& leg_mass) {
  Channels c;
  c.mass = leg_mass;
  c.lap = MatrixXd::Zero(kLegs, kLegs);
  for (int i = 0; i < kLegs; ++i) {
    c.lap(i, i) = 2.0;
    c.lap(i, (i + 1) % kLegs) -= 1.0;
    c.lap(i, (i + kLegs - 1) % kLegs) -= 1.0;
  }
  const Eigen::SelfAdjointEigenSolver<MatrixXd> es(c.lap);
  int nc = 0;
  for (int i = 0; i < kLegs; ++i)
    if (es.eigenvalues()(i) > 1e-9) ++nc;
  c.v.resize(kLegs, nc);
  for (int i = 0, j = 0; i < kLegs; ++i)
    if (es.eigenvalues()(i) > 1e-9) c.v.col(j++) = es.eigenvectors().col(i);
  c.vt_lap = c.v.transpose() * c.lap;
  return c;
}

Channels one_mode(double mass, double ring_eigenvalue) {
  Channels c;
  c.mass = MatrixXd::Constant(1, 1, mass);
  c.lap = MatrixXd::Constant(1, 1, ring_eigenvalue);
  if (ring_eigenvalue > 1e-9) {
    c.v = MatrixXd::Ones(1, 1);
    c.vt_lap = MatrixXd::Constant(1, 1, ring_eigenvalue);
  } else {
    c.v.resize(1, 0);
    c.vt_lap.resize(0, 1);
  }
  return c;
}

// The observer of one leg as o_{k+1} = F o_k + G q_{k+1} (its state after
// each update: position, velocity): the prediction over T, then the update
// with alpha = 1 - r^2, beta = (1 - r)^2, both poles at r = exp(-2 pi f_o T).
struct Observer {
  MatrixXd f;
  Eigen::VectorXd g;
};

Observer observer(const LoopTiming& t) {
  const double T = t.period();
  const double r = std::exp(-2.0 * std::numbers::pi * t.observer_hz() * T);
  const double alpha = 1.0 - r * r, beta = (1.0 - r) * (1.0 - r);
  Observer o{MatrixXd(2, 2), Eigen::VectorXd(2)};
  o.f << 1.0 - alpha, (1.0 - alpha) * T, -beta / T, 1.0 - beta;
  o.g << alpha, beta / T;
  return o;
}

// The closed loop's state matrix A0 + kappa A1 (kappa multiplies every force
// command on its way to the drives).
struct ClosedLoop {
  MatrixXd a0, a1;
};

ClosedLoop build(const Channels& ch, const LinearLaw& law, const LoopTiming& tm) {
  const int n = ch.n(), nc = ch.nc();
  const double T = tm.period();
  const int d = std::max(0, tm.delay_cycles);
  const bool lag = tm.torque_lag > 0.0;
  const bool est = tm.velocity_estimated;
  const Observer obs = est ? observer(tm) : Observer{};
  const int so = est ? static_cast<int>(obs.g.size()) : 0;  // observer states per leg
  const int p = lag ? 3 * n : 2 * n;  // plant: q, q', (f)
  // The adaptive bias is a state only where it adapts: with bias_rate 0 it
  // is a constant (a hold, a law without it), which moves no eigenvalue.
  const int nb = law.bias_rate > 0.0 ? n : 0;
  const int iX = 0, iO = p, iD = iO + so * n, iXi = iD + d * 2 * n, iB = iXi + nc, N = iB + nb;
  const MatrixXd I = MatrixXd::Identity(n, n);

  // The plant over one period with the force held (ZOH), by the exponential
  // of the augmented matrix [[A, B], [0, 0]] T.
  MatrixXd aug = MatrixXd::Zero(p + n, p + n);
  const MatrixXd minv = ch.mass.inverse();
  aug.block(0, n, n, n) = I;
  if (lag) {
    aug.block(n, 2 * n, n, n) = minv;
    aug.block(2 * n, 2 * n, n, n) = -I / tm.torque_lag;
    aug.block(2 * n, p, n, n) = I / tm.torque_lag;
  } else {
    aug.block(n, p, n, n) = minv;
  }
  const MatrixXd e = (aug * T).exp();
  const MatrixXd phi = e.topLeftCorner(p, p), gamma = e.topRightCorner(p, n);

  // The samples of this cycle (q, v) and the ones the law uses, as rows over the state.
  MatrixXd y_now = MatrixXd::Zero(2 * n, N);
  y_now.block(0, iX, n, n) = I;
  if (est)
    y_now.block(n, iO + n, n, n) = I;  // the observer's states are ordered [positions; velocities; ...]
  else
    y_now.block(n, iX + n, n, n) = I;
  MatrixXd y_used = MatrixXd::Zero(2 * n, N);
  if (d == 0)
    y_used = y_now;
  else
    y_used.block(0, iD + (d - 1) * 2 * n, 2 * n, 2 * n) = MatrixXd::Identity(2 * n, 2 * n);
  const MatrixXd q_used = y_used.topRows(n), v_used = y_used.bottomRows(n);

  // The law: u = Dq q + Dv v + K Lambda mu V xi + b; s alike.
  const MatrixXd lm = law.mu * ch.lap + law.lambda * I;
  const MatrixXd dq = -(law.km * law.lambda * law.mu * ch.lap + law.k * lm + law.k_eps * ch.lap);
  const MatrixXd dv = -(law.km * lm + law.k * I);
  MatrixXd u = dq * q_used + dv * v_used;
  if (nc > 0) u.block(0, iXi, n, nc) += law.k * law.lambda * law.mu * ch.v;
  if (nb > 0) u.block(0, iB, n, n) += I;
  MatrixXd s = -v_used - lm * q_used;
  if (nc > 0) s.block(0, iXi, n, nc) += law.lambda * law.mu * ch.v;

  ClosedLoop cl{MatrixXd::Zero(N, N), MatrixXd::Zero(N, N)};
  cl.a0.block(iX, iX, p, p) = phi;
  cl.a1.middleRows(iX, p) = gamma * u;
  if (est) {
    // Per leg, blocks of the observer's scalar matrices (Kronecker with I).
    MatrixXd f = MatrixXd::Zero(so * n, so * n), g = MatrixXd::Zero(so * n, n);
    for (int a = 0; a < so; ++a) {
      g.block(a * n, 0, n, n) = obs.g(a) * I;
      for (int b = 0; b < so; ++b) f.block(a * n, b * n, n, n) = obs.f(a, b) * I;
    }
    // The observer takes the position of the next cycle: q' = Phi_q X + Gamma_q kappa u.
    cl.a0.block(iO, iO, so * n, so * n) = f;
    cl.a0.block(iO, iX, so * n, p) += g * phi.topRows(n);
    cl.a1.middleRows(iO, so * n) += g * gamma.topRows(n) * u;
  }
  for (int j = 0; j < d; ++j) {
    if (j == 0)
      cl.a0.middleRows(iD, 2 * n) = y_now;
    else
      cl.a0.block(iD + j * 2 * n, iD + (j - 1) * 2 * n, 2 * n, 2 * n) = MatrixXd::Identity(2 * n, 2 * n);
  }
  if (nc > 0) {
    cl.a0.block(iXi, iXi, nc, nc) = MatrixXd::Identity(nc, nc);
    cl.a0.middleRows(iXi, nc) += -T * ch.vt_lap * q_used;
  }
  if (nb > 0) {
    cl.a0.block(iB, iB, n, n) += I;
    cl.a0.middleRows(iB, n) += T * law.bias_rate * s;
  }
  return cl;
}

double spectral_radius(const ClosedLoop& cl, std::complex<double> kappa) {
  if (kappa.imag() == 0.0) {  // a real gain: the real eigensolver, a few times faster
    const MatrixXd a = cl.a0 + kappa.real() * cl.a1;
    const Eigen::EigenSolver<MatrixXd> es(a, /*computeEigenvectors=*/false);
    return es.eigenvalues().cwiseAbs().maxCoeff();
  }
  // Not the real 2n x 2n embedding [[X, -Y], [Y, X]] of X + jY: it has the
  // same spectrum, but every eigenvalue twice, and the slow integrator modes
  // (|z| within 1e-5 of 1 at 2 kHz) then come out above 1 - 1e-10 where they
  // are not (2 kHz, no delay: 3 degrees of phase margin instead of 37).
  const Eigen::MatrixXcd a = cl.a0.cast<std::complex<double>>() + kappa * cl.a1.cast<std::complex<double>>();
  const Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(a, /*computeEigenvectors=*/false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

bool stable_at(const ClosedLoop& cl, std::complex<double> kappa) { return spectral_radius(cl, kappa) < 1.0 - 1e-10; }

// The first parameter value along `grid` at which `stable(x)` fails, refined
// by bisection against the last one that held; `cap` if none fails.
template <typename F>
double first_failure(const double* grid, int n, double start, double cap, F stable) {
  double good = start;
  for (int i = 0; i < n; ++i) {
    if (stable(grid[i])) {
      good = grid[i];
      continue;
    }
    double bad = grid[i];
    for (int k = 0; k < 8; ++k) {
      const double mid = 0.5 * (good + bad);
      (stable(mid) ? good : bad) = mid;
    }
    return good;
  }
  return cap;
}

Margins margins_of(const ClosedLoop& cl) {
  Margins m;
  m.stable = stable_at(cl, 1.0);
  if (!m.stable) return m;
  const double cap_db = Margins::kMaxMarginDb;
  // Grids in dB and degrees; bisection refines the first failure.
  static constexpr double kDb[] = {0.5, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 12, 15, 20, 30, 40};
  static constexpr double kDeg[] = {5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 60, 70, 80, 90};
  const auto up = [&](double db) { return stable_at(cl, std::pow(10.0, db / 20.0)); };
  const auto down = [&](double db) { return stable_at(cl, std::pow(10.0, -db / 20.0)); };
  const auto phase = [&](double deg) { return stable_at(cl, std::polar(1.0, -deg * std::numbers::pi / 180.0)); };
  m.gain_margin_db = first_failure(kDb, std::size(kDb), 0.0, cap_db, up);
  m.lower_gain_margin_db = first_failure(kDb, std::size(kDb), 0.0, cap_db, down);
  m.phase_margin_deg = first_failure(kDeg, std::size(kDeg), 0.0, 90.0, phase);
  return m;
}

}  // namespace

Margins loop_margins(const Mat6& leg_mass, const LinearLaw& law, const LoopTiming& timing) {
  return margins_of(build(six_legs(leg_mass), law, timing));
}

Margins mode_margins(double mass, double ring_eigenvalue, const LinearLaw& law, const LoopTiming& timing) {
  return margins_of(build(one_mode(mass, ring_eigenvalue), law, timing));
}

bool mode_has_margins(double mass, double ring_eigenvalue, const LinearLaw& law, const LoopTiming& timing,
                      double gain_margin_db, double phase_margin_deg) {
  const ClosedLoop cl = build(one_mode(mass, ring_eigenvalue), law, timing);
  const double g = std::pow(10.0, gain_margin_db / 20.0), th = phase_margin_deg * std::numbers::pi / 180.0;
  for (const std::complex<double> kappa :
       {std::complex<double>(1.0), std::complex<double>(g), std::complex<double>(std::sqrt(g)), std::complex<double>(1.0 / g),
        std::complex<double>(1.0 / std::sqrt(g)), std::polar(1.0, -th), std::polar(1.0, -0.5 * th)}) {
    if (!stable_at(cl, kappa)) return false;
  }
  return true;
}

std::complex<double> observer_velocity_response(double omega, const LoopTiming& timing) {
  const double T = timing.period();
  const Observer obs = observer(timing);
  const std::complex<double> z = std::polar(1.0, omega * T);
  // O_{k+1} = F O_k + G q_{k+1}  =>  O = z (zI - F)^-1 G q, (zI - F) 2 x 2.
  const std::complex<double> m00 = z - obs.f(0, 0), m01 = -obs.f(0, 1), m10 = -obs.f(1, 0), m11 = z - obs.f(1, 1);
  const std::complex<double> det = m00 * m11 - m01 * m10;
  const std::complex<double> o1 = z * (m00 * obs.g(1) - m10 * obs.g(0)) / det;
  return o1 / std::complex<double>(0.0, omega);
}

}  // namespace stewart::control
